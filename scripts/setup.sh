#!/usr/bin/env bash
# CrowdBench set-up: installs the Debian 12 packages the bench needs (only those missing) and
# configures and builds it in ./build. Idempotent; quiet when everything is already there.
#   bash scripts/setup.sh            install + build
#   bash scripts/setup.sh --no-build install only
#   bash scripts/setup.sh --checks   also the checking builds' compiler (scripts/fuzz.sh); with
#                                    --no-build or without
set -euo pipefail
cd "$(dirname "$0")/.."

build=1 checks=0
for arg in "$@"; do
  case $arg in
    --no-build) build=0 ;;
    --checks) checks=1 ;;
    *) echo "setup: unknown option $arg (options: --no-build, --checks)" >&2; exit 2 ;;
  esac
done

PACKAGES=(
  # toolchain
  cmake g++ make pkg-config
  # simulation and rendering: MuJoCo 2.2.2, headless EGL through Mesa (llvmpipe on the CPU)
  libmujoco-dev libegl-dev libegl-mesa0 libgl1-mesa-dri
  # perception: Eigen, OpenCV 4.6 (+ contrib), PCL 1.13
  libeigen3-dev libopencv-dev libpcl-dev
  # seed 001's learned detector (perception/aid_net) and its training: Debian's libtorch 1.13, CPU
  libtorch-dev
  # configuration, reports, command line
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev
  # tests and benchmarks
  libgtest-dev libbenchmark-dev
  # the export's independent reader in the tests (tests/apps/export_reader.py): Debian's python3
  # with numpy, OpenCV and PyYAML
  python3 python3-numpy python3-opencv python3-yaml
)
# Wanted, not needed: `crowdbench sweep --slurm`'s test runs a single-node Slurm of its own
# (Debian 12's slurm-wlm 22.05, with munge) and reports itself skipped without it. munge's
# set-up runs a command as the munge user, which fails where other users cannot reach / (some
# build sandboxes): then both are removed again and setup goes on without them (and tries again
# the next time).
OPTIONAL_PACKAGES=(slurm-wlm munge)
if ((checks)); then
  # libFuzzer and clang's sanitizer runtime for scripts/fuzz.sh: Debian 12's clang-16 has
  # libFuzzer in libclang-rt-16-dev (its default clang-14 cannot compile the bench's C++20).
  PACKAGES+=(clang-16 libclang-rt-16-dev)
fi

# The packages of the list named $1 that are not installed.
missing_of() {
  local -n list=$1
  for p in "${list[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || echo "$p"
  done
}
SUDO=""
need_root() {
  [ "$(id -u)" -eq 0 ] && return
  command -v sudo >/dev/null || { echo "setup: need root (or sudo) to install: $*" >&2; exit 1; }
  SUDO=sudo
}
export DEBIAN_FRONTEND=noninteractive
apt_updated=0
apt_install() {  # apt_install LOG PACKAGE...
  local log=$1
  shift
  if ((!apt_updated)); then
    $SUDO apt-get update -qq >>"$log" 2>&1 || return 1
    apt_updated=1
  fi
  $SUDO apt-get install -y -qq --no-install-recommends "$@" >>"$log" 2>&1
}

mapfile -t missing < <(missing_of PACKAGES)
if ((${#missing[@]})); then
  need_root "${missing[@]}"
  echo "setup: installing ${#missing[@]} packages: ${missing[*]}" >&2
  apt_log=$(mktemp)
  apt_install "$apt_log" "${missing[@]}" ||
    { tail -20 "$apt_log" >&2; echo "setup: apt-get failed (log: $apt_log)" >&2; exit 1; }
  rm -f "$apt_log"
fi
mapfile -t missing < <(missing_of OPTIONAL_PACKAGES)
if ((${#missing[@]})); then
  need_root "${missing[@]}"
  echo "setup: installing ${missing[*]} (for the Slurm test)" >&2
  apt_log=$(mktemp)
  if apt_install "$apt_log" "${missing[@]}"; then
    rm -f "$apt_log"
  else
    why=$(grep -m1 -iE "failed|error" "$apt_log" || tail -1 "$apt_log")
    $SUDO apt-get purge -y -qq "${OPTIONAL_PACKAGES[@]}" >>"$apt_log" 2>&1 || true
    $SUDO apt-get autoremove -y -qq >>"$apt_log" 2>&1 || true
    echo "setup: warning: ${missing[*]} did not install here ($why; log: $apt_log) and were removed again:" \
         "the Slurm test will report itself skipped" >&2
  fi
fi

((build)) || exit 0

jobs=${CROWDBENCH_JOBS:-$(nproc 2>/dev/null || echo 2)}
if [ ! -f build/CMakeCache.txt ]; then
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
fi
log=build/build.log
if [ -t 2 ]; then
  # On a terminal, show cmake's progress line by line.
  set +e
  cmake --build build -j"$jobs" 2>&1 | tee "$log" | grep --line-buffered -E "^\[ *[0-9]+%\] Built" >&2
  status=${PIPESTATUS[0]}
  set -e
  [ "$status" -eq 0 ] || { tail -40 "$log" >&2; echo "setup: build failed (log: $log)" >&2; exit 1; }
else
  cmake --build build -j"$jobs" >"$log" 2>&1 || { tail -40 "$log" >&2; echo "setup: build failed (log: $log)" >&2; exit 1; }
fi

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
  # `crowdbench sweep --slurm`'s test runs a single-node Slurm of its own (22.05, with munge)
  slurm-wlm munge
)
if ((checks)); then
  # libFuzzer and clang's sanitizer runtime for scripts/fuzz.sh: Debian 12's clang-16 has
  # libFuzzer in libclang-rt-16-dev (its default clang-14 cannot compile the bench's C++20).
  PACKAGES+=(clang-16 libclang-rt-16-dev)
fi

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null || { echo "setup: need root (or sudo) to install: ${missing[*]}" >&2; exit 1; }
    SUDO=sudo
  fi
  echo "setup: installing ${#missing[@]} packages: ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt_log=$(mktemp)
  $SUDO apt-get update -qq >"$apt_log" 2>&1 &&
    $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >>"$apt_log" 2>&1 ||
    { tail -20 "$apt_log" >&2; echo "setup: apt-get failed (log: $apt_log)" >&2; exit 1; }
  rm -f "$apt_log"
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

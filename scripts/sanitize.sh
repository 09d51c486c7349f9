#!/usr/bin/env bash
# The whole test suite under AddressSanitizer + UndefinedBehaviorSanitizer (+ LeakSanitizer),
# built with g++ in ./build-asan. Any report fails its test; ctest's summary line ends the output.
#   bash scripts/sanitize.sh                 configure, build the tests, run them all
#   bash scripts/sanitize.sh -R scenario     the same, passing the arguments on to ctest
# Needs the packages of scripts/setup.sh. docs/testing.md says what is checked and how long it takes.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${CROWDBENCH_ASAN_BUILD:-build-asan}
jobs=${CROWDBENCH_JOBS:-$(nproc 2>/dev/null || echo 2)}

launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
echo "sanitize: configuring $build (g++, ASan + UBSan, -O1 -g, asserts on)" >&2
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Debug -DCROWDBENCH_SANITIZE=ON -DCROWDBENCH_BUILD_BENCH=OFF \
  "${launcher[@]}" >"$build.configure.log" 2>&1 ||
  { tail -40 "$build.configure.log" >&2; echo "sanitize: configure failed" >&2; exit 1; }
mv "$build.configure.log" "$build/configure.log"
echo "sanitize: building the tests ($jobs jobs; log: $build/build.log)" >&2
cmake --build "$build" -j"$jobs" >"$build/build.log" 2>&1 ||
  { tail -40 "$build/build.log" >&2; echo "sanitize: build failed (log: $build/build.log)" >&2; exit 1; }

# The tests' sanitizer options (fatal reports, leak checks) come with them from CMake
# (cmake/CrowdBench.cmake), so `ctest --test-dir build-asan` alone runs them the same way.
echo "sanitize: running the tests under ASan + UBSan + LSan" >&2
ctest --test-dir "$build" --output-on-failure -j2 "$@"

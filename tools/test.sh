#!/usr/bin/env bash
# The whole test suite: install what is missing, build (Release and, for the
# core, address+undefined sanitizers), run every test but the long physics
# checks (run those with: ctest --test-dir build -L long).
set -euo pipefail
cd "$(dirname "$0")/.."
tools/install_deps.sh --with-slurm
tools/install_python.sh  # what users get; the tests themselves use the package from this tree
source tools/env.sh
jobs=$(nproc)

echo "== build (Release)" >&2
tools/build.sh

echo "== build (sanitizers: core and scene tests)" >&2
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVIBROBED_SANITIZE=ON \
      -DVIBROBED_CORE_ONLY=ON >/dev/null
cmake --build build-asan -j"$jobs" --target core_tests scene_tests fuzz_corpus_tests

echo "== tests" >&2
status=0
ctest --test-dir build -LE long --output-on-failure -j"$jobs" --timeout 900 || status=1
echo "== sanitizer tests" >&2
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build-asan -LE long --output-on-failure -j"$jobs" --timeout 900 || status=1
exit "$status"

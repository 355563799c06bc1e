#!/usr/bin/env bash
# Fuzzes the scene and campaign parsers with libFuzzer (clang, address and
# undefined sanitizers). Usage: tools/fuzz.sh [seconds per target, default 300]
# Needs clang (Debian: apt-get install clang; tools/install_deps.sh lists it).
# Each target uses its dictionary, tests/fuzz/{scene,campaign}.dict: TOML
# syntax, every scene key and the hostile-input classes (deep nesting, extreme
# numbers, NUL, seeds; docs/RELIABILITY.md).
# New inputs that libFuzzer finds interesting are merged into a work corpus;
# crashes are written to build-fuzz/crashes/. Keep the interesting ones in
# tests/fuzz/corpus/ so the normal test suite replays them.
set -euo pipefail
cd "$(dirname "$0")/.."
command -v clang++ >/dev/null || { echo "tools/fuzz.sh: clang++ not found (apt-get install clang)" >&2; exit 2; }
seconds=${1:-300}
cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
      -DCMAKE_C_COMPILER=clang -DVIBROBED_FUZZ=ON -DVIBROBED_CORE_ONLY=ON >/dev/null
cmake --build build-fuzz -j"$(nproc)" --target scene_fuzzer campaign_fuzzer
mkdir -p build-fuzz/crashes
for kind in scene campaign; do
  work=build-fuzz/corpus-$kind
  mkdir -p "$work"
  seeds=(tests/fuzz/corpus/$kind)
  if [[ $kind == scene ]]; then seeds+=(campaigns/scenes); else seeds+=(campaigns); fi
  echo "== fuzzing $kind parser for $seconds s" >&2
  ASAN_OPTIONS=detect_leaks=1 build-fuzz/tests/fuzz/${kind}_fuzzer "$work" "${seeds[@]}" tests/bad_inputs \
    -dict=tests/fuzz/$kind.dict -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=4096 \
    -artifact_prefix=build-fuzz/crashes/$kind- -print_final_stats=1 2>&1 | tail -n 20
done

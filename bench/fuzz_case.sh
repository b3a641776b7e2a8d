#!/usr/bin/env bash
# Bounded libFuzzer run of the case reader, seeded with the shipped cases.
#
#   bash bench/fuzz_case.sh [seconds=60]
#
# Needs clang++ (Debian package clang; not installed by scripts/setup.sh, which builds with
# GCC). Builds into build-fuzz/ with every library instrumented (-fsanitize=fuzzer-no-link,
# address) and runs bench/fuzz_case for the given time; a crash leaves crash-* files in
# build-fuzz/ and a non-zero exit.
set -euo pipefail
cd "$(dirname "$0")/.."
secs=${1:-60}
command -v clang++ >/dev/null || { echo "bench/fuzz_case.sh: clang++ not found (apt-get install clang)" >&2; exit 2; }
cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang \
  -DCMAKE_CXX_COMPILER=clang++ -DSCOUR_FUZZ=ON -DSCOUR_BUILD_TESTS=OFF >/dev/null
cmake --build build-fuzz --target fuzz_case -j"$(nproc)"
mkdir -p build-fuzz/corpus
cp cases/*.toml build-fuzz/corpus/
cd build-fuzz
./bench/fuzz_case corpus -max_total_time="$secs" -max_len=4096 -rss_limit_mb=2048 -timeout=10

#!/usr/bin/env bash
# Fuzzes the firmware image validator with libFuzzer (clang 14) under ASan + UBSan.
#   tools/fuzz.sh [SECONDS] [libFuzzer options...]     default: 60 s, one job
# The seed corpus (valid images of several shapes) is generated at build time into
# build/fuzz/seeds; what libFuzzer finds is kept in build/fuzz/corpus, so repeated runs
# continue where the last one stopped. A longer campaign, e.g. an hour on two cores:
#   tools/fuzz.sh 3600 -jobs=2 -workers=2
# A crash input is written to build/fuzz/crash-*; replay it with any build:
#   build/host-debug/tests/fuzz/pvg_image_fuzz_replay build/fuzz/crash-<hash>
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift $(( $# > 0 ? 1 : 0 ))
bash tools/setup.sh >/dev/null
export PATH="/usr/bin:$PATH"

build=build/fuzz
cmake -S . -B "$build" -G Ninja \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DPVG_BUILD_HOST=OFF -DPVG_FUZZ=ON -DPVG_SANITIZE=ON \
  -DCMAKE_CXX_FLAGS="-fsanitize=fuzzer-no-link" >/dev/null
cmake --build "$build" -j "$(nproc)" --target pvg_image_fuzz pvg_image_fuzz_seeds

rm -rf "$build/seeds"
"$build/tests/fuzz/pvg_image_fuzz_seeds" "$build/seeds"
mkdir -p "$build/corpus"
log="$build/fuzz.log"
set +e
(cd "$build" && ./tests/fuzz/pvg_image_fuzz -max_total_time="$seconds" -max_len=12000 -print_final_stats=1 \
  -artifact_prefix=./ "$@" corpus seeds) >"$log" 2>&1
status=$?
set -e
grep -E '^#[0-9]+[[:space:]]+(INITED|DONE)|^stat::number_of_executed_units|^stat::peak_rss|ERROR|SUMMARY|Test unit written' "$log" || true
runs=$(grep -oP '^stat::number_of_executed_units:\s*\K[0-9]+' "$log" || echo 0)
echo "fuzz: ${runs} executions in ${seconds} s, corpus $(ls "$build/corpus" | wc -l) inputs (log: $log)"
exit "$status"

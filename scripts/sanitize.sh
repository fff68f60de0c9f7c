#!/usr/bin/env bash
# The sanitizer job (part of scripts/test.sh, so of CI): Weft built with clang under AddressSanitizer
# and UndefinedBehaviorSanitizer in build-sanitize/, then
#   1. core's tests under the sanitizers (but for the slowest, which the normal build runs),
#   2. every loader's libFuzzer target once over its seeds and the inputs that once crashed it
#      (tests/fuzz/corpus/, tests/fuzz/regressions/: the ctests fuzz.NAME),
#   3. every fuzz target for WEFT_FUZZ_SECONDS (default 45) from its seeds (tests/fuzz/corpus/),
#      two at a time, then the corpus it grew once more with leak checking.
# A crash leaves its input in build-sanitize/fuzz/crashes/ and fails the job.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${WEFT_FUZZ_SECONDS:-45}
build=build-sanitize
# Left to the normal build, where they take seconds: the kill tests and the generator's long
# simulations (5 minutes of the 12 that core's tests take under ASan here), and the real-model
# check (it needs models this machine does not have).
skipped="KilledJobs.*:Project.AWriterKilledAtAnyMoment*:Synth.AnArmInFront*:Presets/SynthPreset.*:RealModels.*"

cmake -S . -B $build -G Ninja -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g" -DWEFT_FUZZ=ON -DWEFT_BUILD_GUI=OFF -DWEFT_BUILD_BENCH=OFF
cmake --build $build --target weft_core_tests fuzz_targets

# One process per half of the tests (gtest's shards), not one per test: each start of a program
# linking LibTorch under ASan costs seconds.
echo "sanitize: core tests under ASan and UBSan"
mkdir -p $build/sanitized
for shard in 0 1; do
  GTEST_TOTAL_SHARDS=2 GTEST_SHARD_INDEX=$shard $build/bin/weft_core_tests \
    --gtest_filter="-$skipped" > $build/sanitized/shard$shard.log 2>&1 &
done
failed=0
for job in $(jobs -p); do wait "$job" || failed=1; done
grep -h -E "^\[  (PASSED|FAILED) " $build/sanitized/shard*.log
if [ $failed != 0 ]; then
  grep -h -B2 -A30 -E "ERROR: (Address|Leak|UndefinedBehavior)Sanitizer|runtime error|\[  FAILED  \]" \
    $build/sanitized/shard*.log | head -150
  echo "sanitize: core tests failed (logs: $build/sanitized/)"; exit 1
fi
ctest --test-dir $build --output-on-failure -j2 -L fuzz

echo "sanitize: each fuzz target for ${seconds} s"
mkdir -p $build/fuzz/crashes
targets=$(cd tests/fuzz/corpus && ls)
fuzz_one() { # TARGET: fuzz it from its seeds, then rerun what it grew with leak checking on
  local t=$1 grown=$build/fuzz/corpus/$1
  mkdir -p "$grown"
  # No leak checks while fuzzing (they slow every input); the corpus it grew is checked after.
  if ! ASAN_OPTIONS=detect_leaks=0 $build/bin/fuzz_"$t" \
      -max_total_time="$seconds" -timeout=20 -rss_limit_mb=3072 -detect_leaks=0 \
      -artifact_prefix=$build/fuzz/crashes/"$t"- -print_final_stats=1 \
      "$grown" tests/fuzz/corpus/"$t" > $build/fuzz/"$t".log 2>&1 ||
    ! $build/bin/fuzz_"$t" -runs=0 "$grown" >> $build/fuzz/"$t".log 2>&1; then
    echo "fuzz_$t: FOUND A CRASH (log: $build/fuzz/$t.log)"; tail -40 $build/fuzz/"$t".log; return 1
  fi
  echo "fuzz_$t: $(grep -o 'stat::number_of_executed_units: [0-9]*' $build/fuzz/"$t".log | grep -o '[0-9]*$') inputs in ${seconds} s, no crash"
}
export -f fuzz_one
export build seconds
printf '%s\n' $targets | xargs -P 2 -I{} bash -c 'fuzz_one {}'
echo "sanitize: ok"

#!/usr/bin/env bash
# Build the libFuzzer targets (clang, ASan + UBSan) and run each for SECONDS.
#
#   scripts/fuzz.sh SECONDS [TARGET...]   fuzz (default: every target), summary at the end;
#                                         FUZZ_SEED=N fixes libFuzzer's seed (make test: 1)
#   scripts/fuzz.sh merge [TARGET...]     merge the work corpora into core/fuzz/corpus/
#                                         (only inputs that reach new edges are added)
#
# Each target starts from the committed corpus (core/fuzz/corpus/NAME, read only) and the
# work corpus of earlier runs (build/fuzz/corpus/NAME, where new inputs go). A broken
# invariant, a sanitizer report or a hang stops it: the input is saved in
# build/fuzz/artifacts/NAME/ and the script fails after running the other targets. A new
# finding's reproducer goes to core/fuzz/findings/NAME/ (see the README there).
# Without clang's libFuzzer (scripts/ensure-system.sh installs it on Debian) it says so and
# skips. The summary (executions, executions per second) is also in build/fuzz/summary.txt.
set -uo pipefail
cd "$(dirname "$0")/.."
ALL=(plan sampler ff sos loop)
B=build/fuzz
what=${1:?usage: scripts/fuzz.sh SECONDS|merge [TARGET...]}
shift
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=("${ALL[@]}")

mkdir -p build
probe=$(mktemp -d)
printf '%s\n' '#include <stddef.h>' '#include <stdint.h>' \
  'int LLVMFuzzerTestOneInput(const uint8_t *d, size_t n) { (void)d; (void)n; return 0; }' >"$probe/t.c"
if ! clang -fsanitize=fuzzer,address,undefined "$probe/t.c" -o "$probe/t" >/dev/null 2>&1; then
  rm -rf "$probe"
  echo "fuzz: SKIPPED -- no clang with libFuzzer and the sanitizer runtimes here" \
    "(scripts/ensure-system.sh installs clang and libclang-rt-N-dev as root on Debian)"
  exit 0
fi
rm -rf "$probe"
cmake -S . -B $B -DCMAKE_C_COMPILER=clang -DCMAKE_BUILD_TYPE=Release -DSNAPFF_FUZZ=ON \
  >$B.configure.log 2>&1 || { cat $B.configure.log; exit 1; }
cmake --build $B -j 2 --target $(printf 'fuzz_%s ' "${targets[@]}") >$B.build.log 2>&1 ||
  { cat $B.build.log; exit 1; }

if [ "$what" = merge ]; then
  for t in "${targets[@]}"; do
    mkdir -p $B/corpus/$t core/fuzz/corpus/$t
    before=$(ls core/fuzz/corpus/$t | wc -l)
    $B/fuzz_$t -merge=1 -use_counters=0 core/fuzz/corpus/$t $B/corpus/$t >$B/merge_$t.log 2>&1
    echo "$t: corpus $before -> $(ls core/fuzz/corpus/$t | wc -l) inputs"
  done
  exit 0
fi

seconds=$what
# the longest input each target reads in full (see its header comment)
declare -A maxlen=([plan]=512 [sampler]=512 [ff]=12288 [sos]=8192 [loop]=16384)
failed=()
summary=$B/summary.txt
: >$summary
printf '%-8s %6s %12s %10s  %s\n' target time executions "exec/s" result | tee -a $summary
for t in "${targets[@]}"; do
  mkdir -p $B/corpus/$t $B/artifacts/$t
  log=$B/fuzz_$t.log
  $B/fuzz_$t -max_total_time="$seconds" -seed="${FUZZ_SEED:-0}" -timeout=10 -rss_limit_mb=2048 -max_len=${maxlen[$t]} \
    -print_final_stats=1 -artifact_prefix=$B/artifacts/$t/ \
    $B/corpus/$t core/fuzz/corpus/$t >"$log" 2>&1
  rc=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log")
  if [ $rc -eq 0 ]; then
    result=ok
  else
    result="FAILED (rc $rc): $(ls -t $B/artifacts/$t | head -1)"
    failed+=("$t")
  fi
  printf '%-8s %5ss %12s %10s  %s\n' "$t" "$seconds" "${execs:-?}" "${rate:-?}" "$result" | tee -a $summary
done
for t in "${failed[@]}"; do
  echo "---- fuzz_$t: $(ls -t $B/artifacts/$t/* | head -1)"
  grep -E -A4 "snapff fuzz: invariant|ERROR: (AddressSanitizer|libFuzzer)|runtime error" $B/fuzz_$t.log | head -20
  echo "replay: $B/fuzz_$t $(ls -t $B/artifacts/$t/* | head -1)"
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz: ${#failed[@]} target(s) failed: ${failed[*]}"
  exit 1
fi
echo "fuzz: ${#targets[@]} targets, ${seconds}s each, no finding"

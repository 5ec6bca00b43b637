#!/usr/bin/env bash
# Instructions per sample of the controller cycle (core/bench/bench_rt.c), counted by
# valgrind's callgrind over CYCLES cycles (default 10000, about 11 moves from rest): a count
# that repeats exactly from run to run, unlike a time. Built for the x86-64 baseline
# (the core at -O3, no -march=native: the count then depends on the compiler only, and valgrind does
# not know every vector extension of every CPU). Skips, saying so, without valgrind
# (scripts/ensure-system.sh installs it).
set -euo pipefail
cd "$(dirname "$0")/.."
cycles=${1:-10000}
B=build/callgrind
if ! command -v valgrind >/dev/null 2>&1; then
  echo "callgrind: SKIPPED -- valgrind is not installed (scripts/ensure-system.sh installs it)"
  exit 0
fi
mkdir -p build
cmake -S . -B $B -DCMAKE_BUILD_TYPE=Release -DSNAPFF_TESTS=OFF -DSNAPFF_NATIVE=OFF >/dev/null
cmake --build $B -j 2 --target bench_rt >/dev/null
valgrind --tool=callgrind --toggle-collect=rt_cycle --callgrind-out-file=$B/callgrind.out \
  $B/bench_rt --count "$cycles" >/dev/null 2>$B/callgrind.log
total=$(sed -n 's/.*Collected : *\([0-9]*\).*/\1/p' $B/callgrind.log)
incl() {
  callgrind_annotate --inclusive=yes $B/callgrind.out 2>/dev/null |
    awk -v f=":$1 " 'index($0, f) { gsub(",", "", $1); print $1; exit }'
}
per() { awk -v a="${1:-0}" -v n="$cycles" 'BEGIN { printf "%.1f", a / n }'; }
echo "callgrind (x86-64 baseline build, $cycles cycles): $(per "$total") instructions per sample" \
  "(loop step $(per "$(incl sf_loop_step)"), sampler step $(per "$(incl sf_sampler_step)")," \
  "Fig. 8 step $(per "$(incl sf_ff_step)"))"

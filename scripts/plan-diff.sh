#!/usr/bin/env bash
# The planner of the working tree against the one of a git revision, byte for byte:
#   scripts/plan-diff.sh REV [N [SEED]]     (default N = 1000000)
# Builds core/tests/plan_diff.c with both (the revision's public names prefixed by ref_), with
# the core's flags and -march=native as `make bench` builds it, and runs it. Exit status 1 if
# any plan differs. For changes to core/src/plan.c that must not change a plan.
set -euo pipefail
rev=${1:?usage: scripts/plan-diff.sh REV [N [SEED]]}
n=${2:-1000000}
seed=${3:-1}
root=$(cd "$(dirname "$0")/.." && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
git -C "$root" show "$rev:core/src/plan.c" > "$tmp/ref_plan.c"
cflags=(-std=c99 -O3 -march=native -ffp-contract=off -I"$root/core/include" -I"$root/core/src")
ren=()
for f in sf_plan_compute sf_plan_scale sf_plan_eval sf_plan_phase_of sf_plan_eval_phase sf__plan_compute_full; do
  ren+=(-D"$f=ref_$f")
done
cc "${cflags[@]}" "${ren[@]}" -c "$tmp/ref_plan.c" -o "$tmp/ref_plan.o"
cc "${cflags[@]}" -c "$root/core/src/plan.c" -o "$tmp/plan.o"
cc "${cflags[@]}" "$root/core/tests/plan_diff.c" "$tmp/plan.o" "$tmp/ref_plan.o" -lm -o "$tmp/plan_diff"
"$tmp/plan_diff" "$n" "$seed"

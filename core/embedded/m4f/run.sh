#!/usr/bin/env bash
# The core on an emulated Cortex-M4F (core/embedded/build.sh runs this after the libraries):
#   1. gen_coeffs (host, double) writes the reference axis's plant blocks and PD sections;
#   2. the self-test image build/embedded/m4f-selftest.elf: startup.c, the single-precision
#      case (selftest_case.c with the single library) and the double planner (selftest_plan.c
#      with the double library, both renamed dbl_* by objcopy so that one image holds both);
#   3. it runs on QEMU's mps2-an386 (-semihosting for its output, -icount shift=10 for exact
#      instruction counts, m4f_count.h), and the same sources run on the host with the same
#      flags (-std=c99 -O2 -ffp-contract=off);
#   4. report.py compares the two bit for bit, writes build/embedded/report.json and the table
#      of docs/embedded.md.
# Skips, saying so, where qemu-system-arm is missing (scripts/ensure-system.sh installs it).
set -euo pipefail
cd "$(dirname "$0")/../../.."
B=build/embedded
M=core/embedded/m4f
if ! command -v qemu-system-arm >/dev/null 2>&1; then
  echo "m4f self-test: SKIPPED -- qemu-system-arm is not installed" \
    "(scripts/ensure-system.sh installs it as root on Debian)"
  exit 0
fi
CPU="-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard"
FLAGS="-std=c99 -O2 -g -ffp-contract=off -Wall -Wextra -Werror -Icore/include -I$B -I$M"
HOSTCC=${CC:-cc}
core_sources=$(ls core/src/*.c | grep -v -E '/(design|eig)\.c$')

# 1. the reference loop's coefficients, in double on the host
$HOSTCC $FLAGS $M/gen_coeffs.c core/src/*.c -lm -o $B/gen_coeffs
$B/gen_coeffs >$B/ref_loop.h

# 2. the image
arm-none-eabi-gcc $CPU $FLAGS -DSF_M4F -c $M/startup.c -o $B/startup.o
arm-none-eabi-gcc $CPU $FLAGS -DSF_M4F -c $M/selftest_main.c -o $B/selftest_main.o
arm-none-eabi-gcc $CPU $FLAGS -DSF_M4F -DSF_SINGLE_PRECISION -c $M/selftest_case.c -o $B/selftest_case.o
arm-none-eabi-gcc $CPU $FLAGS -DSF_M4F -c $M/selftest_plan.c -o $B/selftest_plan.o
# every global the double library defines, and the planner part's entry, renamed dbl_*
{ arm-none-eabi-nm --defined-only -g $B/libsnapff_core_m4f_double.a | awk 'NF == 3 { print $3 }'; echo run_plan; } |
  sort -u | awk '{ print $1, "dbl_" $1 }' >$B/dbl.syms
arm-none-eabi-objcopy --redefine-syms=$B/dbl.syms $B/libsnapff_core_m4f_double.a $B/libsnapff_dbl.a
arm-none-eabi-objcopy --redefine-syms=$B/dbl.syms $B/selftest_plan.o $B/selftest_plan_dbl.o
arm-none-eabi-gcc $CPU -nostartfiles --specs=rdimon.specs -T $M/mps2-an386.ld -Wl,--gc-sections \
  $B/startup.o $B/selftest_main.o $B/selftest_case.o $B/selftest_plan_dbl.o \
  $B/libsnapff_core_m4f_single.a $B/libsnapff_dbl.a -lm -o $B/m4f-selftest.elf

# 3. target and host
set +e
timeout 600 qemu-system-arm -M mps2-an386 -nographic -semihosting -icount shift=10 \
  -kernel $B/m4f-selftest.elf >$B/m4f-target.txt 2>$B/m4f-qemu.log
target_rc=$?
set -e
$HOSTCC $FLAGS -DSF_SINGLE_PRECISION -DSELFTEST_HOST_MAIN $M/selftest_case.c $core_sources -lm -o $B/host_case
$HOSTCC $FLAGS -DSELFTEST_HOST_MAIN $M/selftest_plan.c $core_sources -lm -o $B/host_plan
{ $B/host_case && $B/host_plan; } >$B/m4f-host.txt

# what each part of the per-sample calls costs: a second run logging every instruction
# (one per translation block, -singlestep) inside the functions named, for report.py to
# attribute to the source's (inlined) functions with addr2line
ranges=$(for f in sf_sampler_step sf_plan_eval_phase eval_poly sf_ff_step_jerk dbl_run_plan; do
  arm-none-eabi-nm -S $B/m4f-selftest.elf | awk -v f="$f" '$4 == f { printf "0x%s+0x%s\n", $1, $2 }'
done | paste -sd,)
timeout 600 qemu-system-arm -M mps2-an386 -nographic -semihosting -singlestep -d exec,nochain \
  -dfilter "$ranges" -D $B/m4f-trace.log -kernel $B/m4f-selftest.elf >/dev/null 2>&1 || true

# 4. compare, report, table
python3 $M/report.py $B "$target_rc" docs/embedded.md
rm -f $B/m4f-trace.log

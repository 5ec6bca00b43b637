#!/usr/bin/env bash
# Cross-compile the C core for a Cortex-M4F (core/embedded/cortex-m4f.cmake: -mcpu=cortex-m4
# -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard; -std=c99, -O2 and the core's warnings with
# -Werror), in double and in single precision (SF_SINGLE_PRECISION), as static libraries, and
# prove from the symbol tables (arm-none-eabi-nm) that
#   - no heap, stdio, exit or abort symbol is referenced (nor assert's __assert_func),
#   - no object has mutable static data (.data / .bss: no globals),
#   - in single precision, the per-sample modules (filter, loop, sampler, feedforward) call no
#     double-precision soft-float routine (__aeabi_d*): their arithmetic runs on the FPU;
# then print code and data size per module (arm-none-eabi-size) and the deepest stack frame
# of each (-fstack-usage); then run the self-test image on QEMU's mps2-an386 (m4f/run.sh:
# outputs bit for bit against the host's, exact instruction counts, build/embedded/report.json
# and the table of docs/embedded.md). Skips, saying so, only when the cross compiler (or, for
# the self-test, qemu-system-arm) is not installed (scripts/ensure-system.sh installs
# gcc-arm-none-eabi, libnewlib-arm-none-eabi and qemu-system-arm).
set -euo pipefail
cd "$(dirname "$0")/../.."
B=build/embedded
if ! command -v arm-none-eabi-gcc >/dev/null 2>&1; then
  echo "embedded: SKIPPED -- arm-none-eabi-gcc is not installed" \
    "(scripts/ensure-system.sh installs gcc-arm-none-eabi as root on Debian)"
  exit 0
fi
mkdir -p build
cmake -S . -B $B -DCMAKE_TOOLCHAIN_FILE=core/embedded/cortex-m4f.cmake -DSNAPFF_EMBEDDED=ON \
  -DCMAKE_BUILD_TYPE=Release >$B.configure.log 2>&1 || { cat $B.configure.log; exit 1; }
cmake --build $B -j 2 --target snapff_core_m4f_double snapff_core_m4f_single >$B.build.log 2>&1 ||
  { cat $B.build.log; exit 1; }
echo "embedded: $(arm-none-eabi-gcc --version | head -1)"
echo "  flags: -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard -std=c99 -O2 -Werror (core warnings)"

forbidden='^(malloc|free|calloc|realloc|reallocf|memalign|aligned_alloc|posix_memalign|_malloc_r|_free_r|_calloc_r|_realloc_r|sbrk|_sbrk|printf|fprintf|sprintf|snprintf|vprintf|vfprintf|vsprintf|vsnprintf|puts|fputs|putchar|putc|fputc|fopen|fclose|fread|fwrite|fflush|fseek|ftell|remove|rename|perror|iprintf|fiprintf|siprintf|exit|_exit|_Exit|abort|atexit|__assert_func|__assert|raise|signal)$'
# what a controller runs per sample (and the block versions of it)
per_sample="sf_sampler_step sf_sampler_process sf_plan_eval_phase sf_plan_phase_of sf_ff_step
  sf_ff_process sf_sos_step sf_sos_process sf_plant_step sf_plant_process sf_loop_step sf_loop_process"
status=0
for v in double single; do
  lib=$B/libsnapff_core_m4f_$v.a
  # symbols the objects use and the library does not define: libm, libgcc, string.h
  defined=$(arm-none-eabi-nm --defined-only "$lib" | awk 'NF == 3 { print $3 }' | sort -u)
  und=$(arm-none-eabi-nm -u "$lib" | awk '$1 == "U" { print $2 }' | sort -u | comm -23 - <(printf '%s\n' "$defined"))
  bad=$(printf '%s\n' "$und" | grep -E "$forbidden" || true)
  data=$(arm-none-eabi-nm "$lib" | awk '$2 ~ /^[bBdD]$/ { print $3 }' || true)
  echo
  echo "== $v precision: $lib"
  echo "  external symbols used: $(printf '%s ' $und)"
  if [ -n "$bad" ]; then
    echo "  FAIL: heap / stdio / exit symbols referenced: $(printf '%s ' $bad)"
    status=1
  else
    echo "  ok: no heap (malloc, free, calloc, realloc), stdio (printf, puts, fopen, ...), exit or abort"
  fi
  if [ -n "$data" ]; then
    echo "  FAIL: mutable static data: $(printf '%s ' $data)"
    status=1
  else
    echo "  ok: no mutable static data (.data, .bss)"
  fi
  if [ $v = single ]; then
    # each function has its own section (-ffunction-sections): its relocations are its calls
    soft=()
    for fn in $per_sample; do
      o=$(grep -l -P ":${fn}\t" $B/CMakeFiles/snapff_core_m4f_single.dir/core/src/*.c.su | head -1)
      o=${o%.su}.obj
      calls=$(arm-none-eabi-objdump -r -j ".text.$fn" "$o" 2>/dev/null |
        awk '$2 ~ /CALL|JUMP/ { print $3 }' | sort -u)
      dbl=$(printf '%s\n' $calls | grep -E '^__aeabi_(d|[lu]*2d)' || true)
      if [ -n "$dbl" ]; then
        echo "  FAIL: $fn calls double-precision soft float: $(printf '%s ' $dbl)"
        status=1
      fi
      [ -z "$calls" ] || soft+=("$fn -> $(printf '%s ' $calls)")
    done
    echo "  ok: the per-sample functions use no double-precision soft float (FPU only); their calls:"
    for c in "${soft[@]}"; do echo "    $c"; done
  fi
  echo "  size per module [bytes] (text = code + constants; data, bss = RAM; stack = the"
  echo "  module's deepest function frame, callees not included):"
  printf '    %-12s %6s %5s %5s %6s  %s\n' module text data bss stack "(function)"
  dir=$B/CMakeFiles/snapff_core_m4f_$v.dir/core/src
  for o in $dir/*.c.obj; do
    m=$(basename "$o" .c.obj)
    deep=$(awk -F'\t' '{ n = split($1, p, ":"); if ($2 + 0 >= s) { s = $2 + 0; f = p[n] } } END { print s + 0, f }' "$dir/$m.c.su")
    arm-none-eabi-size "$o" | awk -v m="$m" -v d="$deep" 'NR == 2 { split(d, x, " ");
      printf "    %-12s %6d %5d %5d %6d  (%s)\n", m, $1, $2, $3, x[1], x[2] }'
  done
  arm-none-eabi-size -t "$lib" | awk 'END { printf "    %-12s %6d %5d %5d\n", "total", $1, $2, $3 }'
  printf '  per-cycle frames [bytes]:'
  for fn in sf_sampler_step sf_plan_eval_phase sf_ff_step sf_loop_step sf_sos_step; do
    printf ' %s %s' "$fn" "$(cat $dir/*.su | awk -F'\t' -v f="$fn" '{ n = split($1, p, ":"); if (p[n] == f) print $2 }')"
  done
  echo
done
# the core executed on an emulated Cortex-M4F: outputs against the host's, instruction counts
echo
./core/embedded/m4f/run.sh || status=1
exit $status

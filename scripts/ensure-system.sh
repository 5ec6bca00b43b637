#!/usr/bin/env bash
# System packages snapff needs to build: a C and C++ compiler, CMake, make and Python's venv;
# and those its checks need (make test, make fuzz, make bench): clang with libFuzzer and its
# sanitizer runtimes (the fuzz targets), the Arm cross compiler with newlib (the Cortex-M4F
# build of the core) and QEMU for Arm (the core run on an emulated Cortex-M4F, its
# mps2-an386 board), LinuxCNC's uspace build with its development files (the HAL component;
# without recommends, which would pull a real-time kernel and Qt), valgrind (the instruction
# count per sample) and Chromium with its
# WebDriver (the browser tests: headless, offline, Debian's chromium and chromium-driver), and
# the page's WebAssembly build (web/build.sh: clang for wasm32 with lld, wasi-libc and the
# wasm32 compiler builtins, and npm for uPlot).
# Installs what is missing with apt-get (Debian/Ubuntu, as root); elsewhere says what to install.
# A build package missing stops here; a check's tool that cannot be installed is reported, and
# the step that needs it then says it skips (it never skips where apt-get can install it).
set -euo pipefail
need=()
command -v cc >/dev/null 2>&1 || need+=(gcc)
command -v c++ >/dev/null 2>&1 || need+=(g++)
command -v cmake >/dev/null 2>&1 || need+=(cmake)
command -v make >/dev/null 2>&1 || need+=(make)
python3 -c "import venv, ensurepip" >/dev/null 2>&1 || need+=(python3-venv)

# clang links a libFuzzer target with ASan and UBSan? (Debian ships the runtimes apart from
# clang, in libclang-rt-N-dev, N the clang major version.)
fuzzer_links() {
  command -v clang >/dev/null 2>&1 || return 1
  local dir rc
  dir=$(mktemp -d)
  printf '%s\n' '#include <stddef.h>' '#include <stdint.h>' \
    'int LLVMFuzzerTestOneInput(const uint8_t *d, size_t n) { (void)d; (void)n; return 0; }' \
    >"$dir/t.c"
  clang -fsanitize=fuzzer,address,undefined "$dir/t.c" -o "$dir/t" >/dev/null 2>&1 && rc=0 || rc=1
  rm -rf "$dir"
  return $rc
}
# clang links a C file with libm for wasm32-wasi (web/build.sh's probe)?
wasm_links() {
  command -v clang >/dev/null 2>&1 || return 1
  local dir rc
  dir=$(mktemp -d)
  printf '#include <math.h>\ndouble f(double x) { return sin(x) + exp(x); }\n' >"$dir/t.c"
  clang --target=wasm32-wasi --sysroot=/usr -O2 -nostartfiles -Wl,--no-entry -Wl,--export=f \
    -o "$dir/t.wasm" "$dir/t.c" -lm >/dev/null 2>&1 && rc=0 || rc=1
  rm -rf "$dir"
  return $rc
}
want=()
command -v clang >/dev/null 2>&1 || want+=(clang)
command -v wasm-ld >/dev/null 2>&1 || want+=(lld)
[ -e /usr/lib/wasm32-wasi/libm.a ] || want+=(wasi-libc)
command -v npm >/dev/null 2>&1 || want+=(npm)
command -v arm-none-eabi-gcc >/dev/null 2>&1 || want+=(gcc-arm-none-eabi)
[ -e /usr/lib/arm-none-eabi/include/math.h ] || want+=(libnewlib-arm-none-eabi)
command -v qemu-system-arm >/dev/null 2>&1 || want+=(qemu-system-arm)
command -v halcompile >/dev/null 2>&1 || want+=(linuxcnc-uspace linuxcnc-uspace-dev)
command -v valgrind >/dev/null 2>&1 || want+=(valgrind)
command -v chromium >/dev/null 2>&1 || want+=(chromium)
command -v chromedriver >/dev/null 2>&1 || want+=(chromium-driver)

can_apt=0
if command -v apt-get >/dev/null 2>&1 && [ "$(id -u)" = 0 ]; then can_apt=1; fi
updated=0
apt_install() {
  if [ $updated = 0 ]; then apt-get update -qq; updated=1; fi
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "$@" >/dev/null
}

if [ ${#need[@]} -gt 0 ]; then
  if [ $can_apt = 1 ]; then
    echo "installing system packages: ${need[*]}"
    apt_install "${need[@]}"
  else
    echo "snapff needs these system packages: ${need[*]} (install them, then re-run make)" >&2
    exit 1
  fi
fi

if [ ${#want[@]} -gt 0 ] && [ $can_apt = 1 ]; then
  echo "installing system packages for the checks: ${want[*]}"
  apt_install "${want[@]}" || echo "warning: could not install ${want[*]}" >&2
fi
if ! fuzzer_links && command -v clang >/dev/null 2>&1 && [ $can_apt = 1 ]; then
  major=$(clang -dumpversion | cut -d. -f1)
  echo "installing system packages for the checks: libclang-rt-$major-dev"
  apt_install "libclang-rt-$major-dev" || echo "warning: could not install libclang-rt-$major-dev" >&2
fi

if ! wasm_links && command -v clang >/dev/null 2>&1 && [ $can_apt = 1 ]; then
  major=$(clang -dumpversion | cut -d. -f1)
  echo "installing system packages for the page: libclang-rt-$major-dev-wasm32"
  apt_install "libclang-rt-$major-dev-wasm32" || echo "warning: could not install libclang-rt-$major-dev-wasm32" >&2
fi

missing=()
fuzzer_links || missing+=("clang with libFuzzer (clang, libclang-rt-N-dev)")
command -v arm-none-eabi-gcc >/dev/null 2>&1 && [ -e /usr/lib/arm-none-eabi/include/math.h ] ||
  missing+=("gcc-arm-none-eabi, libnewlib-arm-none-eabi")
command -v qemu-system-arm >/dev/null 2>&1 || missing+=("qemu-system-arm (the M4F self-test)")
command -v halcompile >/dev/null 2>&1 || missing+=("linuxcnc-uspace, linuxcnc-uspace-dev (the HAL component)")
command -v valgrind >/dev/null 2>&1 || missing+=(valgrind)
command -v chromium >/dev/null 2>&1 && command -v chromedriver >/dev/null 2>&1 ||
  missing+=("chromium, chromium-driver")
wasm_links || missing+=("clang for wasm32 (clang, lld, wasi-libc, libclang-rt-N-dev-wasm32; the page)")
command -v npm >/dev/null 2>&1 || missing+=("npm (the page's uPlot)")
if [ ${#missing[@]} -gt 0 ]; then
  echo "warning: not installed: ${missing[*]}; the checks that need them will skip" >&2
fi
exit 0

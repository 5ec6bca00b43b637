#!/usr/bin/env bash
# The assets of `snapff page`, into the folder OUT (CMake runs this when it builds the Python
# package, which ships OUT's files in snapff/web/):
#   snapff_page.wasm  the C core and its design library (core/src/*.c) and the page's shim (web/snapff_page.c), built by
#                     clang for wasm32-wasi with wasm-ld, libm from wasi-libc: no imports, no
#                     heap; the same sources and flags (-std=c99 -ffp-contract=off) as the
#                     Python extension.
#   uPlot.iife.min.js, uPlot.min.css, uPlot.LICENSE
#                     the charting library, from the npm registry (`npm pack`, a pinned version
#                     checked against its pinned integrity hash), kept in OUT/../npm so that a
#                     rebuild does not fetch it again.
# Nothing else is downloaded. When a tool is missing (scripts/ensure-system.sh installs them on
# Debian as root), OUT/UNAVAILABLE says which and the script succeeds: the package builds without
# the page, and `snapff page` and its tests say why there is none. A compile error fails.
set -euo pipefail
out=${1:?usage: web/build.sh OUT_DIR}
root=$(cd "$(dirname "$0")/.." && pwd)
UPLOT_VERSION=1.6.32
UPLOT_INTEGRITY=sha512-KIMVnG68zvu5XXUbC4LQEPnhwOxBuLyW1AHtpm6IKTXImkbLgkMy+jabjLgSLMasNuGGzQm/ep3tOkyTxpiQIw==
CLANG=${CLANG:-clang}
# Debian's wasi-libc puts its headers in /usr/include/wasm32-wasi and its libraries in
# /usr/lib/wasm32-wasi: the sysroot is /usr. The WASI SDK's layout works with WASI_SYSROOT.
WASI_SYSROOT=${WASI_SYSROOT:-/usr}

mkdir -p "$out"
rm -f "$out/UNAVAILABLE"
unavailable() {
  echo "$*" >"$out/UNAVAILABLE"
  rm -f "$out/snapff_page.wasm"
  echo "warning: snapff page: $*" >&2
  exit 0
}

command -v "$CLANG" >/dev/null 2>&1 ||
  unavailable "no clang: the page's WebAssembly needs clang with lld and wasi-libc (Debian: clang lld wasi-libc libclang-rt-N-dev-wasm32)"
command -v npm >/dev/null 2>&1 || unavailable "no npm: the page bundles uPlot from the npm registry (Debian: npm)"

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
printf '#include <math.h>\ndouble f(double x) { return sin(x) + exp(x); }\n' >"$tmp/probe.c"
if ! "$CLANG" --target=wasm32-wasi --sysroot="$WASI_SYSROOT" -O2 -nostartfiles -Wl,--no-entry \
     -Wl,--export=f -o "$tmp/probe.wasm" "$tmp/probe.c" -lm 2>"$tmp/probe.log"; then
  unavailable "clang cannot link for wasm32-wasi ($(head -c 300 "$tmp/probe.log" | tr '\n' ' ')): install lld, wasi-libc and libclang-rt-N-dev-wasm32"
fi

# -O2, C99, no FMA contraction: the core's own flags (CMakeLists.txt), so that the numbers are the
# extension's. Under wasm32 the core's GNU vectors are lowered to scalars, which the core
# guarantees gives the same bits (docs/architecture.md, "One order of operations").
"$CLANG" --target=wasm32-wasi --sysroot="$WASI_SYSROOT" -std=c99 -O2 -ffp-contract=off \
  -Wall -Wextra -Wpedantic -Werror -Wconversion -Wdouble-promotion -Wshadow -Wstrict-prototypes \
  -I"$root/core/include" -nostartfiles -Wl,--no-entry -Wl,--strip-all \
  -o "$tmp/snapff_page.wasm" "$root/web/snapff_page.c" "$root"/core/src/*.c -lm
mv "$tmp/snapff_page.wasm" "$out/snapff_page.wasm"

# uPlot: the registry's tarball, checked against the integrity this file pins.
cache="$out/../npm"
tgz="$cache/uplot-$UPLOT_VERSION.tgz"
check() {
  [ "$(python3 -c 'import base64, hashlib, sys; print("sha512-" + base64.b64encode(hashlib.sha512(open(sys.argv[1], "rb").read()).digest()).decode())' "$1")" = "$UPLOT_INTEGRITY" ]
}
if [ ! -f "$tgz" ] || ! check "$tgz"; then
  mkdir -p "$cache"
  (cd "$tmp" && npm pack "uplot@$UPLOT_VERSION" --silent >/dev/null 2>"$tmp/npm.log") ||
    unavailable "npm pack uplot@$UPLOT_VERSION failed: $(head -c 300 "$tmp/npm.log" | tr '\n' ' ')"
  check "$tmp/uplot-$UPLOT_VERSION.tgz" ||
    { echo "error: uplot-$UPLOT_VERSION.tgz from the registry does not match $UPLOT_INTEGRITY" >&2; exit 1; }
  mv "$tmp/uplot-$UPLOT_VERSION.tgz" "$tgz"
fi
tar -xzf "$tgz" -C "$tmp" package/dist/uPlot.iife.min.js package/dist/uPlot.min.css package/LICENSE
cp "$tmp/package/dist/uPlot.iife.min.js" "$tmp/package/dist/uPlot.min.css" "$out/"
cp "$tmp/package/LICENSE" "$out/uPlot.LICENSE"
echo "$UPLOT_VERSION" >"$out/uPlot.VERSION"

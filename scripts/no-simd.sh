#!/usr/bin/env bash
# The library without its SIMD paths (-DSPHMAP_NO_SIMD=ON: what a CPU other than x86 builds):
# builds it in build-nosimd, runs the resampler, fast-path, projection and blur tests there, and
# checks that its conversions and blurs agree with the default build's (build/, built first with
# scripts/setup.sh) to a relative RMSE of 1e-6 with `sphmap compare`.
# Where aarch64-linux-gnu-g++ is installed (Debian g++-aarch64-linux-gnu), every library source is
# also compiled for 64-bit ARM (syntax and types only: the ARM libraries are not installed).
#
# Usage: scripts/no-simd.sh            (about 6 min on 2 cores)
set -euo pipefail
cd "$(dirname "$0")/.."
DEF=build NS=build-nosimd
[[ -x $DEF/bin/sphmap ]] || { echo "scripts/no-simd.sh: $DEF/bin/sphmap is missing; run scripts/setup.sh first" >&2; exit 1; }
cmake -S . -B "$NS" -G Ninja -DCMAKE_BUILD_TYPE=Release -DSPHMAP_NO_SIMD=ON \
      -DSPHMAP_BUILD_VIEWER=OFF -DSPHMAP_BUILD_BENCH=OFF >/dev/null
cmake --build "$NS" -j2 --target sphmap_cli test_resample test_fast_path test_projection test_blur \
      test_stress_resample test_compare
ctest --test-dir "$NS" -j2 --output-on-failure --timeout 900 -R "Resample|FastPath|Projection|Blur|Compare"

# The same outputs from both builds. Positions from the AVX2 direction kernels differ from the
# portable ones by their stated error (docs/performance.md: 1e-12 of the image size, float atan2
# where a caller allows a position tolerance), so outputs agree to that, not bit for bit.
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
check() {  # name, then the sphmap arguments after the output
  local name=$1; shift
  "$DEF/bin/sphmap" "$@" -o "$tmp/$name.default.exr" -q
  "$NS/bin/sphmap" "$@" -o "$tmp/$name.nosimd.exr" -q
  local e
  e=$("$DEF/bin/sphmap" compare "$tmp/$name.nosimd.exr" "$tmp/$name.default.exr" --json -q |
      /usr/bin/python3 -c 'import json, sys; print(json.load(sys.stdin)["all"]["rel_rmse"])')
  if awk -v e="$e" 'BEGIN { exit !(e <= 1e-6) }'; then
    echo "  $name: rel RMSE $e"
  else
    echo "  $name: rel RMSE $e > 1e-6  FAIL"; fail=1
  fi
}
echo "scripts/no-simd.sh: the no-SIMD build against the default build"
for f in nearest bilinear bicubic area; do
  for to in sphere cube angular; do
    check "${f}_$to" convert data/courtyard.exr --to "$to" --size 256 --filter "$f"
  done
done
check blur_sigma8 blur data/courtyard.exr --sigma 8 --to sphere --size 256
check blur_ggx blur data/courtyard.exr --ggx 0.3 --to latlong --size 256x128

if command -v aarch64-linux-gnu-g++ >/dev/null; then
  echo "scripts/no-simd.sh: compiling the library for aarch64 (syntax and types)"
  for f in lib/src/*.cpp lib/src/*/*.cpp; do
    [[ $f == lib/src/io/oiio_module.cpp ]] && continue  # OpenImageIO's headers only, no SIMD
    aarch64-linux-gnu-g++ -std=c++20 -fsyntax-only -DGLM_FORCE_XYZW_ONLY -Ilib/include -Ilib/src \
      -idirafter /usr/include -idirafter /usr/include/opencv4 -idirafter /usr/include/Imath \
      -idirafter /usr/include/OpenEXR "$f" || { echo "  $f: FAIL"; fail=1; }
  done
else
  echo "scripts/no-simd.sh: aarch64-linux-gnu-g++ not installed: the ARM compile was NOT RUN"
fi
((fail == 0)) && echo "scripts/no-simd.sh: passed" || { echo "scripts/no-simd.sh: FAILED"; exit 1; }

#!/usr/bin/env bash
# CTest "Install.PackageExamplesAndPython": the installed tree is a package others build on.
#   1. cmake --install into BUILD/test_tmp/install/prefix, then move the tree elsewhere (what
#      was baked in must be relative) and check that no file holds the build folder's path;
#   2. build examples/ against the moved tree from separate build folders, through
#      find_package (libsphmap.so and libsphmap.a) and through pkg-config, and run them: their
#      outputs must equal, value for value, what the installed sphmap command writes;
#   3. import the Python module from the moved tree (PYTHONPATH) and check that it opened the
#      I/O module of that tree.
# Usage: install_test.sh BUILD SOURCE PYTHON LIBDIR PYDIR   (PYTHON empty: the module is not built;
#        LIBDIR, PYDIR: the library and Python folders under the prefix, as configured)
set -euo pipefail
BUILD=$(cd "$1" && pwd)
SRC=$(cd "$2" && pwd)
PYTHON=$3
LIB=$4
PYDIR=$5
T=$BUILD/test_tmp/install
rm -rf "$T"
mkdir -p "$T"
unset SPHMAP_IO_MODULE LD_LIBRARY_PATH PYTHONPATH
step() { echo "== $*"; }
die() { echo "FAIL: $*" >&2; exit 1; }

step "cmake --install to $T/prefix, moved to $T/moved"
cmake --install "$BUILD" --prefix "$T/prefix" >"$T/install.log"
mv "$T/prefix" "$T/moved"
P=$T/moved
for f in bin/sphmap $LIB/libsphmap.a $LIB/libsphmap.so $LIB/libsphmap_io.so include/sphmap/projection.h \
         $LIB/cmake/sphmap/sphmapConfig.cmake $LIB/cmake/sphmap/sphmapTargets.cmake $LIB/pkgconfig/sphmap.pc \
         share/sphmap/shaders; do
  [[ -e $P/$f ]] || die "the install has no $f"
done
# Every public header, and every shader, is installed.
for h in "$SRC"/lib/include/sphmap/*.h; do [[ -f $P/include/sphmap/$(basename "$h") ]] || die "header $(basename "$h") not installed"; done
for s in "$SRC"/shaders/*; do [[ -f $P/share/sphmap/shaders/$(basename "$s") ]] || die "shader $(basename "$s") not installed"; done
# Relocatable: no installed file names the build folder (run paths, config files, strings).
if grep -rlaF "$BUILD" "$P"; then die "the files above hold the build path $BUILD"; fi
if grep -rlaF "$T/prefix" "$P"; then die "the files above hold the install path before the move"; fi

step "the installed sphmap command, moved"
"$P/bin/sphmap" convert "$SRC/data/courtyard.exr" -o "$T/ref_sphere.exr" --from latlong --to sphere --size 128 \
  --filter bilinear --quiet
"$P/bin/sphmap" blur "$T/ref_sphere.exr" -o "$T/ref_glossy.exr" --from sphere --sigma 8 --quiet

# Compares two EXRs value for value with the installed command: rel RMSE and max |a-b| both 0.
same() {
  local json
  json=$("$P/bin/sphmap" --quiet compare "$1" "$2" --from-a sphere --from-b sphere --json)
  grep -q '"rel_rmse": 0\.0,' <<<"$json" && grep -q '"max_abs": 0\.0,' <<<"$json" ||
    die "$1 differs from $2: $json"
}
run_example() {  # NAME BINARY
  "$2" "$SRC/data/courtyard.exr" "$T/$1_sphere.exr" "$T/$1_glossy.exr" 128 8
  same "$T/$1_sphere.exr" "$T/ref_sphere.exr"
  same "$T/$1_glossy.exr" "$T/ref_glossy.exr"
}

step "examples/ through find_package (separate build folder)"
cmake -S "$SRC/examples" -B "$T/example-cmake" -G Ninja -DCMAKE_PREFIX_PATH="$P" >"$T/example-cmake.log" ||
  { cat "$T/example-cmake.log"; die "configuring examples/ against the install failed"; }
cmake --build "$T/example-cmake" >>"$T/example-cmake.log" || { cat "$T/example-cmake.log"; die "building examples/ failed"; }
# The shared build links the installed libsphmap.so, the static one none.
# (ldd's output kept first: `ldd | grep -q` fails under pipefail when grep exits early.)
libs=$(ldd "$T/example-cmake/sphere_glossy")
grep -qF "$P/$LIB/libsphmap.so" <<<"$libs" || die "sphere_glossy does not load $P/$LIB/libsphmap.so: $libs"
libs=$(ldd "$T/example-cmake/sphere_glossy_static")
if grep -q libsphmap <<<"$libs"; then die "sphere_glossy_static links libsphmap.so: $libs"; fi
run_example cmake "$T/example-cmake/sphere_glossy"
run_example cmake_static "$T/example-cmake/sphere_glossy_static"

step "examples/ through pkg-config (separate build folder)"
mkdir -p "$T/example-pkgconfig"
export PKG_CONFIG_PATH=$P/$LIB/pkgconfig
version=$("$P/bin/sphmap" --version)  # "sphmap 0.1.0"
[[ $(pkg-config --modversion sphmap) == "${version##* }" ]] ||
  die "sphmap.pc's version $(pkg-config --modversion sphmap) is not the command's ($version)"
# shellcheck disable=SC2046
c++ -std=c++17 -O2 "$SRC/examples/sphere_glossy.cpp" -o "$T/example-pkgconfig/sphere_glossy" $(pkg-config --cflags --libs sphmap)
run_example pkgconfig "$T/example-pkgconfig/sphere_glossy"

if [[ -z $PYTHON ]]; then
  step "the Python module is not built (SPHMAP_BUILD_PYTHON=OFF): not checked"
else
  step "the Python module from $P/$PYDIR"
  PYTHONPATH=$P/$PYDIR "$PYTHON" - "$P" "$SRC" "$T" "$LIB" "$PYDIR" <<'EOF'
import sys
prefix, src, tmp, lib, pydir = sys.argv[1:6]
import sphmap
assert sphmap.__file__.startswith(f"{prefix}/{pydir}/"), sphmap.__file__
env = sphmap.load(src + "/data/courtyard.exr")
ball = sphmap.convert(env, "latlong", "sphere", size=128, filter="bilinear")
ref = sphmap.load(tmp + "/ref_sphere.exr")
assert (ball == ref).all(), "the module's sphere map differs from the installed command's"
# The I/O module this process opened is the moved install's, found beside its libsphmap.so
# (EXR goes through OpenEXR directly; a TIFF through the module).
sphmap.save(tmp + "/module_check.tif", ball)
maps = open("/proc/self/maps").read()
loaded = sorted({l.split()[-1] for l in maps.splitlines() if "libsphmap" in l})
assert f"{prefix}/{lib}/libsphmap_io.so" in loaded and f"{prefix}/{lib}/libsphmap.so.{sphmap.__version__}" in loaded, loaded
print("python: sphmap", sphmap.__version__, "from", sphmap.__file__, "; opened", ", ".join(loaded))
EOF
fi
echo "install test: passed"

#!/bin/sh
# The README's sphmap-view pictures: lecture vs corrected, the five blend modes (both shader
# sets), sharp vs glossy. Headless (xvfb-run -a), so it runs on a machine without a display.
#   viewer/make_screenshots.sh BIN_DIR MAP GLOSSY_PATTERN MESH_DIR OUT_DIR
# e.g. viewer/make_screenshots.sh build/bin out/probe.exr 'out/glossy_%d.exr' data/meshes docs/img
# MAP: any layout (converted to a sphere map on load); GLOSSY_PATTERN: a chain from
# `sphmap blur MAP -o PATTERN --levels N`. Needs xvfb-run; oiiotool (openimageio-tools) joins
# the panels into one picture per figure.
set -eu
bin=$1 map=$2 glossy=$3 meshes=$4 out=$5
mkdir -p "$out"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
shot() {  # name, then sphmap-view options
  name=$1
  shift
  xvfb-run -a -s "-screen 0 1024x768x24" "$bin/sphmap-view" "$@" --quiet --screenshot "$tmp/$name.png"
}
# 1. Lecture vs corrected: the rotated bunny close up. The lecture maps with the object-space
#    normal (the reflections do not turn with the mesh), per vertex (facets), with w = 1.
for set in lecture corrected; do
  shot "lc_$set" "$map" --mesh "$meshes/bunny.obj" --rotate 70,0,0 --distance 2.4 --blend replace \
       --shader "$set" --background --size 360x300
done
# 2. The blend modes on the teapot, lecture (top row) and corrected (bottom row).
for set in lecture corrected; do
  for mode in blend modulate decal add replace; do
    shot "bm_${set}_$mode" "$map" --mesh "$meshes/teapot.obj" --view 30,20 --blend "$mode" --shader "$set" \
         --color 0.9,0.45,0.2 --size 220x180
  done
done
# 3. Sharp vs glossy: the bunny at roughness 0, 0.1, 0.3, 0.6 (levels picked or mixed).
for r in 0 0.1 0.3 0.6; do
  shot "gl_$r" "$glossy" --mesh "$meshes/bunny.obj" --view -20,10 --blend replace --roughness "$r" \
       --size 240x200
done
if command -v oiiotool >/dev/null 2>&1; then
  oiiotool "$tmp/lc_lecture.png" "$tmp/lc_corrected.png" --mosaic:pad=4 2x1 -o "$out/view_lecture_vs_corrected.png"
  oiiotool "$tmp"/bm_lecture_blend.png "$tmp"/bm_lecture_modulate.png "$tmp"/bm_lecture_decal.png \
           "$tmp"/bm_lecture_add.png "$tmp"/bm_lecture_replace.png \
           "$tmp"/bm_corrected_blend.png "$tmp"/bm_corrected_modulate.png "$tmp"/bm_corrected_decal.png \
           "$tmp"/bm_corrected_add.png "$tmp"/bm_corrected_replace.png \
           --mosaic:pad=4 5x2 -o "$out/view_blend_modes.png"
  oiiotool "$tmp/gl_0.png" "$tmp/gl_0.1.png" "$tmp/gl_0.3.png" "$tmp/gl_0.6.png" --mosaic:pad=4 4x1 \
           -o "$out/view_sharp_vs_glossy.png"
else
  echo "make_screenshots.sh: oiiotool not found; leaving the panels separate" >&2
  cp "$tmp"/*.png "$out/"
fi
echo "wrote $out/view_lecture_vs_corrected.png, view_blend_modes.png, view_sharp_vs_glossy.png"

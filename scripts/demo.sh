#!/usr/bin/env bash
# The main job on the bundled sample, end to end: a mirror-ball photo cropped to an environment,
# converted to every layout, glossy levels made from it, and previews on a mesh.
# Usage: scripts/demo.sh [build-dir] [out-dir]      (defaults: build, out)
set -euo pipefail
cd "$(dirname "$0")/.."
B=${1:-build}/bin
O=${2:-out}
mkdir -p "$O"
step() { echo; echo "== $*"; }

step "1. crop: find the ball in data/gene_miller.jpg and unwrap it to a latlong"
"$B/sphmap" crop data/gene_miller.jpg -o "$O/probe.exr" --to latlong --debug-overlay "$O/crop_overlay.png" --json \
  > "$O/crop.json"
cat "$O/crop.json"
"$B/sphmap" convert "$O/probe.exr" -o "$O/probe.png" --to latlong -q

step "2. convert: the bundled HDR environment (data/courtyard.exr) into every layout, with PNG previews"
for layout in sphere latlong angular cube cross-h cross-v; do
  "$B/sphmap" convert data/courtyard.exr -o "$O/courtyard_$layout.exr" --to "$layout" -q
  "$B/sphmap" convert "$O/courtyard_$layout.exr" -o "$O/courtyard_$layout.png" --to "$layout" --filter nearest -q
done
"$B/sphmap" convert data/courtyard.exr -o "$O/courtyard_faces.exr" --to faces -q
"$B/sphmap" info "$O/courtyard_sphere.exr"
"$B/sphmap" compare "$O/courtyard_cube.exr" data/courtyard.exr

step "3. blur: a glossy chain (GGX, cmgen's roughness schedule) and the lecture's image blur for comparison"
"$B/sphmap" blur "$O/courtyard_sphere.exr" -o "$O/glossy_%d.exr" --levels 5
for i in 0 1 2 3 4; do
  "$B/sphmap" convert "$O/glossy_$i.exr" -o "$O/glossy_$i.png" --to sphere --filter nearest -q
done
"$B/sphmap" blur "$O/courtyard_sphere.exr" -o "$O/sigma8_exact.exr" --sigma 8
"$B/sphmap" blur "$O/courtyard_sphere.exr" -o "$O/sigma8_lecture.exr" --image-sigma 18
"$B/sphmap" compare "$O/sigma8_lecture.exr" "$O/sigma8_exact.exr"

step "4. view: sphmap-view screenshots (headless, under xvfb-run)"
if [ -x "$B/sphmap-view" ] && command -v xvfb-run >/dev/null 2>&1; then
  xvfb-run -a -s "-screen 0 1024x768x24" "$B/sphmap-view" "$O/courtyard_sphere.exr" --mesh data/meshes/bunny.obj \
    --screenshot "$O/view_bunny.png" --quiet
  sh viewer/make_screenshots.sh "$B" "$O/courtyard_sphere.exr" "$O/glossy_%d.exr" data/meshes "$O"
else
  echo "sphmap-view or xvfb-run missing: skipped the screenshots" >&2
  exit 1
fi
step "done: outputs in $O/"
ls "$O"

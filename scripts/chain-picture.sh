#!/usr/bin/env bash
# Makes docs/img/blur_chain_mips.png: mip levels 0–5 of a prefiltered cube chain of the courtyard
# (docs/blur.md, "Prefiltered chains"), each level as a horizontal cross at its own size, enlarged
# (nearest) to one size and labelled. Needs build/bin/sphmap and oiiotool (openimageio-tools).
# Usage: scripts/chain-picture.sh [build-dir]
set -euo pipefail
cd "$(dirname "$0")/.."
B=${1:-build}/bin/sphmap
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
FONT=/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf  # fonts-dejavu-core
"$B" blur data/courtyard.exr -o "$T/chain.exr" --levels 6 --mips --to cube --size 64 -q
alpha=(0 0.04 0.16 0.36 0.64 1)
tiles=()
for l in 0 1 2 3 4 5; do
  n=$((64 >> l))
  oiiotool "$T/chain.exr" --selectmip "$l" -o "$T/level$l.exr"
  "$B" convert "$T/level$l.exr" --from cube -o "$T/cross$l.png" --to cross-h --size "$n" --filter nearest --exposure -1 -q 2>/dev/null
  oiiotool "$T/cross$l.png" --resize:filter=box 384x288 \
    --text:x=6:y=20:size=15:color=1,1,1:font=$FONT "mip $l" \
    --text:x=6:y=40:size=13:color=1,1,1:font=$FONT "faces ${n}x${n}" \
    --text:x=6:y=58:size=13:color=1,1,1:font=$FONT "alpha ${alpha[$l]}" -o "$T/tile$l.png"
  tiles+=("$T/tile$l.png")
done
oiiotool "${tiles[@]}" --mosaic:pad=4 3x2 -o docs/img/blur_chain_mips.png
echo "wrote docs/img/blur_chain_mips.png"

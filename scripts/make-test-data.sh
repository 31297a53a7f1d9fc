#!/usr/bin/env bash
# Makes tests/data/ (the reduced copies the default test suite reads) and the two Venice/Kerner
# renders of data/renders from a folder of the full-size originals, the one SPHMAP_EXTRA_DATA
# names (photos/, openexr/, hdri/; renders/ for the renders; tests/data/SOURCES.md says where each
# file comes from). The copies are committed: this script is only for whoever refreshes them.
# Needs oiiotool (openimageio-tools), exrstdattr (Debian package openexr) and python3.
# Usage: scripts/make-test-data.sh FULL_DATA_DIR
set -euo pipefail
cd "$(dirname "$0")/.."
SRC=${1:?usage: scripts/make-test-data.sh FULL_DATA_DIR}
OUT=tests/data
for tool in oiiotool exrstdattr python3; do
  command -v "$tool" >/dev/null || { echo "make-test-data: $tool not found" >&2; exit 1; }
done
mkdir -p "$OUT/photos" "$OUT/openexr" "$OUT/hdri"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# Photos: 1024 px wide (all are landscape or square; lanczos3), JPEG quality 88 with 4:2:0 chroma. movie.jpg (1079×1080)
# is copied as it is; gene_miller.jpg is data/gene_miller.jpg already (the tests read it there).
for f in "$SRC"/photos/*.jpg; do
  name=$(basename "$f")
  case $name in
    gene_miller.jpg) ;;
    movie.jpg) install -m 644 "$f" "$OUT/photos/$name" ;;
    *) oiiotool "$f" --resize:filter=lanczos3 1024x0 --nosoftwareattrib \
         --attrib jpeg:subsampling 4:2:0 --compression jpeg:88 -o "$OUT/photos/$name" ;;
  esac
done
# The measured ball boxes, scaled to the copies' sizes.
python3 - "$SRC/photos/ball_positions.json" "$OUT/photos" <<'EOF'
import json, os, subprocess, sys
src, outdir = sys.argv[1], sys.argv[2]
entries = json.load(open(src))
for e in entries:
    path = os.path.join(outdir, e["file"])
    if not os.path.exists(path):
        path = os.path.join("data", e["file"])  # gene_miller.jpg
    info = subprocess.run(["oiiotool", "--info", path], capture_output=True, text=True, check=True).stdout
    w, h = [int(t) for t in info.split(":", 1)[1].split(",")[0].split("x")]
    sx, sy = w / e["width"], h / e["height"]
    e["source_size"] = [e["width"], e["height"]]
    e["width"], e["height"] = w, h
    e["crop_px"] = {k: round(v * (sy if k in ("top", "bot") else sx), 3) for k, v in e["crop_px"].items()}
    e["ball_center_px"] = [round(e["ball_center_px"][0] * sx, 3), round(e["ball_center_px"][1] * sy, 3)]
    e["ball_diameter_px"] = [round(e["ball_diameter_px"][0] * sx, 3), round(e["ball_diameter_px"][1] * sy, 3)]
with open(os.path.join(outdir, "ball_positions.json"), "w") as f:
    json.dump(entries, f, indent=1, ensure_ascii=False)
    f.write("\n")
EOF

# OpenEXR's sample maps, 4× smaller by box filter (a face of the
# cube strip is an even number of texels, so no output texel mixes two faces), no MIP levels,
# half float, zip; exrstdattr puts back the envmap attribute that oiiotool drops without MIP levels.
envmap() {  # name size envmap-type
  oiiotool "$SRC/openexr/$1.exr" --unmip --fullpixels --resize:filter=box "$2" -d half --compression zip \
    --scanline --nosoftwareattrib -o "$tmp/$1.exr"
  exrstdattr -envmap "$3" "$tmp/$1.exr" "$OUT/openexr/$1.exr"
}
envmap KernerEnvLatLong 256x128 LATLONG
envmap KernerEnvCube 64x384 CUBE
envmap OrientationLatLong 256x128 LATLONG
envmap OrientationCube 128x768 CUBE

# Real HDRs: Venice 2× smaller (box), still a Radiance .hdr; Blender's studio.exr as it is.
oiiotool "$SRC/hdri/polyhaven_venice.hdr" --resize:filter=box 512x256 --nosoftwareattrib -o "$OUT/hdri/polyhaven_venice.hdr"
install -m 644 "$SRC/hdri/studio.exr" "$OUT/hdri/studio.exr"

# The POV-Ray renders and their scene: already 512² half float, copied as they are into
# data/renders beside the other renders (the tests' pixel geometry and bounds are these files').
install -m 644 "$SRC"/renders/venice_persp_povray.exr "$SRC"/renders/kerner_persp_povray.exr \
  "$SRC"/renders/mirror_ball.pov data/renders/
du -sh "$OUT" data/renders

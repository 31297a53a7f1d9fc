"""A notebook-style tour of the Python module: a panorama → a sphere map and its glossy levels; a
mirror-ball photo → the ball found and unwarped; a little maths of one's own on the maps.

    PYTHONPATH=build/python python3 examples/python/panorama_to_sphere.py [--out out/python]

(against an install: PYTHONPATH=P/lib/python3/dist-packages). Writes PNG pictures into --out:
sphere_glossy.png (the sphere map, then GGX levels 1-4 of a 5-level chain) and mirror_ball.png
(the detected outline on the photo, and the environment it holds as a latlong).
"""
import argparse
from pathlib import Path

import numpy as np

import sphmap

ROOT = Path(__file__).resolve().parents[2]


def tonemap(img, exposure=1.0):
    """Linear HDR → [0, 1] (Reinhard), so that the PNG needs no clamping; alpha kept."""
    rgb = img[..., :3] * exposure
    out = rgb / (1.0 + rgb)
    return np.ascontiguousarray(np.concatenate([out, img[..., 3:]], axis=2) if img.shape[2] == 4 else out)


def reduce(img, k):
    """k×k box reduction with NumPy (for a smaller picture of a photo)."""
    h, w = img.shape[0] // k * k, img.shape[1] // k * k
    return np.ascontiguousarray(img[:h, :w].reshape(h // k, k, w // k, k, -1).mean(axis=(1, 3)))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="out/python", help="folder for the pictures")
    ap.add_argument("--size", type=int, default=192, help="sphere map size (pixels)")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    # 1. A latlong panorama → a sphere map → a chain of glossy levels (cmgen's GGX schedule).
    env = sphmap.load(str(ROOT / "data" / "courtyard.exr"))          # (512, 1024, 3) float32
    ball = sphmap.convert(env, "latlong", "sphere", size=args.size)   # area filter
    levels, stats = sphmap.blur(ball, "sphere", levels=5, with_stats=True)
    for s in stats["levels"]:
        print(f"  {s['kernel']:<28} tier {s['tier']:<7} working latlong {s['work_size'][0]}×{s['work_size'][1]}")
    print(f"sphere map {args.size}² and 5 glossy levels in {stats['seconds']:.2f} s")
    row = np.concatenate([ball] + levels[1:], axis=1)
    sphmap.save(str(out / "sphere_glossy.png"), tonemap(row, 2.0), display="srgb")

    # 2. Your own maths in the project's conventions: the irradiance from the upper hemisphere
    #    of the panorama, ∫ L(ω) max(ω_y, 0) dω, with the texel directions and solid angles.
    h, w = env.shape[:2]
    dirs, _ = sphmap.directions("latlong", w, h)
    sr = sphmap.solid_angles("latlong", w, h)
    # The same from the library: its irradiance map holds E/π (the normalised cosine lobe), at
    # the direction of each of its texels; compare at the texel nearest the zenith.
    diffuse = sphmap.blur(env, "latlong", irradiance=True, size=(64, 32))
    small_dirs, _ = sphmap.directions("latlong", 64, 32)
    n = small_dirs[0, 32]                                            # 2.8° from +y
    by_hand = (env * (np.maximum(dirs @ n, 0) * sr)[..., None]).sum(axis=(0, 1))
    library = diffuse[0, 32] * np.pi
    print(f"irradiance toward ({n[0]:.3f}, {n[1]:.3f}, {n[2]:.3f}): by hand {np.round(by_hand, 4)}, "
          f"sphmap.blur(irradiance=True) × π {np.round(library, 4)}, "
          f"largest difference {np.max(np.abs(library / by_hand - 1)):.1e} relative")

    # 3. A mirror-ball photo: find the ball, unwarp it to a latlong (alpha 0 in the blind cone).
    photo = sphmap.load(str(ROOT / "data" / "gene_miller.jpg"))
    found = sphmap.detect_ball(photo, overlay=True)
    (cx, cy), r = found["center"], found["radius"]
    print(f"ball at ({cx:.2f}, {cy:.2f}) r {r:.2f} px, confidence {found['confidence']:.2f}")
    # This photo's focal length is unknown: the classic orthographic model, asked for by name.
    overlay = reduce(found["overlay"], 6)                            # 256×170
    ph = overlay.shape[0]
    probe = sphmap.crop(photo, circle=(cx, cy, r), orthographic=True, dst_layout="latlong", size=(2 * ph, ph))
    gray = np.full_like(probe[..., :3], 0.18)
    probe_rgb = probe[..., :3] * probe[..., 3:] + gray * (1 - probe[..., 3:])  # blind cone on gray
    picture = np.concatenate([tonemap(overlay * 4), tonemap(probe_rgb, 4.0)], axis=1)
    sphmap.save(str(out / "mirror_ball.png"), picture)
    print("wrote", out / "sphere_glossy.png", "and", out / "mirror_ball.png")


if __name__ == "__main__":
    main()

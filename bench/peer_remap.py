#!/usr/bin/python3
"""A latlong → sphere map conversion as a user would script it with NumPy, OpenCV and OpenImageIO:
the peer that bench/bench_e2e.py times beside sphmap. Run it with Debian's /usr/bin/python3
(python3-numpy, python3-opencv, python3-openimageio).

    /usr/bin/python3 bench/peer_remap.py latlong.exr sphere.exr 2048

The sphere map's conventions are sphmap's (lib/src/projection_sphere.cpp, projection_latlong.cpp):
the disc is an orthographic view of a mirror ball, ρ = sin(θ/2) from +z, and the latlong's
centre column looks along +z with +x to its left. Texels outside the disc are 0. The remap is
bilinear (cv2.INTER_LINEAR) with the longitude wrapped (BORDER_WRAP).
"""
import sys

import cv2
import numpy as np
import OpenImageIO as oiio


def main():
    if len(sys.argv) != 4:
        sys.exit("usage: peer_remap.py LATLONG.exr SPHERE.exr N")
    src_path, dst_path, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
    inp = oiio.ImageInput.open(src_path)
    if inp is None:
        sys.exit("cannot open " + src_path + ": " + oiio.geterror())
    spec = inp.spec()
    src = inp.read_image(0, 0, 0, 3, "float")
    inp.close()
    h, w = spec.height, spec.width

    # Directions of the sphere map's texel centres.
    c = (np.arange(n, dtype=np.float32) + 0.5) / (0.5 * n) - 1.0
    x = c[None, :]
    y = -c[:, None]
    rho2 = x * x + y * y
    inside = rho2 <= 1.0
    s = np.sqrt(np.clip(1.0 - rho2, 0.0, 1.0))
    dx, dy, dz = 2.0 * x * s, 2.0 * y * s, 1.0 - 2.0 * rho2
    # Latlong pixel positions (OpenCV's pixel centres are at integers: −0.5).
    lon = np.arctan2(dx, dz)
    lat = np.arctan2(dy, np.hypot(dx, dz))
    map_x = ((0.5 - lon / (2 * np.pi)) * w - 0.5).astype(np.float32)
    map_y = ((0.5 - lat / np.pi) * h - 0.5).astype(np.float32)
    out = cv2.remap(src, map_x, map_y, cv2.INTER_LINEAR, borderMode=cv2.BORDER_WRAP)
    out[~inside] = 0.0

    o = oiio.ImageOutput.create(dst_path)
    if o is None:
        sys.exit("cannot write " + dst_path + ": " + oiio.geterror())
    ospec = oiio.ImageSpec(n, n, 3, "float")
    if not o.open(dst_path, ospec) or not o.write_image(out) or not o.close():
        sys.exit("writing failed: " + o.geterror())


if __name__ == "__main__":
    main()

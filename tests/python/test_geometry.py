# compare, directions, positions, solid_angles, rotation: the project's conventions as numbers.
import json
import math

import numpy as np
import pytest

import sphmap

FULL_SPHERE = [("sphere", 64, 64), ("latlong", 64, 32), ("angular", 48, 48), ("cube", 16, 96),
               ("cross-h", 64, 48), ("cross-v", 48, 64)]


def test_compare_equals_the_cli_json(courtyard, courtyard_path, cli, tmp):
    cube = sphmap.convert(courtyard, "latlong", "cube", size=64, filter="bilinear")
    sphmap.save(str(tmp / "cube.exr"), cube, layout="cube")
    r = sphmap.compare(cube, "cube", courtyard, "latlong")
    _, out, _ = cli("compare", tmp / "cube.exr", courtyard_path, "--json")
    ref = json.loads(out)
    assert r["layout_a"] == ref["layout_a"] and r["layout_b"] == ref["layout_b"]
    assert r["grid"] == ref["grid"] and list(r["grid_size"]) == ref["grid_size"]
    for region in ("all", "front", "rim"):
        for key, value in ref[region].items():
            assert r[region][key] == value, (region, key)  # the JSON holds every digit
    assert 0 < r["all"]["rel_rmse"] < 0.5
    same = sphmap.compare(courtyard, "latlong", courtyard, "latlong")
    assert same["all"]["rel_rmse"] == 0 and same["all"]["max_abs"] == 0 and same["grid"] == "texel by texel"
    on_grid = sphmap.compare(cube, "cube", courtyard, "latlong", grid=64)
    assert on_grid["grid"] == "common latlong grid" and on_grid["grid_size"] == (128, 64)


def test_directions_follow_the_readme_formulas():
    # Latlong: u = 0.5 − atan2(x, z)/2π, v = 0.5 − lat/π, lat = atan2(y, hypot(x, z)).
    w, h = 64, 32
    dirs, valid = sphmap.directions("latlong", w, h)
    assert dirs.shape == (h, w, 3) and dirs.dtype == np.float64 and valid.all()
    x, y, z = dirs[..., 0], dirs[..., 1], dirs[..., 2]
    u = 0.5 - np.arctan2(x, z) / (2 * np.pi)
    v = 0.5 - np.arctan2(y, np.hypot(x, z)) / np.pi
    cx, cy = np.meshgrid((np.arange(w) + 0.5) / w, (np.arange(h) + 0.5) / h)
    # 1e-12: float64 rounding of the formulas both ways.
    assert np.abs(u - cx).max() < 1e-12 and np.abs(v - cy).max() < 1e-12
    assert np.allclose(np.linalg.norm(dirs, axis=-1), 1, atol=1e-12)
    # Sphere map: m = 2·sqrt(rx² + ry² + (rz+1)²), s = rx/m + 0.5, t = ry/m + 0.5, t up.
    n = 64
    dirs, valid = sphmap.directions("sphere", n, n)
    d = dirs[valid]
    m = 2 * np.sqrt(d[:, 0] ** 2 + d[:, 1] ** 2 + (d[:, 2] + 1) ** 2)
    s, t = d[:, 0] / m + 0.5, d[:, 1] / m + 0.5
    cx, cy = np.meshgrid((np.arange(n) + 0.5) / n, (np.arange(n) + 0.5) / n)
    assert np.abs(s - cx[valid]).max() < 1e-9 and np.abs(t - (1 - cy[valid])).max() < 1e-9
    # Outside the disc: no direction, marked as such.
    assert not valid[0, 0] and (dirs[~valid] == 0).all()
    r2 = (cx - 0.5) ** 2 + (cy - 0.5) ** 2
    assert (valid == (r2 < 0.25)).all()


@pytest.mark.parametrize("layout,w,h", FULL_SPHERE)
def test_positions_invert_directions(layout, w, h):
    dirs, valid = sphmap.directions(layout, w, h)
    xy, ok = sphmap.positions(layout, dirs[valid], w, h)
    assert ok.all()
    cx, cy = np.meshgrid(np.arange(w) + 0.5, np.arange(h) + 0.5)
    # The README's round-trip figure: within 1e-3 texel (measured here far below it).
    assert np.abs(xy[:, 0] - cx[valid]).max() < 1e-6 and np.abs(xy[:, 1] - cy[valid]).max() < 1e-6
    # float32 and int inputs, any leading shape, and a zero vector (no texel).
    xy2, ok2 = sphmap.positions(layout, np.array([[[0, 0, 1]], [[0, 0, 0]]], np.float32), w, h)
    assert xy2.shape == (2, 1, 2) and ok2.tolist() == [[True], [False]] and (xy2[1, 0] == 0).all()


@pytest.mark.parametrize("layout,w,h", FULL_SPHERE)
def test_solid_angles_cover_the_sphere(layout, w, h):
    sr = sphmap.solid_angles(layout, w, h)
    assert sr.shape == (h, w) and (sr >= 0).all()
    # 4π: the texels tile the sphere (the rim texels of the disc layouts are clipped exactly;
    # 1e-6 relative leaves room for the quadrature of those clipped texels).
    assert abs(sr.sum() - 4 * math.pi) < 1e-6 * 4 * math.pi
    if layout in ("sphere", "angular"):
        # 0 for texels wholly outside the disc; a texel the rim cuts counts its part inside,
        # even when its centre lies outside (directions() gives it no direction).
        x0, y0 = np.meshgrid(np.arange(w), np.arange(h))
        near_x = np.clip(w / 2, x0, x0 + 1)
        near_y = np.clip(h / 2, y0, y0 + 1)
        outside = np.hypot(near_x - w / 2, near_y - h / 2) >= w / 2
        assert outside.any() and (sr[outside] == 0).all()
        _, valid = sphmap.directions(layout, w, h)
        assert (sr[~valid] > 0).any() and (sr[valid] > 0).all()


def test_rotation_matches_the_convert_rotate_argument():
    r = sphmap.rotation(90, 0, 0)
    assert np.allclose(r @ [0, 0, 1], [1, 0, 0], atol=1e-15)
    assert np.allclose(r @ r.T, np.eye(3), atol=1e-15)
    # R = Ry(yaw)·Rx(pitch)·Rz(roll)
    a = sphmap.rotation(30, 20, 10)
    assert np.allclose(a, sphmap.rotation(30, 0, 0) @ sphmap.rotation(0, 20, 0) @ sphmap.rotation(0, 0, 10), atol=1e-15)
    # What the input sees in direction d, the rotated output sees in R·d.
    w, h = 256, 128
    img = np.zeros((h, w, 3), np.float32)
    xy, _ = sphmap.positions("latlong", [[0, 0, 1]], w, h)
    img[int(xy[0, 1]), int(xy[0, 0])] = 1.0  # a bright texel at +z
    rot = sphmap.convert(img, "latlong", "latlong", rotate=(90, 0, 0), filter="nearest")
    xy_r, _ = sphmap.positions("latlong", [r @ [0, 0, 1]], w, h)
    y, x = np.unravel_index(np.argmax(rot[..., 0]), rot.shape[:2])
    assert abs(x + 0.5 - xy_r[0, 0]) <= 1 and abs(y + 0.5 - xy_r[0, 1]) <= 1


def test_geometry_argument_errors():
    with pytest.raises(ValueError, match="layout: unknown layout 'round'"):
        sphmap.directions("round", 8, 8)
    with pytest.raises(ValueError, match="width, height: "):
        sphmap.directions("sphere", 8, 4)
    with pytest.raises(ValueError, match="dirs: direction 1 is not finite"):
        sphmap.positions("sphere", [[0, 0, 1], [np.nan, 0, 1]], 8, 8)
    with pytest.raises(ValueError, match=r"dirs: expected an array of shape \(\.\.\., 3\)"):
        sphmap.positions("sphere", [[0, 1]], 8, 8)
    with pytest.raises(ValueError, match="rotation: "):
        sphmap.rotation(float("inf"), 0, 0)

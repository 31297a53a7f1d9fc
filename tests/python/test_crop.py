# detect_ball and crop: what `sphmap crop` finds and writes, on the bundled photo.
import json

import numpy as np
import pytest

import sphmap
from conftest import SOURCE

PHOTO = SOURCE / "data" / "gene_miller.jpg"


@pytest.fixture(scope="module")
def photo():
    return sphmap.load(str(PHOTO))


def test_detect_ball_finds_what_the_cli_finds(photo, cli, tmp):
    ball = sphmap.detect_ball(photo, overlay=True)
    _, out, _ = cli("crop", PHOTO, "-o", tmp / "probe.exr", "--json")
    ref = json.loads(out)
    # The command prints 4 decimals (3 for the confidence): agreement to its rounding.
    assert ball["center"] == pytest.approx(ref["center"], abs=5e-5)
    assert ball["radius"] == pytest.approx(ref["radius"], abs=5e-5)
    assert ball["confidence"] == pytest.approx(ref["confidence"], abs=5e-4)
    assert len(ball["candidates"]) == len(ref["candidates"])
    for c, r in zip(ball["candidates"], ref["candidates"]):
        assert c["center"] == pytest.approx(r["center"], abs=5e-5) and c["score"] == pytest.approx(r["score"], abs=5e-5)
    edges = ball["edges"]
    assert edges.ndim == 2 and edges.shape[1] == 3 and edges[:, 2].sum() > 0
    # Inlier edge points lie on the outline (the detection's own residual, within 4×).
    r = np.hypot(edges[:, 0] - ball["center"][0], edges[:, 1] - ball["center"][1])
    inl = edges[:, 2] == 1
    assert np.sqrt(np.mean((r[inl] - ball["radius"]) ** 2)) < 4 * ball["residual_rms_px"] + 0.5
    assert ball["overlay"].shape == photo.shape and not np.array_equal(ball["overlay"], photo)


def test_crop_equals_the_cli_output(photo, cli, tmp):
    probe, info = sphmap.crop(photo, dst_layout="latlong", with_info=True)
    cli("crop", PHOTO, "-o", tmp / "probe.exr")
    ref = sphmap.load(str(tmp / "probe.exr"))
    assert probe.shape == ref.shape and probe.shape[2] == 4
    assert np.array_equal(probe, ref)
    assert info["camera"]["model"] == "orthographic" and info["output"]["layout"] == "latlong"


def test_crop_with_a_given_circle_and_camera_equals_the_cli(photo, cli, tmp):
    probe = sphmap.crop(photo, circle=(776.3, 529.1, 215.3), hfov=40, dst_layout="sphere", size=128,
                        rotate=(10, 0, 0), filter="area")
    cli("crop", PHOTO, "-o", tmp / "probe.exr", "--circle", "776.3,529.1,215.3", "--hfov", 40, "--to", "sphere",
        "--size", 128, "--rotate", "10,0,0", "--filter", "area")
    assert np.array_equal(probe, sphmap.load(str(tmp / "probe.exr")))


def test_no_focal_length_warns_as_the_cli_does(photo):
    with pytest.warns(UserWarning, match="orthographic model"):
        sphmap.crop(photo, size=32)


def test_an_empty_photo_is_sphmap_error_and_a_doubtful_ball_names_its_candidates(photo):
    flat = np.full((200, 300, 3), 0.5, np.float32)
    with pytest.raises(sphmap.Error):
        sphmap.crop(flat)
    with pytest.raises(sphmap.Error, match="not sure where the ball is.*Candidates: 1: centre"):
        sphmap.crop(photo, min_confidence=0.999)


def test_camera_arguments_are_checked(photo):
    with pytest.raises(ValueError, match="give the camera one way only"):
        sphmap.crop(photo, hfov=40, focal_px=900)
    with pytest.raises(ValueError, match="focal_mm and sensor_mm go together"):
        sphmap.crop(photo, focal_mm=50)
    with pytest.raises(ValueError, match="circle: the outline lies wholly outside"):
        sphmap.crop(photo, circle=(-500, 10, 20))
    with pytest.raises(ValueError, match="fit: unknown fit 'square'"):
        sphmap.detect_ball(photo, fit="square")

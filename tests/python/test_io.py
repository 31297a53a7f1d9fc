# load, save, info, fix_bad_pixels: files as the command line reads and writes them.

import numpy as np
import pytest

import sphmap
from conftest import SOURCE, cli_error


def test_load_gives_float32_hwc_arrays_that_own_their_memory(courtyard, courtyard_path):
    img = sphmap.load(str(courtyard_path))
    assert img.dtype == np.float32 and img.shape == (512, 1024, 3)
    assert img.flags["C_CONTIGUOUS"] and img.flags["WRITEABLE"]
    assert np.array_equal(img, courtyard)
    img[0, 0, 0] = 12345.0  # its own buffer: the session's copy is untouched
    assert courtyard[0, 0, 0] != 12345.0


def test_load_with_info_and_info_agree_with_sphmap_info(courtyard_path, cli):
    img, meta = sphmap.load(str(courtyard_path), with_info=True)
    head = sphmap.info(str(courtyard_path))
    for key in ("format", "pixel_type", "width", "height", "channels", "layout"):
        assert meta[key] == head[key], key
    assert meta["format"] == "openexr" and meta["width"] == 1024 and meta["height"] == 512
    assert meta["colorspace"] == "linear"
    _, out, _ = cli("info", courtyard_path)
    assert "openexr, float, 3 channels" in out or "openexr, half, 3 channels" in out
    assert f"{meta['pixel_type']}, 3 channels" in out
    # The bad-value counts are those `sphmap info` prints.
    assert f"{meta['bad_values']['negative']} negative" in out
    assert meta["bad_values"]["nan"] == 0 and meta["bad_values"]["inf"] == 0


def test_jpeg_is_linearised_as_the_cli_reads_it(cli, tmp):
    photo = str(SOURCE / "data" / "gene_miller.jpg")
    img, meta = sphmap.load(photo, with_info=True)
    assert meta["colorspace"] == "srgb" and meta["bits_per_sample"] == 8
    # The same file through the command (a format change to float EXR) holds the same values.
    cli("convert", photo, "-o", tmp / "photo.exr", "--from", "latlong")  # 1536×1024 is no layout: --from is a label here
    ref = sphmap.load(str(tmp / "photo.exr"))
    assert np.array_equal(img, ref)
    raw = sphmap.load(photo, colorspace="raw")
    assert raw.max() <= 1.0 and not np.array_equal(raw, img)


def test_save_then_load_is_exact_in_float_exr_and_records_the_layout(tmp, courtyard):
    ball = sphmap.convert(courtyard, "latlong", "sphere", size=64, filter="bilinear")
    written = sphmap.save(str(tmp / "ball.exr"), ball, layout="sphere")
    assert written == [str(tmp / "ball.exr")]
    back, meta = sphmap.load(str(tmp / "ball.exr"), with_info=True)
    assert np.array_equal(back, ball)  # float EXR: bit for bit
    assert meta["layout"] == "sphere"


def test_save_half_clamps_with_a_warning_never_inf(tmp):
    img = np.full((4, 8, 3), 1e6, np.float32)
    with pytest.warns(UserWarning, match="65504"):
        sphmap.save(str(tmp / "h.exr"), img, half=True)
    back = sphmap.load(str(tmp / "h.exr"))
    assert np.isfinite(back).all() and back.max() == 65504.0


def test_save_png_warns_how_many_values_were_clamped(tmp, cli):
    img = np.zeros((4, 8, 3), np.float32)
    img[0, :3] = 2.0  # 9 values above 1
    with pytest.warns(UserWarning) as record:
        sphmap.save(str(tmp / "p.png"), img)
    msg = str(record[0].message)
    assert "9" in msg and "clamp" in msg
    # The same words as the command's warning for the same image.
    sphmap.save(str(tmp / "p.exr"), img)
    _, _, err = cli("convert", tmp / "p.exr", "-o", tmp / "p2.png", "--from", "latlong")
    assert "warning: " + msg.replace("p.png", "p2.png") in err


def test_faces_are_six_files_and_load_reads_them_back_as_one_strip(tmp, courtyard):
    strip = sphmap.convert(courtyard, "latlong", "faces", size=16, filter="bilinear")
    assert strip.shape == (96, 16, 3)
    written = sphmap.save(str(tmp / "sky.exr"), strip, layout="faces")
    assert [p.rsplit("_", 1)[1] for p in written] == ["px.exr", "nx.exr", "py.exr", "ny.exr", "pz.exr", "nz.exr"]
    back, meta = sphmap.load(str(tmp / "sky_px.exr"), with_info=True)
    assert meta["layout"] == "faces" and np.array_equal(back, strip)


def test_missing_file_is_sphmap_error_with_the_cli_message(tmp, cli):
    missing = str(tmp / "no_such.exr")
    with pytest.raises(sphmap.Error) as e:
        sphmap.load(missing)
    code, _, err = cli("info", missing, check=False)
    assert code == 1
    assert str(e.value) == cli_error(err, "info")
    assert isinstance(e.value, RuntimeError)
    with pytest.raises(sphmap.Error, match="no_such"):
        sphmap.info(missing)


def test_unwritable_output_is_sphmap_error_and_leaves_nothing(tmp):
    with pytest.raises(sphmap.Error):
        sphmap.save(str(tmp / "no_folder" / "x.exr"), np.zeros((2, 4, 3), np.float32))
    with pytest.raises(sphmap.Error):
        sphmap.save(str(tmp / "x.unknownformat"), np.zeros((2, 4, 3), np.float32))
    assert list(tmp.iterdir()) == []


def test_fix_bad_pixels_repairs_what_the_other_functions_refuse():
    img = np.ones((8, 16, 3), np.float32)
    img[3, 5, 1] = np.nan
    img[6, 2, 0] = np.inf
    with pytest.raises(ValueError, match=r"1 NaN and 1 Inf values, the first at pixel \(5, 3\)"):
        sphmap.convert(img, "latlong", "sphere")
    with pytest.warns(UserWarning, match="filled from finite neighbours"):
        fixed = sphmap.fix_bad_pixels(img, "fill")
    assert np.isfinite(fixed).all() and fixed[3, 5, 1] == 1.0 and fixed[6, 2, 0] == 1.0
    with pytest.warns(UserWarning, match="set to 0"):
        zeroed = sphmap.fix_bad_pixels(img, "zero")
    assert zeroed[3, 5, 1] == 0.0 and zeroed[6, 2, 0] == 0.0
    assert np.isnan(img[3, 5, 1])  # the input is left as it was
    with pytest.raises(ValueError, match="policy: unknown policy 'mean'"):
        sphmap.fix_bad_pixels(img, "mean")

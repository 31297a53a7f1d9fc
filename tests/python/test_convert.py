# convert: what `sphmap convert` writes, value for value (its float EXR output read back).
import numpy as np
import pytest

import sphmap
from conftest import cli_error, random_env

CASES = [
    # (src layout, dst layout, size, filter, rotate)
    ("latlong", "sphere", 256, "bilinear", None),  # the example
    ("latlong", "cube", 48, "area", None),
    ("latlong", "angular", 96, "bicubic", (30, 10, 5)),
    ("latlong", "cross-h", None, "nearest", None),
]


@pytest.mark.parametrize("src,dst,size,filt,rotate", CASES)
def test_convert_equals_the_cli_bit_for_bit(courtyard, courtyard_path, cli, tmp, src, dst, size, filt, rotate):
    out, stats = sphmap.convert(courtyard, src, dst, size=size, filter=filt, rotate=rotate, with_stats=True)
    args = ["convert", courtyard_path, "-o", tmp / "ref.exr", "--from", src, "--to", dst, "--filter", filt]
    if size is not None:
        args += ["--size", size]
    if rotate is not None:
        args += ["--rotate", ",".join(map(str, rotate))]
    cli(*args)
    ref = sphmap.load(str(tmp / "ref.exr"))
    assert out.dtype == np.float32 and out.shape == ref.shape
    assert np.array_equal(out, ref)  # bit for bit (the 1e-5 asked is met with 0)
    assert stats["size"] == (ref.shape[1], ref.shape[0]) and stats["filter"] == filt
    assert stats["seconds"] > 0


def test_sphere_map_back_to_latlong_with_alpha_equals_the_cli(courtyard, cli, tmp):
    ball = sphmap.convert(courtyard, "latlong", "sphere", size=128, filter="bilinear")
    sphmap.save(str(tmp / "ball.exr"), ball, layout="sphere")
    back = sphmap.convert(ball, "sphere", "latlong", filter="bicubic", alpha=True)
    cli("convert", tmp / "ball.exr", "-o", tmp / "ref.exr", "--to", "latlong", "--filter", "bicubic", "--alpha")
    assert np.array_equal(back, sphmap.load(str(tmp / "ref.exr")))


def test_same_layout_and_size_is_the_pixels_as_they_are(courtyard):
    same = sphmap.convert(courtyard, "latlong", "latlong")
    assert np.array_equal(same, courtyard)
    with_alpha = sphmap.convert(courtyard[:64, :128].copy(), "latlong", "latlong", alpha=True)
    assert with_alpha.shape == (64, 128, 4) and (with_alpha[..., 3] == 1).all()


def test_size_forms_agree():
    img = random_env(np.random.default_rng(1), 64, 32)
    a = sphmap.convert(img, "latlong", "latlong", size=32, filter="bilinear")
    b = sphmap.convert(img, "latlong", "latlong", size=(32, 16), filter="bilinear")
    c = sphmap.convert(img, "latlong", "latlong", size="32x16", filter="bilinear")
    assert a.shape == (16, 32, 3) and np.array_equal(a, b) and np.array_equal(a, c)


def test_batch_of_100_small_maps_in_a_python_loop(cli, tmp):
    """100 different 64×32 latlongs → 32² sphere maps, one call each: every result is the
    conversion of its own map (a second pass gives the same arrays, so no state carries over
    between calls), and a sample of them equals the command's output for that map."""
    rng = np.random.default_rng(7)
    maps = [random_env(rng, 64, 32) for _ in range(100)]
    out = [sphmap.convert(m, "latlong", "sphere", size=32, filter="bilinear") for m in maps]
    again = [sphmap.convert(m, "latlong", "sphere", size=32, filter="bilinear") for m in reversed(maps)][::-1]
    assert all(np.array_equal(a, b) for a, b in zip(out, again))
    assert len({o.tobytes() for o in out}) == 100  # 100 different maps, 100 different results
    for i in (0, 41, 99):
        sphmap.save(str(tmp / f"m{i}.exr"), maps[i])
        cli("convert", tmp / f"m{i}.exr", "-o", tmp / f"s{i}.exr", "--from", "latlong", "--to", "sphere",
            "--size", 32, "--filter", "bilinear")
        assert np.array_equal(out[i], sphmap.load(str(tmp / f"s{i}.exr"))), i


@pytest.mark.parametrize("kwargs,option,value", [
    (dict(dst_layout="hexagon"), "--to", "hexagon"),
    (dict(filter="lanczos"), "--filter", "lanczos"),
    (dict(size="100x30"), "--size", "100x30"),
    (dict(size="0"), "--size", "0"),
    (dict(rotate="1,2"), "--rotate", "1,2"),
    (dict(rotate="1,x,3"), "--rotate", "1,x,3"),
])
def test_argument_errors_carry_the_cli_message(courtyard, courtyard_path, cli, tmp, kwargs, option, value):
    args = dict(dst_layout="sphere")
    args.update(kwargs)
    dst = args.pop("dst_layout")
    with pytest.raises(ValueError) as e:
        sphmap.convert(courtyard, "latlong", dst, **args)
    cli_args = ["convert", courtyard_path, "-o", tmp / "x.exr", "--from", "latlong", "--to", dst if option != "--to" else value]
    if option != "--to":
        cli_args += [option, value]
    code, _, err = cli(*cli_args, check=False)
    assert code == 2
    py_name = {"--to": "dst_layout", "--filter": "filter", "--size": "size", "--rotate": "rotate"}[option]
    assert str(e.value) == cli_error(err, "convert").replace(option + ":", py_name + ":", 1)


def test_an_image_that_does_not_fit_its_layout_is_refused():
    with pytest.raises(ValueError, match="^img: "):
        sphmap.convert(np.zeros((10, 30, 3), np.float32), "sphere", "latlong")

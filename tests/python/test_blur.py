# blur and chains: what `sphmap blur` writes, value for value.
import numpy as np
import pytest

import sphmap
from conftest import cli_error


@pytest.fixture(scope="module")
def small_ball(courtyard):
    return sphmap.convert(courtyard, "latlong", "sphere", size=96, filter="area")


def saved(tmp, name, img, layout):
    path = tmp / name
    sphmap.save(str(path), img, layout=layout)
    return path


@pytest.mark.parametrize("kwargs,cli_args", [
    (dict(sigma=8), ["--sigma", "8"]),
    (dict(sigma="0.1rad"), ["--sigma", "0.1rad"]),
    (dict(ggx=0.3, dst_layout="cube", size=24), ["--ggx", "0.3", "--to", "cube", "--size", "24"]),
    (dict(irradiance=True, dst_layout="latlong", size=32), ["--irradiance", "--to", "latlong", "--size", "32"]),
    (dict(phong=40, method="exact"), ["--phong", "40", "--method", "exact"]),
    (dict(image_sigma=3), ["--image-sigma", "3"]),
])
def test_one_level_equals_the_cli(small_ball, cli, tmp, kwargs, cli_args):
    src = saved(tmp, "ball.exr", small_ball, "sphere")
    out, stats = sphmap.blur(small_ball, "sphere", with_stats=True, **kwargs)
    cli("blur", src, "-o", tmp / "ref.exr", *cli_args)
    ref = sphmap.load(str(tmp / "ref.exr"))
    assert out.shape == ref.shape and np.array_equal(out, ref)
    assert len(stats["levels"]) == 1 and stats["levels"][0]["tier"]


@pytest.mark.parametrize("kwargs,cli_args,count", [
    (dict(levels=4), ["--levels", "4"], 4),
    (dict(sigmas=[4, 16]), ["--sigmas", "4,16"], 2),
    (dict(sigmas="2,30"), ["--sigmas", "2,30"], 2),
])
def test_chains_equal_the_cli_level_by_level(small_ball, cli, tmp, kwargs, cli_args, count):
    src = saved(tmp, "ball.exr", small_ball, "sphere")
    levels = sphmap.blur(small_ball, "sphere", **kwargs)
    assert isinstance(levels, list) and len(levels) == count
    cli("blur", src, "-o", tmp / "g_%d.exr", *cli_args)
    for i, level in enumerate(levels):
        assert np.array_equal(level, sphmap.load(str(tmp / f"g_{i}.exr"))), i
    # Rougher levels are smoother: the spread of the values falls along the chain.
    spread = [float(np.std(l[..., 0][l[..., 0] > 0])) for l in levels]
    assert spread == sorted(spread, reverse=True)


def test_alpha_is_a_mask(small_ball):
    rgba = np.concatenate([small_ball, np.ones_like(small_ball[..., :1])], axis=2)
    rgba[:, : rgba.shape[1] // 2, 3] = 0  # the left half unknown
    out = sphmap.blur(np.ascontiguousarray(rgba), "sphere", sigma=10)
    assert out.shape[2] == 4 and 0 <= out[..., 3].min() and out[..., 3].max() <= 1.0 + 1e-6
    assert np.isfinite(out).all()


@pytest.mark.parametrize("kwargs,option,value", [
    (dict(sigma=0), "--sigma", "0"),
    (dict(sigma="200"), "--sigma", "200"),
    (dict(sigmas="4,,8"), "--sigmas", "4,,8"),
    (dict(sigma=8, method="fastest"), "--method", "fastest"),
    (dict(levels=40), "--levels", "40"),
    (dict(ggx=1.5), "--ggx", "1.5"),
])
def test_argument_errors_carry_the_cli_message(small_ball, cli, tmp, kwargs, option, value):
    src = saved(tmp, "ball.exr", small_ball, "sphere")
    with pytest.raises(ValueError) as e:
        sphmap.blur(small_ball, "sphere", **kwargs)
    extra = ["--sigma", "8"] if option == "--method" else []
    code, _, err = cli("blur", src, "-o", tmp / "x.exr", *extra, option, value, check=False)
    assert code == 2
    py_name = option[2:].replace("-", "_") + ":"
    assert str(e.value) == cli_error(err, "blur").replace(option + ":", py_name, 1)


def test_one_kernel_or_one_chain(small_ball):
    with pytest.raises(ValueError, match="give one kernel: sigma=DEG"):
        sphmap.blur(small_ball, "sphere")
    with pytest.raises(ValueError, match="give one kernel or chain, not sigma, ggx"):
        sphmap.blur(small_ball, "sphere", sigma=4, ggx=0.2)

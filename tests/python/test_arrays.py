# Bad arrays give clear exceptions naming the argument, never a crash; the GIL is released.
import errno
import os
import threading

import numpy as np
import pytest

import sphmap
from conftest import random_env

GOOD = np.ones((16, 32, 3), np.float32)  # a 2:1 latlong
BALL = np.ones((16, 16, 3), np.float32)


def calls(arr, name="img"):
    """Every function that takes an image, with `arr` in the image's place."""
    return {
        "convert": lambda: sphmap.convert(arr, "latlong", "sphere", size=8),
        "blur": lambda: sphmap.blur(arr, "latlong", sigma=20),
        "compare a": lambda: sphmap.compare(arr, "latlong", GOOD, "latlong"),
        "compare b": lambda: sphmap.compare(GOOD, "latlong", arr, "latlong"),
        "detect_ball": lambda: sphmap.detect_ball(arr),
        "crop": lambda: sphmap.crop(arr, circle=(8, 8, 6)),
        "save": lambda: sphmap.save("/nonexistent_dir/never.exr", arr),
        "fix_bad_pixels": lambda: sphmap.fix_bad_pixels(arr),
    }


def arg_name(call):
    return {"compare a": "a", "compare b": "b", "detect_ball": "photo", "crop": "photo"}.get(call, "img")


BAD = {
    "float64": (GOOD.astype(np.float64), TypeError, r"expected a float32 array, got float64; convert with {n}\.astype\(numpy\.float32\)"),
    "float16": (GOOD.astype(np.float16), TypeError, r"expected a float32 array, got float16"),
    "uint8": (GOOD.astype(np.uint8), TypeError, r"expected a float32 array, got uint8"),
    "big-endian": (GOOD.astype(">f4"), TypeError, r"expected a float32 array, got >f4"),
    "list": (GOOD.tolist(), TypeError, r"expected a NumPy float32 array \(H×W×C\), got list"),
    "2-D": (np.ones((16, 32), np.float32), ValueError, r"got shape \(16, 32\); for one channel pass {n}\[\.\.\., None\]"),
    "4-D": (np.ones((1, 16, 32, 3), np.float32), ValueError, r"got shape \(1, 16, 32, 3\)"),
    "5 channels": (np.ones((16, 32, 5), np.float32), ValueError, r"expected 1 to 4 channels .*, got 5"),
    "0 channels": (np.ones((16, 32, 0), np.float32), ValueError, r"expected 1 to 4 channels .*, got 0"),
    "empty": (np.ones((0, 32, 3), np.float32), ValueError, r"the array is empty"),
    "strided": (np.ones((16, 64, 3), np.float32)[:, ::2], ValueError, r"not C-contiguous .*numpy\.ascontiguousarray\({n}\)"),
    "transposed": (np.ones((32, 16, 3), np.float32).transpose(1, 0, 2), ValueError, r"not C-contiguous"),
    "fortran": (np.asfortranarray(GOOD), ValueError, r"not C-contiguous"),
}


@pytest.mark.parametrize("bad", sorted(BAD))
@pytest.mark.parametrize("call", sorted(calls(GOOD)))
def test_bad_arrays_raise_clear_errors(bad, call):
    arr, exc, pattern = BAD[bad]
    with pytest.raises(exc, match="^" + arg_name(call) + ": " + ".*" + pattern.format(n=arg_name(call))):
        calls(arr)[call]()


@pytest.mark.parametrize("call", sorted(set(calls(GOOD)) - {"fix_bad_pixels"}))
@pytest.mark.parametrize("value,what", [(np.nan, "1 NaN and 0 Inf"), (np.inf, "0 NaN and 1 Inf"), (-np.inf, "0 NaN and 1 Inf")])
def test_nan_and_inf_are_refused_naming_the_first_bad_pixel(call, value, what):
    arr = GOOD.copy()
    arr[3, 5, 2] = value
    with pytest.raises(ValueError, match=f"^{arg_name(call)}: {what} values, the first at pixel \\(5, 3\\); "
                                         f"sphmap.fix_bad_pixels"):
        calls(arr)[call]()


def test_one_to_four_channels_are_accepted():
    for c in (1, 2, 3, 4):
        img = np.ascontiguousarray(np.ones((16, 32, c), np.float32))
        out = sphmap.convert(img, "latlong", "sphere", size=8, filter="bilinear")
        assert out.shape[2] == c


def test_a_read_only_input_is_fine_and_left_alone():
    img = random_env(np.random.default_rng(3), 32, 16)
    keep = img.copy()
    img.flags.writeable = False
    sphmap.convert(img, "latlong", "sphere", size=8)
    assert np.array_equal(img, keep)


def test_the_gil_is_released_while_the_library_works(tmp):
    """A deterministic check: sphmap.load blocks inside the library on opening a FIFO until a
    writer opens it. The writer is Python code in this thread; were the GIL held during the
    load, it could never run and the load never return."""
    src = tmp / "small.exr"
    sphmap.save(str(src), random_env(np.random.default_rng(4), 32, 16))
    data = src.read_bytes()
    fifo = tmp / "pipe.exr"
    os.mkfifo(fifo)
    result = {}

    def work():
        try:
            result["img"] = sphmap.load(str(fifo))
        except sphmap.Error as e:  # OpenEXR seeks, which a pipe refuses: a clear error, fine here
            result["err"] = str(e)

    worker = threading.Thread(target=work)
    worker.start()
    opened = 0
    while worker.is_alive():
        try:  # succeeds only while the library, in the other thread, has the FIFO open to read
            fd = os.open(fifo, os.O_WRONLY | os.O_NONBLOCK)
        except OSError as e:
            if e.errno != errno.ENXIO:
                raise
            worker.join(0.001)
            continue
        opened += 1
        os.set_blocking(fd, True)
        try:
            os.write(fd, data)
        except BrokenPipeError:
            pass
        os.close(fd)
    worker.join()
    assert opened >= 1, result
    assert "img" in result or "pipe.exr" in result["err"]


def test_threads_calling_at_once_get_the_sequential_results():
    rng = np.random.default_rng(5)
    maps = [random_env(rng, 128, 64) for _ in range(8)]
    expected = [sphmap.convert(m, "latlong", "sphere", size=64, filter="area", threads=1) for m in maps]
    got = [None] * len(maps)

    def work(i):
        got[i] = sphmap.convert(maps[i], "latlong", "sphere", size=64, filter="area", threads=1)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(len(maps))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert all(np.array_equal(a, b) for a, b in zip(got, expected))


def test_help_reads_like_the_cli_help():
    doc = sphmap.convert.__doc__
    assert "sphmap convert" in doc and "Example" in doc and "filter" in doc and "size" in doc
    for f in (sphmap.load, sphmap.save, sphmap.info, sphmap.blur, sphmap.detect_ball, sphmap.crop, sphmap.compare,
              sphmap.directions, sphmap.positions, sphmap.solid_angles, sphmap.rotation, sphmap.fix_bad_pixels):
        assert "Example" in f.__doc__, f.__name__

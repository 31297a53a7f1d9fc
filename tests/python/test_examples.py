# The examples in examples/python run as the README shows them, and write their pictures.
import os
import subprocess
import sys

import numpy as np

import sphmap
from conftest import SOURCE


def test_panorama_to_sphere_writes_its_pictures(tmp):
    r = subprocess.run([sys.executable, str(SOURCE / "examples" / "python" / "panorama_to_sphere.py"), "--out", str(tmp),
                        "--size", "64"], capture_output=True, text=True, env=dict(os.environ))
    assert r.returncode == 0, r.stderr
    assert "Warning" not in r.stderr, r.stderr  # no clamping: the pictures are tonemapped first
    row = sphmap.load(str(tmp / "sphere_glossy.png"))
    assert row.shape == (64, 5 * 64, 3)
    # The sphere map and its four glossy levels: each rougher one holds less contrast.
    spread = [float(np.std(row[:, i * 64:(i + 1) * 64][24:40, 24:40])) for i in range(5)]
    assert spread == sorted(spread, reverse=True), spread
    ball = sphmap.load(str(tmp / "mirror_ball.png"))
    assert ball.shape == (170, 256 + 340, 3)
    assert "ball at (776." in r.stdout and "confidence 0.9" in r.stdout


def test_call_overhead_runs(tmp):
    r = subprocess.run([sys.executable, str(SOURCE / "examples" / "python" / "call_overhead.py"), "--repeats", "1"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "overhead" in r.stdout and "µs per call" in r.stdout

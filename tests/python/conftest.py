# Shared by the pytest suite of the Python module (run by CTest: python/CMakeLists.txt sets
# PYTHONPATH to the module in the build and SPHMAP_BIN to the build's sphmap command, whose
# outputs the module's are checked against).
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

SOURCE = Path(os.environ.get("SPHMAP_SOURCE_DIR", Path(__file__).resolve().parents[2]))


def _need(name):
    value = os.environ.get(name)
    if not value:
        raise RuntimeError(f"{name} is not set: run these tests through ctest (python/CMakeLists.txt sets it)")
    return value


@pytest.fixture(scope="session")
def sphmap_bin():
    return _need("SPHMAP_BIN")


@pytest.fixture
def tmp(tmp_path_factory, request):
    base = Path(_need("SPHMAP_TEST_TMP"))
    base.mkdir(parents=True, exist_ok=True)
    d = base / request.node.name.replace("[", "_").replace("]", "").replace("/", "_")
    if d.exists():
        for f in d.iterdir():
            f.unlink()
    d.mkdir(exist_ok=True)
    return d


@pytest.fixture
def cli(sphmap_bin):
    """Runs `sphmap ARGS`; returns (exit code, stdout, stderr)."""
    def run(*args, check=True):
        r = subprocess.run([sphmap_bin, "--quiet", *map(str, args)], capture_output=True, text=True)
        if check and r.returncode != 0:
            raise AssertionError(f"sphmap {' '.join(map(str, args))} exited {r.returncode}: {r.stderr}")
        return r.returncode, r.stdout, r.stderr
    return run


def cli_error(stderr, command):
    """The message of `sphmap COMMAND: error: MESSAGE` on stderr."""
    prefix = f"sphmap {command}: error: "
    lines = [l for l in stderr.splitlines() if l.startswith(prefix)]
    assert lines, stderr
    return lines[0][len(prefix):]


@pytest.fixture(scope="session")
def courtyard_path():
    return SOURCE / "data" / "courtyard.exr"


@pytest.fixture(scope="session")
def courtyard(courtyard_path):
    import sphmap
    return sphmap.load(str(courtyard_path))


def random_env(rng, width, height, channels=3):
    """A positive random map (float32), smooth enough that every filter has work to do."""
    base = rng.random((height // 4 + 1, width // 4 + 1, channels)).astype(np.float32)
    img = np.kron(base, np.ones((4, 4, 1), np.float32))[:height, :width]
    return np.ascontiguousarray(img + 0.1 * rng.random((height, width, channels)).astype(np.float32))

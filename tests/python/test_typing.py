"""The stubs are precise (`mypy --strict` on an example) and match the module (stubtest)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
pytest.importorskip("mypy", reason="mypy is not installed (pip install '.[test]')")


@pytest.fixture(scope="module")
def cache(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One mypy cache for the module: numpy's stubs are analysed once, not three times."""
    return tmp_path_factory.mktemp("mypy_cache")


def mypy(*args: str, cwd: Path, cache: Path) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, MYPY_CACHE_DIR=str(cache))
    return subprocess.run([sys.executable, "-m", *args], capture_output=True, text=True, cwd=cwd, env=env, timeout=300)


def test_typing_example_passes_mypy_strict(tmp_path: Path, cache: Path) -> None:
    run = mypy("mypy", "--strict", str(HERE / "typing_example.py"), cwd=tmp_path, cache=cache)
    assert run.returncode == 0, run.stdout + run.stderr


def test_stubs_reject_wrong_calls(tmp_path: Path, cache: Path) -> None:
    bad = tmp_path / "bad.py"
    bad.write_text(
        "import numpy as np\nimport homog\n"
        "a = np.zeros((5, 2))\n"
        "homog.estimate_homography(a, a, method='prosac')\n"
        "homog.estimate_homography(a, a, threshold='3')\n"
        "homog.estimate_homography(a, a, 3.0)\n"
        "homog.normalize(a, how='l2')\n"
        "x: int = homog.estimate_homography(a, a).H\n"
    )
    run = mypy("mypy", "--strict", str(bad), cwd=tmp_path, cache=cache)
    assert run.returncode == 1
    for line in (4, 5, 6, 7, 8):
        assert f"bad.py:{line}: error" in run.stdout, run.stdout


def test_stubtest(tmp_path: Path, cache: Path) -> None:
    run = mypy("mypy.stubtest", "homog._homog", cwd=tmp_path, cache=cache)
    assert run.returncode == 0, run.stdout + run.stderr


def test_package_passes_mypy_strict(tmp_path: Path, cache: Path) -> None:
    pytest.importorskip("dask.bag", reason="homog.dask imports dask (pip install '.[test]')")
    run = mypy("mypy", "--strict", "-p", "homog", cwd=tmp_path, cache=cache)
    assert run.returncode == 0, run.stdout + run.stderr

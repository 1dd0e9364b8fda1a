"""Shared helpers for the homog Python tests (run against the installed package)."""

from __future__ import annotations

import os
import shutil
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]


class Problem(NamedTuple):
    src: np.ndarray
    dst: np.ndarray
    H: np.ndarray
    is_inlier: np.ndarray


def random_homography(rng: np.random.Generator, width: float = 1280, height: float = 720) -> np.ndarray:
    """A real perspective map of the image: corners moved by up to ±150 px (like homog-core's synth)."""
    corners = np.array([[0, 0], [width, 0], [width, height], [0, height]], float)
    moved = corners + rng.uniform(-150, 150, corners.shape)
    # Solve the 8×8 DLT system directly (test-side ground truth, independent of homog).
    a, b = [], []
    for (x, y), (u, v) in zip(corners, moved):
        a.append([x, y, 1, 0, 0, 0, -u * x, -u * y])
        a.append([0, 0, 0, x, y, 1, -v * x, -v * y])
        b += [u, v]
    h = np.linalg.solve(np.array(a), np.array(b))
    return np.append(h, 1.0).reshape(3, 3)


def apply(H: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Test-side projection with numpy (independent of homog.project)."""
    q = np.c_[pts, np.ones(len(pts))] @ H.T
    return q[:, :2] / q[:, 2:]


def make_problem(n: int = 200, outliers: float = 0.3, sigma: float = 0.5, seed: int = 0) -> Problem:
    rng = np.random.default_rng(seed)
    H = random_homography(rng)
    src = rng.uniform([0, 0], [1280, 720], (n, 2))
    dst = apply(H, src) + rng.normal(0, sigma, (n, 2))
    k = int(round(outliers * n))
    idx = rng.permutation(n)[:k]
    dst[idx] = rng.uniform([-100, -100], [1380, 820], (k, 2))
    is_inlier = np.ones(n, bool)
    is_inlier[idx] = False
    return Problem(src, dst, H, is_inlier)


@pytest.fixture
def problem() -> Problem:
    return make_problem()


def find_cli() -> Path | None:
    """The `homog` binary: target/debug, target/release, or PATH."""
    for p in (REPO / "target" / "debug" / "homog", REPO / "target" / "release" / "homog"):
        if p.is_file():
            return p
    found = shutil.which("homog")
    return Path(found) if found else None


def broadcast_h(
    centre: tuple[float, float, float],
    target: tuple[float, float],
    hfov: float,
    size: tuple[int, int],
) -> np.ndarray:
    """Pitch → image H of a pinhole camera at ``centre`` looking at ground point ``target``."""
    c = np.array(centre)
    f = np.array([target[0], target[1], 0.0]) - c
    f /= np.linalg.norm(f)
    r = np.cross(f, [0.0, 0.0, 1.0])
    r /= np.linalg.norm(r)
    d = np.cross(f, r)
    fpx = (size[0] / 2) / np.tan(np.radians(hfov) / 2)
    k = np.array([[fpx, 0, (size[0] - 1) / 2], [0, fpx, (size[1] - 1) / 2], [0, 0, 1]])
    m = np.eye(3)
    m[:, 2] = -c
    h = k @ np.vstack([r, d, f]) @ m
    return h / h[2, 2]


def _fail_the_skip(report) -> None:
    """Under ``HOMOG_TEST_NO_SKIP=1`` (set by ``scripts/test.sh``, the README's test command) turn a
    skipped report into a failure: there every optional dependency is installed and the CLI is
    built, so a skip means a test silently did not run (missing data, a stale binary, a broken
    import)."""
    if report.skipped and not hasattr(report, "wasxfail") and os.environ.get("HOMOG_TEST_NO_SKIP") == "1":
        reason = report.longrepr[2] if isinstance(report.longrepr, tuple) else str(report.longrepr)
        report.outcome = "failed"
        report.longrepr = f"skipped under HOMOG_TEST_NO_SKIP=1: {reason}"


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    """A skipped test fails under ``HOMOG_TEST_NO_SKIP=1`` (see ``_fail_the_skip``)."""
    outcome = yield
    _fail_the_skip(outcome.get_result())


@pytest.hookimpl(hookwrapper=True)
def pytest_make_collect_report(collector):
    """The same for a whole module skipped at import (``pytest.importorskip``)."""
    outcome = yield
    _fail_the_skip(outcome.get_result())

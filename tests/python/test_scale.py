"""Any coordinate scale from Python: pixels ↔ UTM metres, duplicates, score units."""

from __future__ import annotations

import numpy as np
import pytest

import homog
from conftest import apply, make_problem

S = 0.1  # metres a pixel
O = np.array([5e5, 5e6])  # UTM easting / northing, metres
F = np.array([[S, 0, O[0]], [0, S, O[1]], [0, 0, 1.0]])


def test_pixels_to_utm_and_back_match_the_pixel_problem() -> None:
    p = make_problem(n=300, outliers=0.3, sigma=0.5, seed=3)
    base = homog.estimate_homography(p.src, p.dst, threshold=3.0)
    utm = p.dst * S + O
    r = homog.estimate_homography(p.src, utm, threshold=3.0 * S)
    assert np.array_equal(r.inliers, base.inliers)
    # the same map: F·H_px, to 1 µm (1e-5 px) over the image
    grid = np.array([[x, y] for x in (0, 640, 1280) for y in (0, 360, 720)], float)
    assert np.abs(homog.project(r.H, grid) - (apply(base.H, grid) * S + O)).max() < 1e-6
    assert r.score == pytest.approx(base.score * S * S, rel=1e-6)  # destination units²
    assert r.rms == pytest.approx(base.rms * S, rel=1e-6)
    # UTM → pixels (source far off), find_homography returns the map too
    H, mask = homog.find_homography(utm, p.src, "msac", 3.0)
    assert H is not None and mask is not None
    back = homog.project(H, utm[base.inliers])
    assert np.median(np.linalg.norm(back - p.src[base.inliers], axis=1)) < 1.0
    # the matrix itself (entries of 5·10⁶) through invert / compose / normalize
    Hi = homog.invert(r.H)
    assert np.abs(homog.project(Hi, homog.project(r.H, grid)) - grid).max() < 1e-4
    Hp = homog.compose(np.linalg.inv(F), r.H)
    assert np.abs(homog.project(Hp, grid) - apply(base.H, grid)).max() < 1e-5
    assert homog.normalize(r.H)[2, 2] == 1.0


def test_duplicates_count_once_and_too_few_distinct_is_an_error() -> None:
    p = make_problem(n=4, outliers=0.0, sigma=0.0, seed=1)
    r = homog.estimate_homography(np.repeat(p.src, 30, axis=0), np.repeat(p.dst, 30, axis=0))
    assert r.num_inliers == 4 and r.inliers.sum() == 120
    with pytest.raises(homog.TooFewPointsError, match="duplicates"):
        homog.estimate_homography(np.repeat(p.src[:3], 40, axis=0), np.repeat(p.dst[:3], 40, axis=0))

"""Accuracy on homogr_sift (tests/data/homogr_sift): the 16 homogr image pairs matched as users
match them (OpenCV SIFT, ratio test, 1–52 % inliers), scored on the homogr validation points.

Default options of ``homog.estimate_homography``, uniform sampling and PROSAC (quality =
1 − ratio), at ratio < 0.85 and < 0.95; the bounds are the Rust test's
(tests/rust/real_data.rs::homogr_sift_pairs_within_5px): pairs within 5 px and the upper median
(the 9th smallest of the 16 errors; LePoint2 and LePoint3 have almost no true matches, so the
errors include failures, which count as infinite).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import homog

DATA = Path(__file__).resolve().parents[2] / "tests" / "data"
OK_PX = 5.0
# (ratio, prosac) -> (pairs within 5 px at least, upper median at most)
BOUNDS = {
    (0.85, False): (13, 1.90),
    (0.85, True): (14, 1.87),
    (0.95, False): (13, 1.40),
    (0.95, True): (12, 1.83),
}


def pair_names() -> list[str]:
    return sorted(p.name[: -len("_pts.txt")] for p in (DATA / "homogr").glob("*_pts.txt"))


def validation(name: str) -> tuple[np.ndarray, np.ndarray]:
    t = np.loadtxt(DATA / "homogr" / f"{name}_pts.txt")
    v = t[t[:, 6] == 1]
    return v[:, 0:2] / v[:, 2:3], v[:, 3:5] / v[:, 5:6]


def matches(name: str) -> np.ndarray:
    return np.loadtxt(DATA / "homogr_sift" / f"{name}_matches.csv", delimiter=",", skiprows=1, ndmin=2)


@pytest.mark.parametrize(("ratio", "prosac"), list(BOUNDS))
def test_homogr_sift_default_options(ratio: float, prosac: bool) -> None:
    names = pair_names()
    assert len(names) == 16, f"the homogr pairs are missing from {DATA / 'homogr'}"
    errors = []
    for name in names:
        v_src, v_dst = validation(name)
        m = matches(name)
        m = m[m[:, 4] < ratio]
        quality = 1.0 - m[:, 4] if prosac else None
        try:
            r = homog.estimate_homography(m[:, 0:2], m[:, 2:4], quality=quality)
            err = float(np.linalg.norm(homog.project(r.H, v_src) - v_dst, axis=1).mean())
        except homog.HomogError:
            err = float("inf")
        errors.append((name, err))
    values = np.sort([e for _, e in errors])
    within = int((values <= OK_PX).sum())
    at_least, max_median = BOUNDS[(ratio, prosac)]
    report = "\n".join(f"{n:>14}: {e:9.3f} px" for n, e in errors)
    report += f"\nwithin 5 px {within}/16, upper median {values[8]:.3f} px"
    print(f"\nhomogr_sift ratio < {ratio}, {'PROSAC' if prosac else 'uniform'}:\n{report}")
    assert within >= at_least, report
    assert values[8] <= max_median, report

"""Accuracy on the CMP 'homogr' pairs (Lebeda, Matas, Chum 2012) in tests/data/homogr.

Per pair: estimate H on the tentative matches (flag 0), map the 8 hand-annotated validation
points (flag 1) of image A, and take the mean distance to their positions in image B. The
peers measured on the same data (tests/data/README.md): OpenCV USAC_MAGSAC median 1.49 px,
PoseLib 1.57 px, OpenCV RANSAC 1.73 px; a least-squares fit to the true inliers, 0.94 px.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import homog

DATA = Path(__file__).resolve().parents[2] / "tests" / "data" / "homogr"
MEDIAN_PX = 2.0
WORST_PX = 10.0


def load(name: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    t = np.loadtxt(DATA / f"{name}_pts.txt")
    model = np.loadtxt(DATA / f"{name}_model.txt")  # maps B -> A
    tentative, validation = t[t[:, 6] == 0], t[t[:, 6] == 1]
    return tentative[:, 0:2], tentative[:, 3:5], validation[:, 0:2], validation[:, 3:5], np.linalg.inv(model)


def pair_names() -> list[str]:
    return sorted(p.name[: -len("_pts.txt")] for p in DATA.glob("*_pts.txt"))


@pytest.fixture(scope="module")
def errors() -> dict[str, tuple[float, int, int]]:
    assert len(pair_names()) == 16, f"the homogr pairs are missing from {DATA}"
    out = {}
    for name in pair_names():
        src, dst, v_src, v_dst, truth = load(name)
        assert len(v_src) == 8
        # the ground truth itself is exact on the validation points
        assert np.abs(homog.project(truth, v_src) - v_dst).max() < 1e-6
        r = homog.estimate_homography(src, dst)
        err = np.linalg.norm(homog.project(r.H, v_src) - v_dst, axis=1).mean()
        out[name] = (float(err), r.num_inliers, len(src))
    return out


def test_homogr_accuracy(errors: dict[str, tuple[float, int, int]]) -> None:
    assert len(errors) == 16
    lines = [f"{name:>14}: {e:7.3f} px  ({k}/{n} inliers)" for name, (e, k, n) in errors.items()]
    values = np.array([e for e, _, _ in errors.values()])
    lines.append(f"{'median':>14}: {np.median(values):7.3f} px   mean {values.mean():.3f} px   max {values.max():.3f} px")
    print("\nhomogr, lo-ransac, threshold 3 px, seed 0 — mean validation-point error per pair:\n" + "\n".join(lines))
    assert np.median(values) <= MEDIAN_PX, "\n".join(lines)
    assert values.max() < WORST_PX, "\n".join(lines)

"""Properties (hypothesis, derandomized: the same examples every run) of ``homog.project`` /
``homog.invert`` and of ``estimate_homography``'s inlier mask, on problems moved out of the
1280×720 pixel frame: a far frame (scale 10⁻³…10³, offsets up to ±10⁶) on one side and a scaled
one on the other, as the Rust properties in ``tests/rust/reliability.rs`` do."""

from __future__ import annotations

import numpy as np
from conftest import apply, make_problem, random_homography
from hypothesis import given, settings
from hypothesis import strategies as st

import homog

PROPERTY = settings(derandomize=True, database=None, deadline=None, max_examples=60)

METHODS = ["ransac", "msac", "magsac", "lo-ransac"]  # lmeds derives its own threshold


def frame_matrix(s: float, ox: float, oy: float) -> np.ndarray:
    """The frame change ``w = s·p + o`` as a matrix."""
    return np.array([[s, 0.0, ox], [0.0, s, oy], [0.0, 0.0, 1.0]])


@st.composite
def frames(draw: st.DrawFn) -> tuple[np.ndarray, np.ndarray]:
    """(source, destination) frames: one far (or, one time in four, pixels), the other scaled."""
    if draw(st.integers(0, 3)) == 0:
        far = np.eye(3)
    else:
        far = frame_matrix(
            10.0 ** draw(st.floats(-3, 3)), draw(st.floats(-1e6, 1e6)), draw(st.floats(-1e6, 1e6))
        )
    near = frame_matrix(10.0 ** draw(st.floats(-3, 3)), 0.0, 0.0)
    return (far, near) if draw(st.booleans()) else (near, far)


def to_frame(t: np.ndarray, pts: np.ndarray) -> np.ndarray:
    return pts * t[0, 0] + t[:2, 2]


@PROPERTY
@given(seed=st.integers(0, 2**32 - 1), fr=frames(), n=st.integers(1, 64))
def test_invert_maps_back_wherever_defined(seed: int, fr: tuple[np.ndarray, np.ndarray], n: int) -> None:
    rng = np.random.default_rng(seed)
    fs, fd = fr
    H = fd @ random_homography(rng) @ np.linalg.inv(fs)
    # points over and around the frame (the corners move by ≤ 150 px: no vanishing line there)
    p = to_frame(fs, rng.uniform([-640, -360], [1920, 1080], (n, 2)))
    Hi = homog.invert(H)
    back = homog.project(Hi, homog.project(H, p))
    # first-order round-off of the two products in homogeneous coordinates (see the Rust test)
    h = H / H[2, 2]
    x = np.c_[np.abs(p), np.ones(n)]
    bound = (np.abs(Hi) @ (np.abs(h) @ x.T)).T
    c = abs((Hi @ h)[2, 2])
    allowance = 16 * np.finfo(float).eps * (bound[:, 0] + bound[:, 1] + np.abs(p).sum(1) * bound[:, 2]) / c
    err = np.linalg.norm(back - p, axis=1)
    assert np.all(err <= allowance), (err / allowance).max()


@PROPERTY
@given(
    seed=st.integers(0, 2**32 - 1),
    fr=frames(),
    n=st.integers(20, 300),
    outliers=st.floats(0.0, 0.6),
    method=st.sampled_from(METHODS),
    refine=st.booleans(),
    rseed=st.integers(0, 2**63 - 1),
)
def test_reported_inliers_are_within_the_threshold(
    seed: int,
    fr: tuple[np.ndarray, np.ndarray],
    n: int,
    outliers: float,
    method: str,
    refine: bool,
    rseed: int,
) -> None:
    fs, fd = fr
    p = make_problem(n=n, outliers=outliers, sigma=1.0, seed=seed)
    src, dst = to_frame(fs, p.src), to_frame(fd, p.dst)
    threshold = 3.0 * fd[0, 0]
    r = homog.estimate_homography(src, dst, method=method, threshold=threshold, refine=refine, seed=rseed)  # type: ignore[arg-type]
    assert r.inliers.shape == (n,) and 4 <= r.num_inliers <= int(r.inliers.sum())
    residual = np.linalg.norm(apply(r.H, src[r.inliers]) - dst[r.inliers], axis=1)
    assert np.all(residual < threshold), (method, residual.max(), threshold)

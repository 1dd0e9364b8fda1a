"""Uses the public API with full annotations; `mypy --strict` must accept it (test_typing.py)."""

from __future__ import annotations

import pickle

import numpy as np
from numpy.typing import NDArray

import homog

src: NDArray[np.float64] = np.array([[0, 0], [100, 0], [100, 100], [0, 100], [50, 50], [20, 80]], float)
dst: NDArray[np.float64] = homog.project(np.array([[2.0, 0, 1], [0, 2, 1], [0, 0, 1]]), src)

H4: NDArray[np.float64] = homog.homography_4pt(src[:4], dst[:4].tolist())
Hg, scales = homog.homography_gauss_jordan(src[:4], dst[:4])
s1: float = float(scales[0])
Hd: NDArray[np.float64] = homog.homography_dlt(src, dst, weights=np.ones(len(src)))

refined: homog.RefineResult = homog.refine_homography(src, dst, Hd, residual="symmetric", loss="huber", loss_scale=1.5)
cov: NDArray[np.float64] = refined.covariance_unit
converged: bool = refined.converged

r: homog.RobustResult = homog.estimate_homography(src, dst, method="magsac", threshold=2.0, seed=7, quality=np.ones(6))
mask: NDArray[np.bool_] = r.inliers
count: int = r.num_inliers
reason: str = r.stop_reason
spread: float = r.degeneracy.spread
same: bool = pickle.loads(pickle.dumps(r)) == r

H, m = homog.find_homography(src.astype(np.float32).reshape(-1, 1, 2), dst, "ransac", 3.0)
if H is not None and m is not None:
    u8: NDArray[np.uint8] = m
    first: float = float(H[0, 0])

results: list[homog.RobustResult] = homog.estimate_homography_batch([(src, dst), (src, dst, np.ones(6))], max_iterations=500)
Hi: NDArray[np.float64] = homog.normalize(homog.compose(homog.invert(r.H), r.H), how="unit")

try:
    homog.estimate_homography(src[:3], dst[:3])
except homog.TooFewPointsError as err:
    message: str = str(err)
except homog.HomogError:
    pass

hom: homog.Homography = homog.Homography(r.H) @ homog.Homography.from_matrix(H4).inverse()
mapped: NDArray[np.float64] = hom.normalized("unit").map(src)
as_array: NDArray[np.float64] = homog.project(hom, src)

version: str = homog.__version__

"""homog.find_homography as a drop-in for cv2.findHomography: signature, methods, results.

The comparisons with OpenCV itself run where ``cv2`` imports (``opencv-python-headless`` is in
the ``[test]`` extra); the rest needs only homog.
"""

from __future__ import annotations

import inspect

import numpy as np
import pytest

import homog
from conftest import apply, make_problem

try:
    import cv2
except ImportError as err:  # pragma: no cover - the [test] extra installs it
    cv2 = None
    CV2_MISSING = f"cv2 cannot be imported ({err}); pip install '.[test]' installs opencv-python-headless"
else:
    CV2_MISSING = ""

needs_cv2 = pytest.mark.skipif(cv2 is None, reason=CV2_MISSING or "cv2 present")

# OpenCV's constants, as plain ints (so the tests without cv2 use the same values)
LMEDS, RANSAC, RHO = 4, 8, 16
USAC_DEFAULT, USAC_PARALLEL, USAC_FM_8PTS, USAC_FAST, USAC_ACCURATE, USAC_PROSAC, USAC_MAGSAC = 32, 33, 34, 35, 36, 37, 38


def tutorial_points(n: int = 120, outliers: float = 0.25, seed: int = 3) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Matches as OpenCV's feature tutorial builds them: (N, 1, 2) float32, plus the truth mask."""
    p = make_problem(n=n, outliers=outliers, sigma=0.3, seed=seed)
    src_pts = p.src.astype(np.float32).reshape(-1, 1, 2)
    dst_pts = p.dst.astype(np.float32).reshape(-1, 1, 2)
    return src_pts, dst_pts, p.is_inlier


def test_the_signature_is_opencvs_then_homogs_keywords() -> None:
    params = inspect.signature(homog.find_homography).parameters
    names = list(params)
    assert names[:7] == ["srcPoints", "dstPoints", "method", "ransacReprojThreshold", "mask", "maxIters", "confidence"]
    assert [params[n].default for n in names[2:7]] == [0, 3.0, None, 2000, 0.995]
    assert all(params[n].kind is inspect.Parameter.POSITIONAL_OR_KEYWORD for n in names[:7])
    homog_keywords = ["threshold", "max_iterations", "min_iterations", "max_sample_draws", "seed", "quality", "refine"]
    assert names[7:] == homog_keywords
    assert all(params[n].kind is inspect.Parameter.KEYWORD_ONLY for n in homog_keywords)
    if cv2 is not None:
        # OpenCV's own docstring lists the same parameters, in the same order
        doc = cv2.findHomography.__doc__ or ""
        assert "findHomography(srcPoints, dstPoints[, method[, ransacReprojThreshold[, mask[, maxIters[, confidence]]]]])" in doc


def test_the_opencv_tutorial_sequence_runs_unchanged() -> None:
    # from OpenCV's "Feature Matching + Homography to find Objects" tutorial, cv2 → homog
    src_pts, dst_pts, truth = tutorial_points()
    M, mask = homog.find_homography(src_pts, dst_pts, RANSAC, 5.0)
    assert M is not None and mask is not None
    matchesMask = mask.ravel().tolist()
    assert isinstance(matchesMask, list) and set(matchesMask) <= {0, 1} and len(matchesMask) == 120
    assert matchesMask == truth.astype(int).tolist()
    h, w = 720, 1280
    pts = np.float32([[0, 0], [0, h - 1], [w - 1, h - 1], [w - 1, 0]]).reshape(-1, 1, 2)
    dst = homog.project(M, pts.reshape(-1, 2))  # cv2.perspectiveTransform(pts, M)
    assert dst.shape == (4, 2)
    # keyword calls, as OpenCV's docs spell them
    M2, mask2 = homog.find_homography(srcPoints=src_pts, dstPoints=dst_pts, method=RANSAC, ransacReprojThreshold=5.0)
    assert np.array_equal(M, M2) and np.array_equal(mask, mask2)
    M3, _ = homog.find_homography(src_pts, dst_pts, RANSAC, 5.0, maxIters=2000, confidence=0.995)
    assert np.array_equal(M, M3)
    # mask= as an output array, filled in place like OpenCV's
    out = np.zeros((120, 1), np.uint8)
    _, returned = homog.find_homography(src_pts, dst_pts, RANSAC, 5.0, out)
    assert np.array_equal(out, returned)
    with pytest.raises(TypeError, match="uint8"):
        homog.find_homography(src_pts, dst_pts, RANSAC, 5.0, np.zeros((119, 1), np.uint8))


def test_results_have_opencvs_shapes_and_dtypes_for_every_method() -> None:
    src_pts, dst_pts, truth = tutorial_points()
    for method in [0, LMEDS, RANSAC, RHO, USAC_DEFAULT, USAC_PARALLEL, USAC_FAST, USAC_ACCURATE, USAC_PROSAC, USAC_MAGSAC]:
        H, mask = homog.find_homography(src_pts, dst_pts, method, 3.0)
        assert H is not None and mask is not None, method
        assert H.shape == (3, 3) and H.dtype == np.float64 and H[2, 2] == 1.0, method
        assert mask.shape == (120, 1) and mask.dtype == np.uint8, method
        if method == 0:
            # every point is fitted; the mask says which are within the threshold of the fit
            err = np.linalg.norm(apply(H, src_pts.reshape(-1, 2)) - dst_pts.reshape(-1, 2), axis=1)
            assert mask.ravel().tolist() == (err < 3.0).astype(int).tolist()
        else:
            assert mask.ravel().tolist() == truth.astype(int).tolist(), method


def test_method_constants_map_to_homog_methods() -> None:
    p = make_problem(n=150, outliers=0.3, seed=5)
    kw = dict(confidence=0.995, max_iterations=2000)
    same = {
        LMEDS: dict(method="lmeds"),
        RANSAC: dict(method="ransac"),
        RHO: dict(method="msac", quality=-np.arange(150.0)),
        USAC_DEFAULT: dict(method="lo-ransac"),
        USAC_PROSAC: dict(method="lo-ransac", quality=-np.arange(150.0)),
        USAC_MAGSAC: dict(method="magsac"),
    }
    for code, options in same.items():
        H, mask = homog.find_homography(p.src, p.dst, code, 3.0)
        r = homog.estimate_homography(p.src, p.dst, threshold=3.0, **kw, **options)  # type: ignore[arg-type]
        assert mask is not None and np.array_equal(H, r.H) and np.array_equal(mask[:, 0] == 1, r.inliers), code
    # method 0: least squares over every point, then LM (as homography_dlt + refine_homography)
    clean = make_problem(n=50, outliers=0.0, seed=6)
    H0, mask0 = homog.find_homography(clean.src, clean.dst)
    fit = homog.refine_homography(clean.src, clean.dst, homog.homography_dlt(clean.src, clean.dst))
    assert mask0 is not None and mask0.all() and np.array_equal(H0, fit.H)
    moved = clean.dst.copy()
    moved[[3, 10]] += 40.0
    _, mask1 = homog.find_homography(clean.src, moved, 0, 3.0)
    assert mask1 is not None and mask1[[3, 10], 0].tolist() == [0, 0]
    H0n, _ = homog.find_homography(clean.src, clean.dst, refine=False)
    assert np.array_equal(H0n, homog.homography_dlt(clean.src, clean.dst))


def test_method_names_in_any_case() -> None:
    p = make_problem(n=80, seed=7)
    ref, _ = homog.find_homography(p.src, p.dst, "lo-ransac")
    for name in ["LO-RANSAC", "Lo_Ransac", "lo_ransac"]:
        assert np.array_equal(homog.find_homography(p.src, p.dst, name)[0], ref), name
    assert np.array_equal(homog.find_homography(p.src, p.dst, "RANSAC")[0], homog.find_homography(p.src, p.dst, RANSAC)[0])
    assert np.array_equal(homog.find_homography(p.src, p.dst, "LMEDS")[0], homog.find_homography(p.src, p.dst, LMEDS)[0])
    with pytest.raises(homog.InvalidOptionError, match="bogus"):
        homog.find_homography(p.src, p.dst, "bogus")
    with pytest.raises(homog.InvalidOptionError, match="USAC_FM_8PTS is for fundamental matrices"):
        homog.find_homography(p.src, p.dst, USAC_FM_8PTS)
    with pytest.raises(homog.InvalidOptionError, match="RANSAC \\(8\\)"):
        homog.find_homography(p.src, p.dst, 9)
    with pytest.raises(TypeError, match="not bool"):
        homog.find_homography(p.src, p.dst, True)
    with pytest.raises(TypeError, match="not float"):
        homog.find_homography(p.src, p.dst, 8.0)  # type: ignore[arg-type]


def test_homog_keywords_alongside_and_both_names_refused() -> None:
    p = make_problem(n=100, seed=8)
    a = homog.find_homography(p.src, p.dst, RANSAC, 2.0, maxIters=500, seed=4)
    b = homog.find_homography(p.src, p.dst, "ransac", threshold=2.0, max_iterations=500, seed=4)
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])
    r = homog.estimate_homography(p.src, p.dst, method="ransac", threshold=2.0, max_iterations=500, confidence=0.995, seed=4)
    assert np.array_equal(a[0], r.H)
    with pytest.raises(TypeError, match="ransacReprojThreshold and threshold"):
        homog.find_homography(p.src, p.dst, RANSAC, 2.0, threshold=2.0)
    with pytest.raises(TypeError, match="maxIters and max_iterations"):
        homog.find_homography(p.src, p.dst, RANSAC, maxIters=10, max_iterations=10)
    # homog's checks of the values apply to the OpenCV names too
    with pytest.raises(homog.InvalidOptionError, match="`threshold`"):
        homog.find_homography(p.src, p.dst, RANSAC, -1.0)
    with pytest.raises(homog.InvalidOptionError, match="`confidence`"):
        homog.find_homography(p.src, p.dst, 0, 3.0, None, 2000, 1.5)


@needs_cv2
def test_same_inliers_as_opencv_on_the_tutorial_call() -> None:
    assert cv2 is not None
    assert (cv2.LMEDS, cv2.RANSAC, cv2.RHO, cv2.USAC_DEFAULT, cv2.USAC_PROSAC, cv2.USAC_MAGSAC) == (
        LMEDS,
        RANSAC,
        RHO,
        USAC_DEFAULT,
        USAC_PROSAC,
        USAC_MAGSAC,
    )
    for seed in range(3):
        src_pts, dst_pts, truth = tutorial_points(n=150, outliers=0.3, seed=40 + seed)
        for method in [cv2.RANSAC, cv2.LMEDS, cv2.USAC_MAGSAC, cv2.USAC_DEFAULT]:
            M_cv, mask_cv = cv2.findHomography(src_pts, dst_pts, method, 5.0)
            M, mask = homog.find_homography(src_pts, dst_pts, method, 5.0)
            assert M is not None and mask is not None
            assert (M.shape, M.dtype, mask.shape, mask.dtype) == (M_cv.shape, M_cv.dtype, mask_cv.shape, mask_cv.dtype), method
            # well-separated outliers: both find exactly the true inliers
            assert mask.ravel().tolist() == mask_cv.ravel().tolist() == truth.astype(int).tolist(), (seed, method)
            # the same model within the noise, over the inliers
            s = src_pts.reshape(-1, 2)[truth].astype(np.float64)
            gap = np.linalg.norm(apply(M, s) - apply(M_cv, s), axis=1).max()
            assert gap < 1.0, (seed, method, gap)
    # method 0, least squares on every point: the same fit, the same mask (within the threshold)
    p = make_problem(n=60, outliers=0.0, sigma=0.5, seed=44)
    src_pts, dst_pts = p.src.astype(np.float32).reshape(-1, 1, 2), p.dst.astype(np.float32).reshape(-1, 1, 2)
    dst_pts[[3, 10, 20]] += np.float32(25.0)
    for thr in (1.0, 3.0):
        M_cv, mask_cv = cv2.findHomography(src_pts, dst_pts, 0, thr)
        M, mask = homog.find_homography(src_pts, dst_pts, 0, thr)
        assert M is not None and mask is not None
        assert (M.shape, M.dtype, mask.shape, mask.dtype) == (M_cv.shape, M_cv.dtype, mask_cv.shape, mask_cv.dtype)
        assert mask.ravel().tolist() == mask_cv.ravel().tolist(), thr
        s = src_pts.reshape(-1, 2).astype(np.float64)
        assert np.linalg.norm(apply(M, s) - apply(M_cv, s), axis=1).max() < 0.05
    # no model: OpenCV returns None, (an empty mask in some versions); homog (None, None)
    x = np.linspace(0, 500, 50, dtype=np.float32)
    line = np.c_[x, 0.5 * x + 3].reshape(-1, 1, 2)
    assert homog.find_homography(line, line + 1, cv2.RANSAC, 3.0) == (None, None)

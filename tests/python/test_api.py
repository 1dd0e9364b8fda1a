"""API, shapes and dtypes, solver agreement, round trips, results, determinism, threads."""

from __future__ import annotations

import pickle
import sys
import threading
import time

import numpy as np
import pytest

import homog
from conftest import Problem, apply, make_problem, random_homography

SQUARE = np.array([[0, 0], [100, 0], [100, 100], [0, 100]], float)
QUAD = np.array([[10, 12], [230, 5], [250, 190], [3, 170]], float)


def test_version_is_the_crate_version() -> None:
    assert homog.__version__ == homog._homog.__version__
    parts = homog.__version__.split(".")
    assert len(parts) == 3 and all(p.isdigit() for p in parts)


def test_all_names_exist_and_have_docs() -> None:
    for name in homog.__all__:
        obj = getattr(homog, name)
        if name != "__version__":
            assert obj.__doc__, name


# --- input coercion -----------------------------------------------------------------------


def _variants(a: np.ndarray) -> dict[str, object]:
    return {
        "float64": a,
        "float32": a.astype(np.float32),
        "fortran": np.asfortranarray(a),
        "strided": np.repeat(a, 2, axis=0)[::2],
        "list": a.tolist(),
        "tuple": tuple(map(tuple, a.tolist())),
        "n12": a.reshape(-1, 1, 2),
        "int": a.astype(np.int64),
        "big-endian": a.astype(">f8"),
    }


@pytest.mark.parametrize("kind", list(_variants(SQUARE)))
def test_point_inputs_are_accepted(kind: str) -> None:
    H = homog.homography_4pt(_variants(SQUARE)[kind], _variants(QUAD)[kind])
    assert H.shape == (3, 3) and H.dtype == np.float64 and H.flags.c_contiguous
    # the integer and float32 copies hold the same values here, so every layout is bit-identical
    assert np.array_equal(H, homog.homography_4pt(SQUARE, QUAD))
    assert np.allclose(apply(H, SQUARE), QUAD, atol=1e-9)


def test_unaligned_and_readonly_arrays(problem: Problem) -> None:
    # what pickle protocol 5 (Dask) can hand over: float64 data at an odd address
    raw = np.frombuffer(b"\0" + problem.src.tobytes(), dtype=np.float64, offset=1).reshape(-1, 2)
    assert not raw.flags.aligned and not raw.flags.writeable
    ref = homog.estimate_homography(problem.src, problem.dst)
    assert homog.estimate_homography(raw, problem.dst) == ref
    assert np.array_equal(homog.project(np.eye(3), raw), problem.src)
    w = np.frombuffer(b"\0" + np.ones(200).tobytes(), dtype=np.float64, offset=1)
    assert np.array_equal(homog.homography_dlt(raw, problem.dst, w), homog.homography_dlt(problem.src, problem.dst))


def test_float32_is_converted_to_float64_exactly(problem: Problem) -> None:
    s32, d32 = problem.src.astype(np.float32), problem.dst.astype(np.float32)
    a = homog.estimate_homography(s32, d32, seed=4)
    b = homog.estimate_homography(s32.astype(np.float64), d32.astype(np.float64), seed=4)
    assert a == b


def test_layouts_give_identical_results(problem: Problem) -> None:
    ref = homog.estimate_homography(problem.src, problem.dst)
    for src, dst in [
        (np.asfortranarray(problem.src), np.asfortranarray(problem.dst)),
        (problem.src.reshape(-1, 1, 2), problem.dst.reshape(-1, 1, 2)),
        (problem.src.tolist(), problem.dst.tolist()),
    ]:
        assert homog.estimate_homography(src, dst) == ref


def test_inputs_are_not_modified(problem: Problem) -> None:
    src, dst = problem.src.copy(), problem.dst.copy()
    homog.estimate_homography(src, dst)
    homog.refine_homography(src[:20], dst[:20], problem.H)
    assert np.array_equal(src, problem.src) and np.array_equal(dst, problem.dst)


@pytest.mark.parametrize("kind", [k for k in _variants(SQUARE) if k not in ("float32", "int")])
def test_robust_point_inputs_in_place_or_converted(problem: Problem, kind: str) -> None:
    # C-ordered, aligned, native float64 (N, 2) and (N, 1, 2) arrays are read in place by
    # reading numpy's array header; every other layout is converted; all give the same bits
    src, dst = _variants(problem.src)[kind], _variants(problem.dst)[kind]
    assert homog.estimate_homography(src, dst) == homog.estimate_homography(problem.src, problem.dst)


def test_robust_reads_read_only_arrays_and_strided_views(problem: Problem) -> None:
    ro = problem.src.copy()
    ro.flags.writeable = False
    assert homog.estimate_homography(ro, problem.dst) == homog.estimate_homography(problem.src, problem.dst)
    view = np.ascontiguousarray(np.hstack([problem.src, problem.dst]))[:, 2:]  # strided view
    assert homog.estimate_homography(problem.src, view) == homog.estimate_homography(problem.src, problem.dst)


def test_arrays_read_in_place_are_released(problem: Problem) -> None:
    # estimate_homography / find_homography read C-ordered float64 arrays without a copy
    # (the array header and data are read directly, no borrow is registered); the arrays stay
    # writable, also after an error, and the same array may be passed twice
    src = problem.src.copy()
    ref = homog.estimate_homography(src, problem.dst)
    assert np.allclose(homog.estimate_homography(src, src).H, np.eye(3), atol=1e-9)
    with pytest.raises(homog.DegenerateError):
        homog.estimate_homography(src, np.zeros_like(src))
    H, mask = homog.find_homography(src, problem.dst, "lo-ransac", confidence=0.999, max_iterations=10000)
    assert np.array_equal(H, ref.H) and mask.ravel().astype(bool).tolist() == ref.inliers.tolist()
    src[0] += 1000.0  # writable again, and the next call reads the new values
    assert not homog.estimate_homography(src, problem.dst).inliers[0]


# --- solvers ------------------------------------------------------------------------------


def test_4pt_equals_gauss_jordan_equals_dlt_on_exact_data() -> None:
    rng = np.random.default_rng(3)
    for _ in range(5):
        H = random_homography(rng)
        src = rng.uniform([0, 0], [1280, 720], (4, 2))
        dst = apply(H, src)
        h4 = homog.homography_4pt(src, dst)
        hg, scales = homog.homography_gauss_jordan(src, dst)
        hd = homog.homography_dlt(src, dst)
        assert scales.shape == (3,) and hg.shape == (3, 3)
        # the seed form keeps its own scale: H @ p4 == q4 exactly (homogeneous coordinate 1)
        assert np.allclose(hg @ [*src[3], 1], [*dst[3], 1], rtol=1e-9)
        hgn = homog.normalize(hg)
        assert np.allclose(h4, H, rtol=1e-7, atol=1e-9)
        assert np.allclose(hgn, h4, rtol=1e-8, atol=1e-10)
        assert np.allclose(hd, h4, rtol=1e-8, atol=1e-10)


def test_dlt_on_many_exact_points_and_weights(problem: Problem) -> None:
    inl = problem.is_inlier
    exact_dst = apply(problem.H, problem.src)
    H = homog.homography_dlt(problem.src, exact_dst)
    assert np.allclose(H, problem.H, rtol=1e-8, atol=1e-10)
    # zero weights switch the outliers off
    Hw = homog.homography_dlt(problem.src, np.where(inl[:, None], exact_dst, problem.dst), inl.astype(float))
    assert np.allclose(Hw, problem.H, rtol=1e-7, atol=1e-9)


def test_refine_improves_and_reports_covariance() -> None:
    p = make_problem(n=60, outliers=0.0, sigma=1.0, seed=5)
    start = homog.homography_4pt(p.src[:4], p.dst[:4])
    r = homog.refine_homography(p.src, p.dst, start)
    assert isinstance(r, homog.RefineResult)
    assert r.rms < r.initial_rms and 0.5 < r.rms < 1.5 and r.sigma >= r.rms
    # the optimum: the same H as refined from the DLT (the 4-point start is pixels off it)
    best = homog.refine_homography(p.src, p.dst, homog.homography_dlt(p.src, p.dst))
    assert np.allclose(r.H, best.H, rtol=1e-7, atol=1e-10)
    assert not np.allclose(start / start[2, 2], best.H, rtol=1e-3, atol=1e-6)
    assert r.H.shape == (3, 3) and r.H[2, 2] == 1.0 and r.normalization == "h33"
    assert r.covariance.shape == r.covariance_unit.shape == (9, 9)
    assert np.allclose(r.covariance, r.covariance_unit * r.sigma**2)
    assert np.allclose(r.covariance, r.covariance.T) and np.all(r.covariance[8] == 0)
    assert r.iterations >= 1 and isinstance(r.converged, bool)
    sym = homog.refine_homography(p.src, p.dst, start, residual="symmetric", loss="huber", loss_scale=2.0)
    assert sym.rms < sym.initial_rms
    c = homog.refine_homography(p.src, p.dst, start, loss="cauchy", max_iterations=3)
    assert c.iterations <= 3
    assert pickle.loads(pickle.dumps(r)) == r
    assert "RefineResult(rms=" in repr(r)


def test_refine_rejects_bad_options(problem: Problem) -> None:
    with pytest.raises(homog.InvalidOptionError, match="loss"):
        homog.refine_homography(problem.src, problem.dst, problem.H, loss="l1")  # type: ignore[arg-type]
    with pytest.raises(homog.InvalidOptionError, match="residual"):
        homog.refine_homography(problem.src, problem.dst, problem.H, residual="backward")  # type: ignore[arg-type]
    with pytest.raises(homog.InvalidOptionError, match="loss_scale"):
        homog.refine_homography(problem.src, problem.dst, problem.H, loss_scale=2.0)
    with pytest.raises(homog.InvalidOptionError):
        homog.refine_homography(problem.src, problem.dst, problem.H, loss="huber", loss_scale=-1.0)


# --- homography helpers -------------------------------------------------------------------


def test_project_round_trip_and_helpers() -> None:
    rng = np.random.default_rng(11)
    H = random_homography(rng)
    pts = rng.uniform([0, 0], [1280, 720], (50, 2))
    out = homog.project(H, pts)
    assert out.shape == (50, 2) and out.dtype == np.float64
    assert np.allclose(out, apply(H, pts), rtol=1e-12)
    back = homog.project(homog.invert(H), out)
    assert np.allclose(back, pts, atol=1e-8)
    assert np.allclose(homog.project(H, pts.reshape(-1, 1, 2)), out)
    # any scale of H maps the same
    assert np.allclose(homog.project(-3.7 * H, pts), out, rtol=1e-12)
    G = random_homography(rng)
    assert np.allclose(homog.project(homog.compose(G, H), pts), apply(G, apply(H, pts)), rtol=1e-9)
    assert np.allclose(homog.compose(homog.invert(H), H), np.eye(3), atol=1e-9)
    unit = homog.normalize(H, "unit")
    assert np.isclose(np.linalg.norm(unit), 1.0) and unit[2, 2] > 0
    assert np.allclose(homog.normalize(unit), H / H[2, 2])
    with pytest.raises(homog.InvalidOptionError, match="how"):
        homog.normalize(H, "frobenius")  # type: ignore[arg-type]


def test_normalize_falls_back_to_unit_norm_when_h33_is_zero() -> None:
    H = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [1.0, 0.0, 1e-12]])
    n = homog.normalize(H)
    assert np.isclose(np.linalg.norm(n), 1.0)


def test_homography_class() -> None:
    rng = np.random.default_rng(12)
    M = random_homography(rng)
    h = homog.Homography(3.0 * M)
    assert np.allclose(h.H, M, rtol=1e-12) and h.H[2, 2] == 1.0 and h.normalization == "h33"
    assert homog.Homography.from_matrix(M) == homog.Homography(M)
    pts = rng.uniform(0, 700, (20, 2))
    assert np.array_equal(h.map(pts), homog.project(h.H, pts))
    assert np.array_equal(h.inverse().H, homog.invert(h.H))
    g = homog.Homography(random_homography(rng))
    assert (g @ h) == g.compose(h) and np.array_equal((g @ h).H, homog.compose(g.H, h.H))
    assert np.allclose((h.inverse() @ h).H, np.eye(3), atol=1e-9)
    u = h.normalized("unit")
    assert u.normalization == "unit" and np.isclose(np.linalg.norm(u.H), 1.0)
    assert np.asarray(h).shape == (3, 3) and np.asarray(h, dtype=np.float32).dtype == np.float32
    assert np.array_equal(homog.project(h, pts), h.map(pts))  # usable wherever an H is
    for x in (h, u):
        back = pickle.loads(pickle.dumps(x))
        assert back == x and back.H.tobytes() == x.H.tobytes() and back.normalization == x.normalization
    assert repr(h).startswith("Homography([[") and "normalization='h33'" in repr(h)
    with pytest.raises(homog.DegenerateError):
        homog.Homography(np.ones((3, 3)))
    with pytest.raises(homog.NonFiniteError):
        homog.Homography(np.full((3, 3), np.nan))
    with pytest.raises(ValueError, match=r"H must have shape \(3, 3\)"):
        homog.Homography(np.eye(4))
    with pytest.raises(AttributeError):
        h.H = np.eye(3)  # type: ignore[misc]


def test_project_names_the_point_at_infinity() -> None:
    H = np.array([[1.0, 0, 0], [0, 1, 0], [1, 0, 1]])  # vanishing line x = -1
    with pytest.raises(homog.AtInfinityError, match="point 2 ") as info:
        homog.project(H, [[0, 0], [1, 1], [-1, 5], [2, 2]])
    assert isinstance(info.value, homog.HomogError)


# --- robust estimation --------------------------------------------------------------------


def test_estimate_homography_result(problem: Problem) -> None:
    r = homog.estimate_homography(problem.src, problem.dst, threshold=2.0)
    assert isinstance(r, homog.RobustResult)
    assert r.H.shape == (3, 3) and r.H.dtype == np.float64 and r.H[2, 2] == 1.0
    assert r.inliers.shape == (200,) and r.inliers.dtype == np.bool_
    assert r.num_inliers == int(r.inliers.sum())
    assert np.sum(r.inliers & problem.is_inlier) >= 0.95 * problem.is_inlier.sum()
    assert np.all(np.linalg.norm(apply(r.H, problem.src[r.inliers]) - problem.dst[r.inliers], axis=1) < 2.0)
    assert r.iterations >= 1 and r.sample_draws >= r.iterations and r.lo_runs >= 0
    assert r.score >= 0 and 0.2 < r.rms < 1.0
    assert r.stop_reason in ("converged", "max_iterations", "max_sample_draws")
    assert r.normalization == "h33"
    d = r.degeneracy
    assert isinstance(d, homog.Degeneracy) and d.off_line_inliers >= 2 and d.conditioning > 0 and d.spread > 0
    text = repr(r)
    assert text.startswith("RobustResult(num_inliers=") and "stop_reason=" in text and "H=[[" in text
    assert "Degeneracy(off_line_inliers=" in repr(d)


@pytest.mark.parametrize("method", ["ransac", "msac", "magsac", "lo-ransac", "lmeds"])
def test_every_method_finds_the_model(method: str, problem: Problem) -> None:
    r = homog.estimate_homography(problem.src, problem.dst, method=method)  # type: ignore[arg-type]
    err = np.linalg.norm(apply(r.H, problem.src[problem.is_inlier]) - apply(problem.H, problem.src[problem.is_inlier]), axis=1)
    assert err.mean() < 1.0, (method, err.mean())


def test_quality_enables_prosac(problem: Problem) -> None:
    quality = problem.is_inlier.astype(float) + np.linspace(0, 0.1, 200)
    r = homog.estimate_homography(problem.src, problem.dst, quality=quality)
    assert r.num_inliers >= 0.95 * problem.is_inlier.sum()


def test_prosac_stops_once_the_best_ranked_matches_prove_the_model() -> None:
    # 1000 matches, 30 % inliers; a ratio-test-like quality ranks most inliers first
    p = make_problem(n=1000, outliers=0.7, sigma=1.0, seed=5)
    rng = np.random.default_rng(1)
    quality = rng.uniform(0, 1, 1000) + 0.5 * p.is_inlier
    a = homog.estimate_homography(p.src, p.dst, quality=quality)
    b = homog.estimate_homography(p.src, p.dst)
    assert a.stop_reason == "converged"
    assert a.sample_draws * 10 < b.sample_draws, (a.sample_draws, b.sample_draws)
    assert abs(a.num_inliers - b.num_inliers) <= 5
    err = np.linalg.norm(apply(a.H, p.src[p.is_inlier]) - apply(p.H, p.src[p.is_inlier]), axis=1)
    assert err.mean() < 1.0
    # a ranking that puts every outlier first proves nothing early: the answer is still right
    # (at half outliers; at 70 % such a ranking keeps PROSAC among outliers past the budget)
    q = make_problem(n=1000, outliers=0.5, sigma=1.0, seed=5)
    c = homog.estimate_homography(q.src, q.dst, quality=(~q.is_inlier).astype(float))
    assert c.stop_reason == "converged"
    assert c.num_inliers >= 0.95 * q.is_inlier.sum()
    assert c.sample_draws > homog.estimate_homography(q.src, q.dst).sample_draws


def test_same_seed_same_result_and_other_seeds_differ(problem: Problem) -> None:
    kw = dict(method="ransac", threshold=2.0, refine=False)
    a = homog.estimate_homography(problem.src, problem.dst, seed=123, **kw)  # type: ignore[arg-type]
    b = homog.estimate_homography(problem.src, problem.dst, seed=123, **kw)  # type: ignore[arg-type]
    assert a == b and np.array_equal(a.H, b.H) and np.array_equal(a.inliers, b.inliers)
    others = [homog.estimate_homography(problem.src, problem.dst, seed=s, **kw) for s in range(1, 9)]  # type: ignore[arg-type]
    # a seed changes the sample sequence: over 8 seeds, the loop statistics cannot all agree
    assert len({(o.iterations, o.sample_draws, o.score) for o in others + [a]}) > 1
    # ... while the model found is the same within noise
    assert all(abs(o.num_inliers - a.num_inliers) <= 5 for o in others)


def test_defaults_equal_explicit_defaults(problem: Problem) -> None:
    explicit = {k: v for k, v in homog._homog._robust_option_defaults().items()}
    assert homog.estimate_homography(problem.src, problem.dst) == homog.estimate_homography(
        problem.src, problem.dst, **explicit  # type: ignore[arg-type]
    )


def test_find_homography_is_opencv_shaped(problem: Problem) -> None:
    H, mask = homog.find_homography(problem.src, problem.dst, "ransac", 3.0)
    assert H is not None and mask is not None
    assert H.shape == (3, 3) and H.dtype == np.float64
    assert mask.shape == (200, 1) and mask.dtype == np.uint8 and set(np.unique(mask)) <= {0, 1}
    # OpenCV's defaults: confidence 0.995, 2000 iterations
    r = homog.estimate_homography(problem.src, problem.dst, method="ransac", threshold=3.0, confidence=0.995, max_iterations=2000)
    assert np.array_equal(H, r.H) and np.array_equal(mask[:, 0].astype(bool), r.inliers)
    # OpenCV's (N, 1, 2) float32 layout
    H32, _ = homog.find_homography(problem.src.astype(np.float32).reshape(-1, 1, 2), problem.dst.astype(np.float32).reshape(-1, 1, 2))
    assert H32 is not None


def test_find_homography_returns_none_none_without_a_model() -> None:
    x = np.linspace(0, 500, 50)
    line = np.c_[x, 0.5 * x + 3]
    assert homog.find_homography(line, line + 1, "lo-ransac") == (None, None)  # Degenerate
    assert homog.find_homography(line, line + 1) == (None, None)  # method 0: degenerate too
    rng = np.random.default_rng(2)
    assert homog.find_homography(rng.uniform(0, 1000, (8, 2)), rng.uniform(0, 1000, (8, 2)), "lo-ransac") == (None, None)  # NoConsensus
    with pytest.raises(homog.NonFiniteError):  # bad input still raises
        homog.find_homography(np.full((10, 2), np.nan), np.zeros((10, 2)))
    with pytest.raises(ValueError, match="dst must have shape"):
        homog.find_homography(line, np.zeros((50, 3)))


def test_results_pickle_and_compare(problem: Problem) -> None:
    r = homog.estimate_homography(problem.src, problem.dst)
    for proto in range(2, pickle.HIGHEST_PROTOCOL + 1):
        back = pickle.loads(pickle.dumps(r, protocol=proto))
        assert back == r and back is not r
        assert np.array_equal(back.H, r.H) and np.array_equal(back.inliers, r.inliers)
        assert back.degeneracy == r.degeneracy and back.stop_reason == r.stop_reason
        assert back.score == r.score and back.rms == r.rms
    other = homog.estimate_homography(problem.src, problem.dst, threshold=1.0)
    assert other != r
    with pytest.raises(TypeError):
        hash(r)  # compares by value, so unhashable


def test_results_are_frozen(problem: Problem) -> None:
    r = homog.estimate_homography(problem.src, problem.dst)
    with pytest.raises(AttributeError):
        r.num_inliers = 3  # type: ignore[misc]
    r.H[0, 0] = 99.0  # a copy: the result does not change
    assert r.H[0, 0] != 99.0


def test_result_constructor_validates() -> None:
    d = homog.Degeneracy(4, 0.1, 10.0, 50.0)
    r = homog.RobustResult(np.eye(3), [True, False, True], 1, 1, 0.0, 0, 0.0, "converged", d, "h33")
    assert r.num_inliers == 2
    with pytest.raises(homog.InvalidOptionError, match="stop_reason"):
        homog.RobustResult(np.eye(3), [True], 1, 1, 0.0, 0, 0.0, "bored", d, "h33")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"H must have shape \(3, 3\)"):
        homog.RobustResult(np.eye(2), [True], 1, 1, 0.0, 0, 0.0, "converged", d, "h33")


# --- GIL ----------------------------------------------------------------------------------


def test_gil_is_released_during_estimation() -> None:
    """Another Python thread runs *while* the main thread is inside the Rust call.

    The switch interval is raised so that a call holding the GIL could never be interrupted:
    then the other thread would see ``inside`` set exactly 0 times, whatever the machine's load
    or the build's speed.
    """
    p = make_problem(n=500, outliers=0.5, seed=9)
    state = {"inside": False, "seen": 0}
    stop = threading.Event()

    def watch() -> None:
        while not stop.is_set():
            if state["inside"]:
                state["seen"] += 1
            time.sleep(0)  # hand the GIL back at once

    calls = {
        "estimate_homography": lambda kw: homog.estimate_homography(p.src, p.dst, **kw),
        "estimate_homography_batch": lambda kw: homog.estimate_homography_batch([(p.src, p.dst)] * 2, **kw),
        "find_homography": lambda kw: homog.find_homography(p.src, p.dst, **kw),
    }
    old = sys.getswitchinterval()
    sys.setswitchinterval(5.0)
    t = threading.Thread(target=watch)
    t.start()
    seen: dict[str, tuple[int, int]] = {}
    try:
        for name, call in calls.items():
            # a release build is fast: lengthen the call until the other thread has had time
            # to wake up (with the GIL held it never could, however long the call)
            for iterations in (1000, 4000, 16000, 64000):
                kw = dict(method="msac", min_iterations=iterations, max_iterations=iterations, refine=False)
                state["seen"] = 0
                state["inside"] = True
                call(kw)
                state["inside"] = False
                seen[name] = (iterations, state["seen"])
                if state["seen"] > 0:
                    break
    finally:
        stop.set()
        t.join()
        sys.setswitchinterval(old)
    print(f"GIL test: (iterations, loops of another thread during the call): {seen}")
    assert all(v > 0 for _, v in seen.values()), seen


def test_threads_give_the_same_results(problem: Problem) -> None:
    ref = homog.estimate_homography(problem.src, problem.dst, seed=5)
    out: list[homog.RobustResult] = []
    threads = [threading.Thread(target=lambda: out.append(homog.estimate_homography(problem.src, problem.dst, seed=5))) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(out) == 4 and all(o == ref for o in out)

"""The bad-input matrix through ``homog.*``: one row per (entry point, bad input).

Each row asserts the exception class and that the message names the problem. The classes
follow docs/errors.md: everything homog-core reports is its ``homog.HomogError`` subclass; a
wrong dtype (strings, complex, object, ``None`` where an array is needed) is a ``TypeError`` and
a wrong shape (including 0-d arrays) a plain ``ValueError``, as numpy and Python do it.
Valid-but-odd inputs (float32, non-contiguous arrays, coordinates at 1e7 and 1e-7, an H with
h33 ≈ 0) must give the right answer.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path
from typing import Any, Callable

import numpy as np
import pytest

import homog
import homog.robot

H_TRUE = np.array([[1.1, 0.05, 12.0], [-0.03, 0.95, 7.0], [2e-4, 1e-4, 1.0]])
SRC = np.array(
    [[10, 20], [600, 30], [620, 450], [15, 470], [300, 200], [120, 330], [480, 140], [250, 400]], float
)


def apply(H: np.ndarray, pts: np.ndarray) -> np.ndarray:
    q = np.c_[pts, np.ones(len(pts))] @ H.T
    return q[:, :2] / q[:, 2:]


DST = apply(H_TRUE, SRC)

# Every correspondence entry point as (name, minimum N, solve(src, dst) -> H).
SOLVERS: list[tuple[str, Callable[[Any, Any], Any]]] = [
    ("homography_4pt", lambda s, d: homog.homography_4pt(s, d)),
    ("homography_gauss_jordan", lambda s, d: homog.normalize(homog.homography_gauss_jordan(s, d)[0])),
    ("homography_dlt", lambda s, d: homog.homography_dlt(s, d)),
    ("refine_homography", lambda s, d: homog.refine_homography(s, d, H_TRUE).H),
    ("estimate_homography", lambda s, d: homog.estimate_homography(s, d, seed=1).H),
    ("estimate_homography_batch", lambda s, d: homog.estimate_homography_batch([(s, d)], seed=1)[0].H),
    ("find_homography(0)", lambda s, d: homog.find_homography(s, d)[0]),
]
EXACT = {"homography_4pt", "homography_gauss_jordan"}


def take(name: str, a: np.ndarray) -> np.ndarray:
    return a[:4] if name in EXACT else a


def solver_rows() -> list[tuple[str, str, Callable[[Any, Any], Any], Any, Any, type[BaseException], str]]:
    """(solver, what, solve, src, dst, exception, regex)."""
    rows = []
    for name, solve in SOLVERS:
        s, d = take(name, SRC), take(name, DST)
        n = len(s)
        nan_s = s.copy()
        nan_s[2, 1] = np.nan
        inf_d = d.copy()
        inf_d[3, 0] = np.inf
        ninf_d = d.copy()
        ninf_d[1, 1] = -np.inf
        dup_s, dup_d = s[:4].copy(), d[:4].copy()
        dup_s[3], dup_d[3] = dup_s[1], dup_d[1]
        line = np.c_[np.arange(n) * 3.0 + 1, np.arange(n) * 2.0 - 5]
        big = s.copy()
        big[1, 0] = 1e300
        rows += [
            (name, "empty", solve, np.zeros((0, 2)), np.zeros((0, 2)), homog.TooFewPointsError, "got 0"),
            (name, "3 points", solve, s[:3], d[:3], homog.TooFewPointsError, "got 3"),
            (name, "4 with a duplicate", solve, dup_s, dup_d, homog.TooFewPointsError, "duplicates"),
            (name, "N1 != N2", solve, s, d[: n - 1], homog.LengthMismatchError, "dst"),
            (name, "NaN in src", solve, nan_s, d, homog.NonFiniteError, "src at index 2"),
            (name, "inf in dst", solve, s, inf_d, homog.NonFiniteError, "dst at index 3"),
            (name, "-inf in dst", solve, s, ninf_d, homog.NonFiniteError, "dst at index 1"),
            (name, "all collinear", solve, line, d, homog.DegenerateError, "collinear"),
            (name, "all identical", solve, np.full((n, 2), 5.0), np.full((n, 2), 5.0), homog.TooFewPointsError,
             "got 1 distinct"),
            (name, "1e300", solve, big, d, homog.InvalidInputError, "src.*index 1 is too large"),
        ]
        if n > 4:
            rows.append(
                (name, "duplicated points", solve, s[np.arange(n) % 3], d[np.arange(n) % 3],
                 homog.TooFewPointsError, "duplicates")
            )
    return rows


@pytest.mark.parametrize(
    "name, what, solve, src, dst, exc, regex",
    solver_rows(),
    ids=[f"{r[0]}: {r[1]}" for r in solver_rows()],
)
def test_solver_rows(name: str, what: str, solve: Callable[[Any, Any], Any], src: Any, dst: Any,
                     exc: type[BaseException], regex: str) -> None:
    if name.startswith("find_homography") and exc is homog.DegenerateError:
        # OpenCV's contract: valid input without a model is (None, None); bad values raise
        assert solve(src, dst) is None
        return
    with pytest.raises(exc, match=regex):
        solve(src, dst)


@pytest.mark.parametrize("name, solve", SOLVERS, ids=[n for n, _ in SOLVERS])
@pytest.mark.parametrize("scale, offset", [(1.0, 1e7), (1e-7, 0.0), (1e7, 0.0)], ids=["1e7 offset", "1e-7 scale", "1e7 scale"])
def test_extreme_but_valid_scales_solve(name: str, solve: Callable[[Any, Any], Any], scale: float, offset: float) -> None:
    s = take(name, SRC)
    A = np.array([[scale, 0, offset], [0, scale, offset], [0, 0, 1]])
    T = A @ H_TRUE
    d = apply(T, s)
    if name == "refine_homography":
        H = homog.refine_homography(s, d, T).H
    elif name.startswith("estimate_homography"):
        kw = dict(threshold=3.0 * scale, seed=1)
        H = (homog.estimate_homography(s, d, **kw) if name == "estimate_homography"
             else homog.estimate_homography_batch([(s, d)], **kw)[0]).H
    elif name.startswith("find_homography"):
        H = homog.find_homography(s, d, ransacReprojThreshold=3.0 * scale)[0]
    else:
        H = solve(s, d)
    err = np.abs(apply(H, s) - d).max() / (scale * 640)
    assert err < 1e-8, err


# --- array conversion: dtype, shape, layout ---------------------------------------------------

def test_conversion_rows() -> None:
    good = SRC
    # a wrong dtype is a TypeError naming the argument
    for bad in (np.array([["a", "b"]] * 8), [["1", "2"]] * 8, np.zeros((8, 2), complex), np.zeros((8, 2), object)):
        with pytest.raises(TypeError, match="src must hold real numbers"):
            homog.estimate_homography(bad, DST)
    with pytest.raises(TypeError):
        homog.estimate_homography(None, DST)  # type: ignore[arg-type]
    with pytest.raises(TypeError):
        homog.project(None, good)  # type: ignore[arg-type]
    # a wrong shape, including a 0-d array, is a ValueError naming the argument and the shape
    for bad, shape in ((np.float64(3.0), r"\(\)"), (np.array(3.0), r"\(\)"), (np.zeros((8, 3)), r"\(8, 3\)"), (np.zeros(16), r"\(16,\)")):
        with pytest.raises(ValueError, match=f"dst must have shape .*got {shape}") as info:
            homog.homography_dlt(good, bad)
        assert not isinstance(info.value, homog.HomogError)
    with pytest.raises(ValueError, match=r"H must have shape \(3, 3\), got \(\)"):
        homog.invert(np.array(1.0))
    # valid layouts give the same answer: float32, non-contiguous, Fortran order, (N, 1, 2), int
    ref = homog.homography_dlt(SRC, DST)
    wide = np.zeros((8, 4))
    wide[:, ::2] = SRC
    variants = {
        "float32": (SRC.astype(np.float32), DST.astype(np.float32), 1e-3),
        "non-contiguous": (wide[:, ::2], DST, 1e-12),
        "fortran": (np.asfortranarray(SRC), np.asfortranarray(DST), 1e-12),
        "(N, 1, 2)": (SRC.reshape(-1, 1, 2), DST.reshape(-1, 1, 2), 1e-12),
        "reversed view": (SRC[::-1][::-1], DST, 1e-12),
    }
    for what, (s, d, tol) in variants.items():
        H = homog.homography_dlt(s, d)
        assert np.abs(apply(H, SRC) - apply(ref, SRC)).max() < tol * 640, what
    # NaN in float32 input is still found
    s32 = SRC.astype(np.float32)
    s32[4, 0] = np.nan
    with pytest.raises(homog.NonFiniteError, match="src at index 4"):
        homog.estimate_homography(s32, DST)


def test_option_rows() -> None:
    est = lambda **kw: homog.estimate_homography(SRC, DST, **kw)  # noqa: E731
    for t in (0.0, -1.0, float("nan"), float("inf")):
        with pytest.raises(homog.InvalidOptionError, match="threshold"):
            est(threshold=t)
    for c in (0.0, 1.0, 1.5, -0.1, float("nan")):
        with pytest.raises(homog.InvalidOptionError, match=r"confidence.*\(0, 1\)"):
            est(confidence=c)
    with pytest.raises(homog.InvalidOptionError, match="max_iterations"):
        est(max_iterations=0)
    with pytest.raises((OverflowError, TypeError, ValueError)):
        est(max_iterations=-1)
    with pytest.raises(homog.InvalidOptionError, match="method"):
        est(method="ransca")
    with pytest.raises(homog.LengthMismatchError, match="quality"):
        est(quality=[1.0, 2.0])
    with pytest.raises(homog.NonFiniteError, match="quality at index 2"):
        est(quality=[1, 2, np.nan, 4, 5, 6, 7, 8])
    with pytest.raises(homog.InvalidOptionError, match="tolerance"):
        homog.refine_homography(SRC, DST, H_TRUE, tolerance=float("nan"))
    with pytest.raises(homog.InvalidOptionError, match="loss"):
        homog.refine_homography(SRC, DST, H_TRUE, loss="huber", loss_scale=-1.0)
    with pytest.raises(homog.InvalidOptionError, match="max_iterations"):
        homog.refine_homography(SRC, DST, H_TRUE, max_iterations=0)
    with pytest.raises(homog.InvalidOptionError, match="weights.*positive"):
        homog.homography_dlt(SRC, DST, np.zeros(8))
    with pytest.raises(homog.NonFiniteError, match="weights at index 1"):
        homog.homography_dlt(SRC, DST, [1, np.nan, 1, 1, 1, 1, 1, 1])
    with pytest.raises(homog.TooFewPointsError):
        homog.estimate_homography_batch([(SRC[:3], DST[:3])])
    results = homog.estimate_homography_batch([(SRC, DST), (SRC[:3], DST[:3])], errors="return")
    assert isinstance(results[1], homog.TooFewPointsError)


def test_homography_rows() -> None:
    # h33 ≈ 0 is valid: finite results, a point on the vanishing line is AtInfinityError
    H0 = np.array([[1, 0.2, 3], [0.1, 1, 2], [0.001, 0.002, 1e-20]])
    out = homog.project(H0, [[10, 20], [-5, 7]])
    assert np.isfinite(out).all()
    inv = homog.invert(H0)
    assert np.isfinite(inv).all()
    assert np.allclose(homog.project(inv, out), [[10, 20], [-5, 7]])
    assert np.isfinite(homog.compose(H0, H0)).all()
    assert homog.Homography(H0).normalization == "unit"
    Hz = H0.copy()
    Hz[2, 2] = 0.0
    with pytest.raises(homog.AtInfinityError, match="point 1"):
        homog.project(Hz, [[1, 1], [0, 0]])
    # H at any scale (even 1e300) is the same map
    assert np.allclose(homog.normalize(np.eye(3) * 1e300), np.eye(3))
    assert np.isfinite(homog.compose(np.diag([1e200, 1e200, 1e100]), np.diag([1e200, 1e200, 1e100]))).all()
    for bad, cls, regex in (
        (np.full((3, 3), np.nan), homog.NonFiniteError, "H at index 0"),
        (np.zeros((3, 3)), homog.DegenerateError, "zero"),
        (np.ones((3, 3)), homog.DegenerateError, "singular"),
    ):
        for f in (homog.invert, lambda h: homog.project(h, [[0, 0]]), homog.Homography):
            with pytest.raises(cls, match=regex):
                f(bad)
    with pytest.raises(homog.NonFiniteError, match="points at index 1"):
        homog.project(H_TRUE, [[0, 0], [np.nan, 1]])
    with pytest.raises(homog.InvalidInputError, match="index 0 is too large"):
        homog.project(H_TRUE, [[1e300, 1e300]])
    assert homog.project(H_TRUE, np.zeros((0, 2))).shape == (0, 2)


# --- pitch -----------------------------------------------------------------------------------

PITCH_H = np.array([[12.0, 3.0, 20.0], [0.5, -4.0, 500.0], [0.0, 0.004, 1.0]])
NAMES = ["centre_mark", "halfway_top", "right_penalty_area_top_corner",
         "right_penalty_area_bottom_corner", "right_penalty_mark"]


def clicks() -> np.ndarray:
    lm = homog.Pitch().landmarks
    return apply(PITCH_H, np.array([lm[n] for n in NAMES]))


def test_pitch_rows() -> None:
    c = clicks()
    with pytest.raises(homog.UnknownNameError, match="did you mean `centre_mark`"):
        homog.calibrate_pitch(c, landmarks=["centre_mrak", *NAMES[1:]])
    with pytest.raises(homog.UnknownNameError, match="wembly"):
        homog.Pitch.preset("wembly")
    for length in (float("nan"), 0.0, -105.0, 1e300):
        with pytest.raises(homog.InvalidInputError, match="pitch"):
            homog.Pitch(length, 68.0)
    with pytest.raises(homog.TooFewPointsError, match="got 3"):
        homog.calibrate_pitch(c[:3], landmarks=NAMES[:3])
    with pytest.raises(homog.LengthMismatchError):
        homog.calibrate_pitch(c, landmarks=NAMES[:4])
    nan = c.copy()
    nan[2, 0] = np.nan
    with pytest.raises(homog.NonFiniteError, match="index 2"):
        homog.calibrate_pitch(nan, landmarks=NAMES)
    big = c.copy()
    big[0, 1] = 1e300
    with pytest.raises(homog.InvalidInputError, match="index 0 is too large"):
        homog.calibrate_pitch(big, landmarks=NAMES)
    touchline = np.array([[x, 0.0] for x in (0, 20, 50, 90, 105)])
    with pytest.raises(homog.DegenerateError, match="line"):
        homog.calibrate_pitch(apply(PITCH_H, touchline), pitch_points=touchline)
    for sigma in (0.0, -1.0, float("nan")):
        with pytest.raises(homog.InvalidOptionError, match="sigma_px"):
            homog.calibrate_pitch(c, landmarks=NAMES, sigma_px=sigma)
    cal = homog.calibrate_pitch(c, landmarks=NAMES)
    att, d = apply(PITCH_H, np.array([[90.0, 30.0], [88.0, 40.0]]))
    with pytest.raises(homog.UnknownNameError, match="rigth"):
        cal.offside(att, [d], attacking="rigth")  # type: ignore[arg-type]
    with pytest.raises(homog.InvalidInputError, match="defender"):
        cal.offside(att, np.zeros((0, 2)))
    with pytest.raises(homog.InvalidInputError, match="non-finite"):
        cal.offside([np.nan, 1.0], [d])
    with pytest.raises(homog.InvalidInputError, match="non-finite"):
        cal.distance(att, [np.inf, 0.0])
    with pytest.raises(homog.InvalidInputError, match="non-finite"):
        cal.position([np.nan, np.nan])
    with pytest.raises(TypeError):
        cal.distance(att, "here")  # type: ignore[arg-type]


# --- robot, warp and drawing -----------------------------------------------------------------

def disc(dtype: Any = np.uint8, scale: int = 1) -> np.ndarray:
    y, x = np.mgrid[0:120, 0:160]
    inside = (x - 80.3) ** 2 + (y - 60.7) ** 2 < 900
    return (np.where(inside, 220, 40) * scale).astype(dtype)


def test_robot_and_picture_rows(tmp_path: Path) -> None:
    ref = homog.robot.detect(disc())
    # 16-bit grey and RGBA arrays of the same image are accepted and find the same robot
    for img in (disc(np.uint16, 257), np.dstack([disc()] * 3 + [np.full((120, 160), 255, np.uint8)])):
        e = homog.robot.detect(img)
        assert np.hypot(*np.subtract(e.center, ref.center)) < 0.05
    with pytest.raises(homog.InvalidInputError, match="empty"):
        homog.robot.detect(np.zeros((0, 0), np.uint8))
    with pytest.raises(homog.NotDetectedError):
        homog.robot.detect(np.zeros((1, 1), np.uint8))
    with pytest.raises((TypeError, ValueError)):
        homog.robot.detect(disc(np.float64))
    with pytest.raises((TypeError, ValueError)):
        homog.robot.detect(np.zeros((4, 4, 2), np.uint8))
    with pytest.raises(homog.ImageError, match="missing.png"):
        homog.robot.detect(tmp_path / "missing.png")
    (tmp_path / "trunc.png").write_bytes(b"\x89PNG\r\n\x1a\n\x00\x00")
    with pytest.raises(homog.ImageError, match="trunc.png"):
        homog.robot.detect(tmp_path / "trunc.png")
    if hasattr(os, "mkfifo"):
        os.mkfifo(tmp_path / "fifo")
        with pytest.raises(homog.ImageError, match="not a regular file"):
            homog.robot.detect(tmp_path / "fifo")
    with pytest.raises(homog.ImageError, match="directory"):
        homog.robot.detect(tmp_path)
    ell = [(123.18, 264.65, 65.67, 42.78, 167.80), (511.08, 340.59, 72.61, 51.71, 15.40)]
    conics = [homog.robot.Ellipse((u, v), (a, b), np.radians(t)) for u, v, a, b, t in ell]
    kw = dict(radius_mm=150.0, focal_px=800.0, principal_point=(320.0, 240.0))
    homog.robot.calibrate(ellipses=conics, **kw)  # type: ignore[arg-type]
    with pytest.raises(homog.TooFewPointsError, match="got 1"):
        homog.robot.calibrate(ellipses=conics[:1], **kw)  # type: ignore[arg-type]
    for bad in (dict(radius_mm=float("nan")), dict(focal_px=0.0), dict(focal_px=float("nan"))):
        with pytest.raises(homog.InvalidInputError):
            homog.robot.calibrate(ellipses=conics, **{**kw, **bad})  # type: ignore[arg-type]
    with pytest.raises(homog.HomogError):
        homog.robot.Ellipse((1.0, 1.0), (float("nan"), 1.0), 0.0)
    with pytest.raises(homog.NonFiniteError):
        homog.robot.fit_ellipse([[0, 0], [1, 0], [0, 1], [np.nan, 1], [2, 2], [3, 1]])
    with pytest.raises(homog.TooFewPointsError, match="got 3"):
        homog.robot.VirtualMap([[0, 0], [900, 0], [0, 900]], [[92, 247], [538, 328], [237, 51]])
    # pictures
    with pytest.raises(homog.InvalidInputError, match="frame size"):
        homog.render_broadcast_frame(PITCH_H, 0, 720)
    with pytest.raises(homog.NonFiniteError):
        homog.render_broadcast_frame(np.full((3, 3), np.nan), 64, 48)
    cal = homog.calibrate_pitch(clicks(), landmarks=NAMES)
    with pytest.raises(homog.InvalidInputError):
        cal.birds_eye(None, scale_px_per_m=0.0)
    with pytest.raises(homog.InvalidInputError):
        cal.birds_eye(None, scale_px_per_m=float("nan"))
    with pytest.raises((homog.InvalidInputError, ValueError)):
        cal.draw_offside(np.zeros((0, 0, 3), np.uint8))
    with pytest.raises((TypeError, ValueError)):
        cal.draw_offside(np.zeros((48, 64, 3), np.float32))


# --- a panic inside the extension ------------------------------------------------------------

def test_force_panic_without_the_variable_raises_a_homog_error(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("HOMOG_TEST_FORCE_PANIC", raising=False)
    with pytest.raises(homog.InvalidOptionError, match="HOMOG_TEST_FORCE_PANIC"):
        homog._homog._force_panic_for_tests()


def test_a_panic_is_an_exception_and_the_interpreter_lives_on(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("HOMOG_TEST_FORCE_PANIC", "1")
    with pytest.raises(BaseException) as info:
        homog._homog._force_panic_for_tests()
    # pyo3's PanicException: a BaseException, deliberately not a HomogError (a bug, not bad input)
    assert type(info.value).__name__ == "PanicException"
    assert not isinstance(info.value, Exception)
    assert "forced panic" in str(info.value)
    # the module still works after it
    assert np.allclose(homog.project(np.eye(3), [[1.0, 2.0]]), [[1.0, 2.0]])


def test_an_uncaught_panic_ends_the_process_with_a_traceback_not_an_abort() -> None:
    code = "import homog; homog._homog._force_panic_for_tests()"
    env = dict(os.environ, HOMOG_TEST_FORCE_PANIC="1")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=60)
    assert run.returncode == 1, (run.returncode, run.stderr)  # a Python exception, not SIGABRT
    assert "PanicException" in run.stderr and "Traceback" in run.stderr

"""Every error path: the class, the argument it names, and the hierarchy."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import homog
from conftest import Problem, make_problem

SUBCLASSES = [
    homog.DegenerateError,
    homog.NoConsensusError,
    homog.TooFewPointsError,
    homog.LengthMismatchError,
    homog.NonFiniteError,
    homog.AtInfinityError,
    homog.InvalidOptionError,
    homog.NumericalError,
]


def test_hierarchy() -> None:
    assert issubclass(homog.HomogError, ValueError)
    for cls in SUBCLASSES:
        assert issubclass(cls, homog.HomogError) and cls.__module__ == "homog"
        assert getattr(homog, cls.__name__) is cls and cls.__doc__


def test_exceptions_pickle() -> None:
    with pytest.raises(homog.NonFiniteError) as info:
        homog.homography_dlt([[0, 0], [1, 0], [np.nan, 1], [0, 1]], [[0, 0], [1, 0], [1, 1], [0, 1]])
    back = pickle.loads(pickle.dumps(info.value))
    assert type(back) is homog.NonFiniteError and str(back) == str(info.value)


# --- shapes and dtypes: ValueError / TypeError naming the argument, before any work ----------


@pytest.mark.parametrize(
    "bad, shape",
    [
        (np.zeros((5, 3)), "(5, 3)"),
        (np.zeros(10), "(10,)"),
        (np.zeros((5, 2, 1)), "(5, 2, 1)"),
        (np.zeros((5, 1, 3)), "(5, 1, 3)"),
        (np.float64(3.0), "()"),
        ([], "(0,)"),
    ],
)
def test_wrong_shape_names_the_argument(bad: object, shape: str) -> None:
    good = np.zeros((5, 2))
    msg = rf"src must have shape \(N, 2\) or \(N, 1, 2\), got {shape.replace('(', '[(]').replace(')', '[)]')}"
    with pytest.raises(ValueError, match=msg) as info:
        homog.estimate_homography(bad, good)
    assert not isinstance(info.value, homog.HomogError)
    with pytest.raises(ValueError, match="dst must have shape"):
        homog.homography_dlt(good, bad)


def test_exact_shape_message() -> None:
    with pytest.raises(ValueError) as info:
        homog.estimate_homography(np.zeros((5, 3)), np.zeros((5, 2)))
    assert str(info.value) == "src must have shape (N, 2) or (N, 1, 2), got (5, 3)"


@pytest.mark.parametrize(
    "bad, dtype",
    [
        (np.zeros((5, 2), complex), "complex128"),
        (np.zeros((5, 2), object), "object"),
        (np.array([["a", "b"]] * 5), "<U1"),
        ([["1", "2"]] * 5, "<U1"),
        (np.zeros((5, 2), bool), "bool"),
        ([[1 + 2j, 0]] * 5, "complex128"),
    ],
)
def test_wrong_dtype_is_a_type_error_naming_the_argument(bad: object, dtype: str) -> None:
    with pytest.raises(TypeError, match=f"dst must hold real numbers .*got dtype {dtype}"):
        homog.estimate_homography(np.zeros((5, 2)), bad)
    with pytest.raises(TypeError, match="src must hold real numbers"):
        homog.homography_4pt(bad, np.zeros((4, 2)))


def test_ragged_lists_are_a_value_error() -> None:
    with pytest.raises(ValueError, match="src could not be converted to an array"):
        homog.estimate_homography([[0, 0], [1]], [[0, 0], [1, 1]])


def test_matrix_arguments_are_checked() -> None:
    with pytest.raises(ValueError, match=r"H must have shape \(3, 3\), got \(2, 2\)"):
        homog.project(np.eye(2), [[0, 0]])
    with pytest.raises(TypeError, match="H must hold real numbers"):
        homog.invert(np.eye(3, dtype=complex))
    with pytest.raises(ValueError, match=r"B must have shape \(3, 3\)"):
        homog.compose(np.eye(3), np.eye(4))
    with pytest.raises(ValueError, match=r"weights must have shape \(N,\), got \(4, 1\)"):
        homog.homography_dlt(np.eye(4, 2), np.eye(4, 2), np.ones((4, 1)))
    with pytest.raises(ValueError, match=r"quality must have shape \(N,\)"):
        homog.estimate_homography(np.zeros((5, 2)), np.zeros((5, 2)), quality=np.ones((5, 2)))


def test_singular_and_non_finite_matrices() -> None:
    with pytest.raises(homog.DegenerateError, match="singular"):
        homog.invert(np.ones((3, 3)))
    with pytest.raises(homog.DegenerateError):
        homog.project(np.zeros((3, 3)), [[0, 0]])
    H = np.eye(3)
    H[1, 2] = np.inf
    with pytest.raises(homog.NonFiniteError, match="H at index 5"):
        homog.project(H, [[0, 0]])


# --- homog-core errors: always their subclass -----------------------------------------------


def test_nan_is_non_finite_error_naming_input_and_index(problem: Problem) -> None:
    dst = problem.dst.copy()
    dst[7, 1] = np.nan
    for call in (
        lambda: homog.estimate_homography(problem.src, dst),
        lambda: homog.find_homography(problem.src, dst),
        lambda: homog.homography_dlt(problem.src, dst),
        lambda: homog.refine_homography(problem.src, dst, problem.H),
        lambda: homog.homography_4pt(problem.src[4:8], dst[4:8]),
    ):
        with pytest.raises(homog.NonFiniteError, match="dst at index"):
            call()
    src = problem.src.copy()
    src[3, 0] = np.inf
    with pytest.raises(homog.NonFiniteError, match="src at index 3"):
        homog.estimate_homography(src, problem.dst)
    with pytest.raises(homog.NonFiniteError, match="weights"):
        homog.homography_dlt(problem.src, problem.dst, np.r_[np.nan, np.ones(199)])
    with pytest.raises(homog.NonFiniteError, match="quality"):
        homog.estimate_homography(problem.src, problem.dst, quality=np.r_[np.ones(199), np.inf])
    with pytest.raises(homog.NonFiniteError):
        homog.project(np.eye(3), [[0, 0], [np.nan, 1]])


def test_three_points_is_too_few_points_error() -> None:
    three = np.array([[0, 0], [1, 0], [0, 1]], float)
    for call in (
        homog.estimate_homography,
        homog.homography_4pt,
        homog.homography_gauss_jordan,
        homog.homography_dlt,
        homog.find_homography,
    ):
        with pytest.raises(homog.TooFewPointsError, match="need at least 4, got 3"):
            call(three, three)  # type: ignore[operator]
    with pytest.raises(homog.TooFewPointsError):
        homog.refine_homography(three, three, np.eye(3))
    with pytest.raises(homog.TooFewPointsError):
        homog.estimate_homography(np.zeros((0, 2)), np.zeros((0, 2)))


def test_mismatch_is_length_mismatch_error(problem: Problem) -> None:
    for call in (
        lambda: homog.estimate_homography(problem.src, problem.dst[:-1]),
        lambda: homog.find_homography(problem.src, problem.dst[:-1]),
        lambda: homog.homography_dlt(problem.src, problem.dst[:-1]),
        lambda: homog.homography_4pt(problem.src[:4], problem.dst[:5]),
        lambda: homog.refine_homography(problem.src, problem.dst[:-1], problem.H),
    ):
        with pytest.raises(homog.LengthMismatchError, match="dst has 199 entries, expected 200|dst has 5 entries, expected 4"):
            call()
    with pytest.raises(homog.LengthMismatchError, match="weights"):
        homog.homography_dlt(problem.src, problem.dst, np.ones(10))
    with pytest.raises(homog.LengthMismatchError, match="quality"):
        homog.estimate_homography(problem.src, problem.dst, quality=np.ones(10))


def test_200_collinear_points_is_degenerate_error() -> None:
    x = np.linspace(0, 1000, 200)
    line = np.c_[x, 0.3 * x + 20]
    other = np.random.default_rng(0).uniform(0, 1000, (200, 2))
    for src, dst in [(line, other), (other, line), (line, line * 2)]:
        with pytest.raises(homog.DegenerateError, match="collinear"):
            homog.estimate_homography(src, dst)
    with pytest.raises(homog.DegenerateError):
        homog.homography_dlt(line, other)
    with pytest.raises(homog.DegenerateError, match="collinear"):
        homog.homography_4pt([[0, 0], [1, 1], [2, 2], [0, 1]], [[0, 0], [1, 0], [1, 1], [0, 1]])


def test_coincident_points_are_degenerate() -> None:
    with pytest.raises(homog.DegenerateError):
        homog.estimate_homography(np.ones((20, 2)), np.random.default_rng(1).uniform(0, 9, (20, 2)))


@pytest.mark.parametrize("seed", range(3))
def test_small_random_sets_have_no_model(seed: int) -> None:
    rng = np.random.default_rng(seed)
    with pytest.raises((homog.NoConsensusError, homog.DegenerateError)):
        homog.estimate_homography(rng.uniform(0, 1000, (12, 2)), rng.uniform(0, 1000, (12, 2)))


@pytest.mark.parametrize("seed", range(5))
def test_pure_random_points_have_no_model(seed: int) -> None:
    # the core's chance-aware minimum consensus: 10000 hypotheses always find some 5-inlier
    # model on 100 random points, which is no consensus
    rng = np.random.default_rng(seed)
    with pytest.raises((homog.NoConsensusError, homog.DegenerateError)):
        homog.estimate_homography(rng.uniform(0, 1000, (100, 2)), rng.uniform(0, 1000, (100, 2)))


@pytest.mark.parametrize(
    "options, name",
    [
        (dict(method="prosac"), "method"),
        (dict(threshold=0.0), "threshold"),
        (dict(threshold=float("nan")), "threshold"),
        (dict(confidence=1.0), "confidence"),
        (dict(max_iterations=0), "max_iterations"),
        (dict(min_iterations=20, max_iterations=10), "min_iterations"),
    ],
)
def test_invalid_options(options: dict[str, object], name: str) -> None:
    p = make_problem(n=20)
    for call in (homog.estimate_homography, homog.find_homography):
        with pytest.raises(homog.InvalidOptionError, match=f"`{name}`"):
            call(p.src, p.dst, **options)  # type: ignore[operator]
    with pytest.raises(homog.InvalidOptionError, match=f"`{name}`"):
        homog.estimate_homography_batch([], **options)  # type: ignore[arg-type]


def test_unknown_keyword_and_negative_count_are_python_errors(problem: Problem) -> None:
    with pytest.raises(TypeError, match="thresh"):
        homog.estimate_homography(problem.src, problem.dst, thresh=2.0)  # type: ignore[call-arg]
    with pytest.raises(TypeError):
        homog.estimate_homography(problem.src, problem.dst, 2.0)  # type: ignore[misc]
    with pytest.raises(OverflowError):
        homog.estimate_homography(problem.src, problem.dst, max_iterations=-1)

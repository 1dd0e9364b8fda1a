"""estimate_homography_batch: bit-identical to the loop, errors with the pair index."""

from __future__ import annotations

import numpy as np
import pytest

import homog
from conftest import make_problem

PAIRS = [make_problem(n=60 + 20 * k, outliers=0.1 * (k % 5), seed=k) for k in range(24)]


@pytest.mark.parametrize(
    "options",
    [{}, {"method": "magsac", "threshold": 2.0, "seed": 9}, {"method": "ransac", "refine": False, "max_iterations": 500}],
)
def test_batch_equals_loop_bit_for_bit(options: dict[str, object]) -> None:
    pairs = [(p.src, p.dst) for p in PAIRS]
    batch = homog.estimate_homography_batch(pairs, **options)  # type: ignore[arg-type]
    loop = [homog.estimate_homography(s, d, **options) for s, d in pairs]  # type: ignore[arg-type]
    assert len(batch) == len(loop) == 24
    for b, r in zip(batch, loop):
        assert b == r  # every field, floats compared exactly
        assert np.array_equal(b.H, r.H) and b.H.tobytes() == r.H.tobytes()


def test_batch_is_deterministic_across_runs() -> None:
    pairs = [(p.src, p.dst) for p in PAIRS]
    assert homog.estimate_homography_batch(pairs, seed=1) == homog.estimate_homography_batch(pairs, seed=1)


def test_batch_accepts_quality_triples_lists_and_iterables() -> None:
    p = PAIRS[3]
    q = np.linspace(1, 0, len(p.src))
    [r] = homog.estimate_homography_batch([(p.src, p.dst, q)])
    assert r == homog.estimate_homography(p.src, p.dst, quality=q)
    [r2] = homog.estimate_homography_batch([[p.src.tolist(), p.dst.tolist(), None]])
    assert r2 == homog.estimate_homography(p.src, p.dst)
    gen = ((x.src, x.dst) for x in PAIRS[:3])
    assert len(homog.estimate_homography_batch(gen)) == 3
    assert homog.estimate_homography_batch([]) == []


def test_batch_raises_the_first_failing_pair_with_its_index() -> None:
    pairs = [(p.src, p.dst) for p in PAIRS[:6]]
    bad_dst = PAIRS[4].dst.copy()
    bad_dst[2] = np.nan
    pairs[4] = (PAIRS[4].src, bad_dst)
    x = np.linspace(0, 100, 30)
    pairs[5] = (np.c_[x, x], np.c_[x, 2 * x])  # also fails, later
    with pytest.raises(homog.NonFiniteError, match=r"^pairs\[4\]: non-finite value .* in dst at index 2") as info:
        homog.estimate_homography_batch(pairs)
    assert info.value.pair_index == 4  # type: ignore[attr-defined]
    assert isinstance(info.value.__cause__, homog.NonFiniteError)
    with pytest.raises(homog.DegenerateError, match=r"^pairs\[4\]: .*collinear"):
        homog.estimate_homography_batch(pairs[:4] + pairs[5:])
    with pytest.raises(homog.LengthMismatchError, match=r"^pairs\[0\]: "):
        homog.estimate_homography_batch([(PAIRS[0].src, PAIRS[0].dst[:-2])])
    with pytest.raises(homog.TooFewPointsError, match=r"^pairs\[1\]: "):
        homog.estimate_homography_batch([pairs[0], (PAIRS[0].src[:3], PAIRS[0].dst[:3])])


def test_batch_shape_and_structure_errors_name_the_pair() -> None:
    good = (PAIRS[0].src, PAIRS[0].dst)
    with pytest.raises(ValueError, match=r"^pairs\[1\]: dst must have shape \(N, 2\) or \(N, 1, 2\), got \(60, 3\)"):
        homog.estimate_homography_batch([good, (PAIRS[0].src, np.zeros((60, 3)))])
    with pytest.raises(TypeError, match=r"^pairs\[2\]: src must hold real numbers"):
        homog.estimate_homography_batch([good, good, (np.zeros((60, 2), complex), PAIRS[0].dst)])
    for item in [(PAIRS[0].src,), PAIRS[0].src[0, 0], "ab"]:
        with pytest.raises(TypeError, match=r"^pairs\[1\]: each item must be a \(src, dst\)"):
            homog.estimate_homography_batch([good, item])  # type: ignore[list-item]
    with pytest.raises(TypeError):
        homog.estimate_homography_batch(5)  # type: ignore[arg-type]


def test_errors_return_keeps_the_other_results() -> None:
    x = np.linspace(0, 100, 30)
    nan_dst = PAIRS[2].dst.copy()
    nan_dst[5] = np.nan
    pairs: list[object] = [(p.src, p.dst) for p in PAIRS] * 2  # 48: two chunks of the pool
    pairs[2] = (PAIRS[2].src, nan_dst)  # NonFiniteError
    pairs[7] = (np.c_[x, x], np.c_[x, 2 * x])  # DegenerateError
    pairs[33] = (PAIRS[0].src, np.zeros((60, 3)))  # a shape error (ValueError), in a later chunk
    pairs.append("not a pair")  # a structure error (TypeError), the last item
    out = homog.estimate_homography_batch(pairs, seed=4, errors="return")  # type: ignore[arg-type]
    assert len(out) == len(pairs)
    failed = {i: e for i, e in enumerate(out) if isinstance(e, Exception)}
    assert sorted(failed) == [2, 7, 33, len(pairs) - 1]
    assert isinstance(failed[2], homog.NonFiniteError) and str(failed[2]).startswith("pairs[2]: ")
    assert isinstance(failed[7], homog.DegenerateError) and "collinear" in str(failed[7])
    assert type(failed[33]) is ValueError and str(failed[33]).startswith("pairs[33]: dst must have shape")
    assert isinstance(failed[len(pairs) - 1], TypeError)
    assert all(getattr(e, "pair_index") == i for i, e in failed.items())
    # every other item is exactly its single call
    for i, r in enumerate(out):
        if i not in failed:
            src, dst = pairs[i]  # type: ignore[misc]
            assert r == homog.estimate_homography(src, dst, seed=4), i
    # "raise" (the default) raises the first of them, as before
    with pytest.raises(ValueError, match=r"^pairs\[33\]"):
        homog.estimate_homography_batch(pairs, seed=4)  # type: ignore[arg-type]
    with pytest.raises(homog.NonFiniteError, match=r"^pairs\[2\]"):
        homog.estimate_homography_batch(pairs[:30], seed=4, errors="raise")  # type: ignore[arg-type]
    with pytest.raises(homog.InvalidOptionError, match="`errors`"):
        homog.estimate_homography_batch([], errors="ignore")  # type: ignore[call-overload]
    assert homog.estimate_homography_batch([], errors="return") == []


def test_batch_reads_lists_in_place_and_copies_what_an_iterator_may_rewrite() -> None:
    # enough items that the pool solves chunks while later items are still being converted
    pairs = [(p.src, p.dst) for p in PAIRS] * 6
    expected = [homog.estimate_homography(s, d) for s, d in pairs]
    # a list or tuple of tuples: the arrays are read in place
    assert homog.estimate_homography_batch(pairs) == expected
    assert homog.estimate_homography_batch(tuple(pairs)) == expected
    # an iterator that hands out views of one pair of buffers and rewrites them after each
    # item: each item must be solved on the points it had when it was handed out
    n = max(len(s) for s, _ in pairs)
    bs, bd = np.empty((n, 2)), np.empty((n, 2))

    def reused_buffers():  # type: ignore[no-untyped-def]
        for s, d in pairs:
            bs[: len(s)], bd[: len(d)] = s, d
            yield bs[: len(s)], bd[: len(d)]
            bs.fill(np.nan)
            bd.fill(np.nan)

    assert homog.estimate_homography_batch(reused_buffers()) == expected
    # copies (float32) and in-place reads mixed in one list, items lists or tuples
    mixed = [[s.astype(np.float32), d] if k % 3 == 0 else (s, d) for k, (s, d) in enumerate(pairs)]
    assert homog.estimate_homography_batch(mixed) == [homog.estimate_homography(s, d) for s, d in mixed]

"""Many homography problems over a Dask cluster.

``estimate_many(collection, **options)`` takes a ``dask.bag.Bag`` (or any sequence) of
``(src, dst)`` or ``(src, dst, quality)`` items and returns exactly what
``homog.estimate_homography_batch(list(collection), **options)`` returns on one machine: a
``list[RobustResult]`` in input order, bit-identical (every problem gets the same options,
seed included, so where it runs changes nothing). Each partition is solved by one
``estimate_homography_batch`` call on a worker (rayon threads there, GIL released), and the
results travel back pickled.

It computes with Dask's current scheduler: the active ``dask.distributed.Client`` if there is
one, else the bag's default (processes).

Errors are those of ``estimate_homography_batch``: the first failing item's exception, its
message starting ``pairs[i]:`` with ``i`` the index in the whole collection (also in its
``pair_index`` attribute). With ``errors="return"`` each failing item's exception is in its
place in the list instead (indexed the same way) and the other results are kept. Options
are checked on the client before anything is sent.

>>> import numpy as np, homog.dask
>>> import dask.bag as db
>>> src = np.array([[0, 0], [100, 0], [100, 100], [0, 100], [50, 50], [20, 80]], float)
>>> bag = db.from_sequence([(src, src + k) for k in range(10)], npartitions=2)
>>> rs = homog.dask.estimate_many(bag, seed=7)
>>> rs == homog.estimate_homography_batch([(src, src + k) for k in range(10)], seed=7)
True
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

import dask.bag as db
from dask.base import compute

from ._homog import estimate_homography_batch

__all__ = ["estimate_many"]


def _reindexed(err: BaseException, offset: int) -> BaseException:
    """``err`` of a partition's item, with the index in the whole collection (``offset`` items
    before the partition): ``pairs[i]:`` and ``pair_index``; ``err`` itself if it has none."""
    local = getattr(err, "pair_index", None)
    if local is None:
        return err
    prefix = f"pairs[{local}]: "
    text = str(err)
    detail = text[len(prefix) :] if text.startswith(prefix) else text
    new = type(err)(f"pairs[{offset + local}]: {detail}")
    new.pair_index = offset + local  # type: ignore[attr-defined]
    new.__cause__ = err
    return new


class _Failure:
    """A partition's first error, sent back instead of raising on the worker."""

    def __init__(self, error: BaseException) -> None:
        self.error = error

    def raise_at(self, offset: int) -> None:
        """Re-raise with the index in the whole collection (``offset`` items before)."""
        new = _reindexed(self.error, offset)
        if new is self.error:
            raise new
        raise new from self.error


def _solve_partition(items: Iterable[Any], options: dict[str, Any]) -> list[Any]:
    part = list(items)
    try:
        return list(estimate_homography_batch(part, **options))
    except (ValueError, TypeError) as err:  # HomogError is a ValueError
        return [_Failure(err)]


def estimate_many(
    collection: db.Bag | Sequence[Any], *, npartitions: int | None = None, **options: Any
) -> list[Any]:
    """Solve every ``(src, dst)`` item of a Dask bag (or a sequence) on the cluster.

    Arguments:
        collection: a ``dask.bag.Bag`` of ``(src, dst)`` / ``(src, dst, quality)`` items, or a
            sequence of them (made into a bag with ``npartitions`` partitions, default: about
            one per 50 items).
        npartitions: only for a sequence, see above.
        **options: the keywords of ``homog.estimate_homography_batch`` (method, threshold,
            confidence, max_iterations, min_iterations, max_sample_draws, seed, refine,
            errors).

    Returns:
        A list in input order, equal to
        ``homog.estimate_homography_batch(list(collection), **options)``: ``RobustResult``
        items, and with ``errors="return"`` a failing item's exception in its place.

    Example:
        >>> import numpy as np, dask.bag as db, homog.dask
        >>> src = np.array([[0, 0], [100, 0], [100, 100], [0, 100], [50, 50]], float)
        >>> [r.num_inliers for r in homog.dask.estimate_many([(src, src + 1)] * 3)]
        [5, 5, 5]
    """
    estimate_homography_batch([], **options)  # unknown or out-of-range options fail here
    if isinstance(collection, db.Bag):
        bag = collection
    else:
        items = list(collection)
        parts = npartitions or max(1, min(len(items) // 50, 100))
        bag = db.from_sequence(items, npartitions=parts)  # type: ignore[no-untyped-call]
    mapped = bag.map_partitions(_solve_partition, options)  # type: ignore[no-untyped-call]
    outputs = compute(*mapped.to_delayed())  # type: ignore[no-untyped-call]
    results: list[Any] = []
    for out in outputs:
        offset = len(results)
        for item in out:
            if isinstance(item, _Failure):
                item.raise_at(len(results))
            results.append(_reindexed(item, offset) if isinstance(item, BaseException) else item)
    return results

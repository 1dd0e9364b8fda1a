"""homog.dask on a real two-process cluster: same results as one machine, global error indices."""

from __future__ import annotations

import doctest
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest

import homog
from conftest import make_problem

pytest.importorskip("dask.bag", reason="dask is not installed (pip install '.[test]')")
distributed = pytest.importorskip("distributed", reason="dask.distributed is not installed (pip install '.[test]')")

import dask.bag as db  # noqa: E402

import homog.dask  # noqa: E402

PAIRS = [(p.src, p.dst) for p in (make_problem(n=80, outliers=0.3, seed=k) for k in range(12))]


@pytest.fixture(scope="module")
def client() -> Iterator[Any]:
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None, silence_logs=40
    ) as cluster, distributed.Client(cluster) as c:
        yield c


def test_estimate_many_equals_the_single_machine_call(client: Any) -> None:
    options = {"method": "magsac", "threshold": 2.5, "seed": 11}
    bag = db.from_sequence(PAIRS, npartitions=4)
    remote = homog.dask.estimate_many(bag, **options)
    local = homog.estimate_homography_batch(PAIRS, **options)
    assert remote == local  # bit-identical, in order
    assert all(isinstance(r, homog.RobustResult) for r in remote)
    # really computed on the two worker processes
    assert len(client.scheduler_info()["workers"]) == 2
    # a plain sequence works too
    assert homog.dask.estimate_many(PAIRS[:5], npartitions=2, **options) == local[:5]


def test_estimate_many_reports_the_global_index(client: Any) -> None:
    pairs = list(PAIRS)
    bad = pairs[9][1].copy()
    bad[4] = np.nan
    pairs[9] = (pairs[9][0], bad)
    with pytest.raises(homog.NonFiniteError, match=r"^pairs\[9\]: .*dst at index 4") as info:
        homog.dask.estimate_many(db.from_sequence(pairs, npartitions=3))
    assert info.value.pair_index == 9  # type: ignore[attr-defined]
    with pytest.raises(homog.InvalidOptionError, match="threshold"):
        homog.dask.estimate_many(db.from_sequence(pairs, npartitions=3), threshold=-1.0)
    with pytest.raises(TypeError):
        homog.dask.estimate_many(pairs, thresh=2.0)


def test_estimate_many_passes_errors_return_through(client: Any) -> None:
    pairs = list(PAIRS)
    bad = pairs[9][1].copy()
    bad[4] = np.nan
    pairs[9] = (pairs[9][0], bad)
    pairs[2] = (pairs[2][0][:3], pairs[2][1][:3])
    remote = homog.dask.estimate_many(db.from_sequence(pairs, npartitions=3), seed=2, errors="return")
    local = homog.estimate_homography_batch(pairs, seed=2, errors="return")
    assert len(remote) == len(local) == 12
    for i, (a, b) in enumerate(zip(remote, local)):
        if i in (2, 9):
            # the global index, as the single-machine call gives it
            assert type(a) is type(b) and str(a) == str(b) and a.pair_index == b.pair_index == i
        else:
            assert a == b, i
    assert isinstance(remote[9], homog.NonFiniteError) and isinstance(remote[2], homog.TooFewPointsError)


def test_module_docstring_examples_run(client: Any) -> None:
    for obj in (homog.dask, homog.dask.estimate_many):
        test = doctest.DocTestParser().get_doctest(obj.__doc__ or "", {}, "homog.dask", None, 0)
        assert test.examples
        runner = doctest.DocTestRunner()
        runner.run(test)
        assert runner.failures == 0

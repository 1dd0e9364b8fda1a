"""Every public function and class documents itself with an example, and the examples run."""

from __future__ import annotations

import doctest

import pytest

import homog

DOCUMENTED = [n for n in homog.__all__ if n != "__version__" and not n.endswith("Error")]


@pytest.mark.parametrize("name", ["homog"] + DOCUMENTED)
def test_docstring_example_runs(name: str) -> None:
    obj = homog if name == "homog" else getattr(homog, name)
    test = doctest.DocTestParser().get_doctest(obj.__doc__ or "", {}, name, None, 0)
    assert test.examples, f"{name} has no example in its docstring"
    runner = doctest.DocTestRunner(optionflags=doctest.NORMALIZE_WHITESPACE)
    runner.run(test)
    assert runner.failures == 0, f"{name}: {runner.failures} failing example(s), see the output above"


def test_help_is_useful() -> None:
    doc = homog.estimate_homography.__doc__ or ""
    for word in ("threshold", "seed", "quality", "Raises", "Example", "NoConsensusError"):
        assert word in doc
    assert homog.estimate_homography.__text_signature__.startswith("(src, dst, *, method='lo-ransac'")  # type: ignore[attr-defined]

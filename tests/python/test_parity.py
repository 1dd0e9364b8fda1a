"""Python keywords ↔ homog-core RobustOptions fields ↔ CLI flags, and their defaults."""

from __future__ import annotations

import inspect
import json
import re
import subprocess
from pathlib import Path

import numpy as np

import pytest

import homog
from conftest import REPO, find_cli, make_problem

OPTIONS_RS = REPO / "crates" / "homog-core" / "src" / "robust" / "options.rs"
FIELDS = [
    "method",
    "threshold",
    "confidence",
    "max_iterations",
    "min_iterations",
    "max_sample_draws",
    "seed",
    "quality",
    "refine",
]
CLI_FLAG = {name: "--" + name.replace("_", "-") for name in FIELDS} | {"quality": "--quality-column"}


def rust_field_names() -> list[str]:
    text = OPTIONS_RS.read_text()
    m = re.search(r"FIELD_NAMES\s*:\s*\[&'static str;\s*\d+\]\s*=\s*\[(.*?)\];", text, re.S)
    assert m, "FIELD_NAMES not found in options.rs"
    return re.findall(r'"([a-z_]+)"', m.group(1))


def test_field_list_matches_the_rust_source_and_the_binary() -> None:
    if OPTIONS_RS.is_file():
        assert rust_field_names() == FIELDS
    assert list(homog._homog._ROBUST_FIELD_NAMES) == FIELDS


@pytest.mark.parametrize("func", [homog.estimate_homography])
def test_every_field_is_a_keyword_with_the_rust_default(func: object) -> None:
    params = inspect.signature(func).parameters  # type: ignore[arg-type]
    assert list(params)[:2] == ["src", "dst"]
    assert list(params)[2:] == FIELDS
    defaults = homog._homog._robust_option_defaults()
    assert list(defaults) == FIELDS
    for name in FIELDS:
        assert params[name].default == defaults[name], name
        assert type(params[name].default) is type(defaults[name]), name


def test_estimate_homography_options_are_keyword_only() -> None:
    params = inspect.signature(homog.estimate_homography).parameters
    assert all(params[n].kind is inspect.Parameter.KEYWORD_ONLY for n in FIELDS)
    fh = inspect.signature(homog.find_homography).parameters
    assert fh["method"].kind is fh["ransacReprojThreshold"].kind is inspect.Parameter.POSITIONAL_OR_KEYWORD  # as OpenCV
    # homog's names of the options beside OpenCV's (tests/python/test_opencv.py checks the rest)
    assert set(FIELDS) <= set(fh)


def test_batch_takes_every_field_but_quality() -> None:
    params = inspect.signature(homog.estimate_homography_batch).parameters
    defaults = homog._homog._robust_option_defaults()
    assert list(params) == ["pairs"] + [f for f in FIELDS if f != "quality"] + ["errors"]
    for name in list(params)[1:-1]:
        assert params[name].default == defaults[name]
    assert params["errors"].default == "raise"


def solve_help() -> tuple[Path, str]:
    cli = find_cli()
    if cli is None:
        pytest.skip("no homog binary at target/debug, target/release or on PATH")
    run = subprocess.run([str(cli), "solve", "--help"], capture_output=True, text=True, timeout=30)
    text = run.stdout + run.stderr
    if run.returncode != 0 or "Usage" not in text:
        pytest.skip(f"{cli} has no `solve` subcommand yet (exit {run.returncode}; build the CLI first)")
    return cli, text


def test_cli_has_a_flag_per_field_with_the_same_default() -> None:
    _, text = solve_help()
    missing = [flag for flag in CLI_FLAG.values() if not re.search(re.escape(flag) + r"\b", text)]
    assert not missing, f"`homog solve --help` lacks {missing}"
    defaults = homog._homog._robust_option_defaults()
    checked = []
    for name, flag in CLI_FLAG.items():
        # the help paragraph of the flag, up to the next flag
        m = re.search(re.escape(flag) + r"\b(.*?)(?=\n\s+--|\Z)", text, re.S)
        shown = m and re.search(r"\[default: ([^\];]+)", m.group(1))
        if shown and not isinstance(defaults[name], bool):
            value = shown.group(1).strip()
            expected = defaults[name]
            assert (value == expected) if isinstance(expected, str) else float(value) == expected, (flag, value, expected)
            checked.append(name)
    # every field with a plain default (not a switch, not None) shows it in the help
    assert checked == [n for n in FIELDS if defaults[n] is not None and not isinstance(defaults[n], bool)]


def test_cli_solve_matches_python(tmp_path: Path) -> None:
    cli, _ = solve_help()
    sources = [f for d in ("homog-core", "homog-cli") for f in (REPO / "crates" / d).rglob("*.rs")]
    newest = max((f.stat().st_mtime for f in sources), default=0.0)
    if cli.stat().st_mtime < newest:
        pytest.skip(f"{cli} is older than the Rust sources (rebuild it to compare it with Python)")
    p = make_problem(n=80, outliers=0.3, seed=21)
    path = tmp_path / "pts.txt"
    np.savetxt(path, np.c_[p.src, p.dst])  # %.18e: the floats round-trip exactly
    cases: list[tuple[list[str], dict[str, object]]] = [
        ([], {}),
        (["--method", "magsac", "--threshold", "2", "--seed", "5"], {"method": "magsac", "threshold": 2.0, "seed": 5}),
        (["--method", "lmeds", "--seed", "3"], {"method": "lmeds", "seed": 3}),
    ]
    for args, kw in cases:
        run = subprocess.run([str(cli), "solve", str(path), *args], capture_output=True, text=True, timeout=60)
        assert run.returncode == 0, run.stderr
        out = json.loads(run.stdout)
        r = homog.estimate_homography(p.src, p.dst, **kw)  # type: ignore[arg-type]
        assert out["num_inliers"] == r.num_inliers and out["inliers"] == r.inliers.tolist()
        assert out["iterations"] == r.iterations and out["stop_reason"] == r.stop_reason
        # a debug CLI and a release wheel may differ in the last bit (libm, powi lowering)
        assert np.allclose(np.array(out["H"]), r.H, rtol=1e-12, atol=0)

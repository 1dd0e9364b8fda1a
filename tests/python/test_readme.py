"""Every ```python block of README.md runs as written: a fresh namespace, a temporary working
directory, the block's own imports. A failure names the block (its index and first line in
README.md) and shows the traceback inside it."""

from __future__ import annotations

import os
import re
import traceback
from pathlib import Path

import pytest

from conftest import REPO

README = REPO / "README.md"
FENCE = re.compile(r"^```python[ \t]*\n(.*?)^```[ \t]*$", re.S | re.M)


def python_blocks() -> list[tuple[int, str]]:
    """(first line of the code in README.md, code) of every ```python fence."""
    text = README.read_text(encoding="utf-8")
    return [(text.count("\n", 0, m.start(1)) + 1, m.group(1)) for m in FENCE.finditer(text)]


BLOCKS = python_blocks()


def test_the_readme_has_python_blocks() -> None:
    assert len(BLOCKS) >= 3, "the README lost its Python examples"


@pytest.mark.parametrize(("line", "code"), BLOCKS, ids=[f"README.md:{line}" for line, _ in BLOCKS])
def test_python_block_runs_as_written(line: int, code: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    filename = f"README.md:{line}"
    compiled = compile("\n" * (line - 1) + code, str(README), "exec")  # tracebacks show README lines
    namespace: dict[str, object] = {"__name__": "__readme__"}
    try:
        exec(compiled, namespace)
    except ModuleNotFoundError as err:
        top = (err.name or "").split(".")[0]
        if top == "cv2":  # the OpenCV comparison block: skipped, visibly, only without OpenCV
            pytest.skip(f"{filename}: cv2 cannot be imported ({err}); pip install '.[test]' installs opencv-python-headless")
        extra = {"dask": "dask", "distributed": "test"}.get(top)
        hint = f' (pip install ".[{extra}]")' if extra else ""
        pytest.fail(f"{filename}: the block needs {err.name}{hint}", pytrace=False)
    except Exception:  # noqa: BLE001 - report any failure of the block with its README lines
        tb = traceback.format_exc()
        first = code.strip().splitlines()[0]
        pytest.fail(f"{filename} (block starting {first!r}) failed:\n{tb}", pytrace=False)
    assert os.getcwd() == str(tmp_path)

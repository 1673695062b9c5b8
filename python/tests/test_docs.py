"""The examples of docs/python.md: each runs, and mypy --strict passes on it."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path
from typing import List

import pytest

from conftest import ROOT

DOC = ROOT / "docs" / "python.md"


def examples() -> List[str]:
    return re.findall(r"```python\n(.*?)```", DOC.read_text(encoding="utf-8"), re.S)


def test_the_page_has_its_examples() -> None:
    assert len(examples()) >= 6


@pytest.mark.parametrize("index", range(len(examples())))
def test_each_example_runs(index: int, tmp_path: Path) -> None:
    (tmp_path / "sweeps").symlink_to(ROOT / "sweeps")
    script = tmp_path / f"example_{index}.py"
    script.write_text(examples()[index], encoding="utf-8")
    env = dict(os.environ, MPLBACKEND="Agg")
    done = subprocess.run(
        [sys.executable, str(script)], cwd=tmp_path, capture_output=True, text=True, env=env
    )
    assert done.returncode == 0, done.stderr


def test_mypy_strict_passes_on_the_examples(tmp_path: Path) -> None:
    files = []
    for i, code in enumerate(examples()):
        f = tmp_path / f"example_{i}.py"
        f.write_text(code, encoding="utf-8")
        files.append(str(f))
    done = subprocess.run(
        [sys.executable, "-m", "mypy", "--strict", "--no-incremental", *files],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stdout + done.stderr

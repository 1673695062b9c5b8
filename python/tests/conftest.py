"""Shared fixtures: the repository, the command's binary, a scratch directory."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path
from typing import List, Optional

import pytest

ROOT = Path(__file__).resolve().parents[2]
SWEEPS = sorted((ROOT / "sweeps").glob("*.toml"))


def binary() -> Path:
    """The command, as `cargo test` builds it (MSD_SWEEP_BIN overrides)."""
    path = Path(os.environ.get("MSD_SWEEP_BIN", ROOT / "target" / "debug" / "msd-sweep"))
    if not path.exists():
        pytest.fail(f"{path} does not exist: build the command (cargo build) or set MSD_SWEEP_BIN")
    return path


def run_cli(*args: str, cwd: Optional[Path] = None) -> subprocess.CompletedProcess[str]:
    """Runs the command (in `cwd`, where a grid's relative outputs go);
    fails the test on a non-zero exit."""
    done = subprocess.run([str(binary()), *args], capture_output=True, text=True, cwd=cwd)
    assert done.returncode == 0, done.stderr
    return done


def small_grid(extra: str = "") -> str:
    return (
        "[parameters]\nm = 1.0\nk = 4.0\nc = [0.1, 0.4, 2.0, 4.0]\n"
        "wf = { start = 0.5, stop = 3.0, num = 26 }\n" + extra
    )


@pytest.fixture
def sweeps() -> List[Path]:
    return SWEEPS

"""The Python package against the peers a notebook user runs instead, in one run.

- evaluate(bench16m) into a pyarrow.Table against polars computing the
  same columns in memory (peers/polars_sweep.py GRID -);
- cube(bench16m) into numpy arrays against the numba kernel filling numpy
  arrays (peers/numba_sweep.py, its kernel time);
- the cost of one call on a one-row grid (the median of many).

Usage: python benches/compare/python.py   (in a venv with msd_sweep built
release, polars, numba and pyarrow: benches/compare/python.sh makes one)
"""

from __future__ import annotations

import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import msd_sweep

HERE = Path(__file__).resolve().parent
GRID = HERE / "peers" / "bench16m.toml"
RUNS = 3


def best(f: object, runs: int = RUNS) -> float:
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        f()  # type: ignore[operator]
        times.append(time.perf_counter() - t0)
    return min(times)


def peer(script: str, pattern: str, *args: str) -> float:
    times = []
    for _ in range(RUNS):
        out = subprocess.run(
            [sys.executable, str(HERE / "peers" / script), str(GRID), *args],
            capture_output=True, text=True, check=True,
        ).stdout
        m = re.search(pattern, out)
        assert m, out
        times.append(float(m.group(1)))
    return min(times)


rows = msd_sweep.evaluate(GRID, columns=["point"]).num_rows
t_eval = best(lambda: msd_sweep.evaluate(GRID))
t_polars = peer("polars_sweep.py", r"polars collect ([0-9.]+)s", "-")
print(f"evaluate  {rows} rows  {t_eval:.3f} s  polars in memory {t_polars:.3f} s  ratio {t_polars / t_eval:.1f}x")

t_cube = best(lambda: msd_sweep.cube(GRID, limit=8 << 30))
with tempfile.TemporaryDirectory() as d:
    t_numba = peer("numba_sweep.py", r"numba kernel ([0-9.]+)s", str(Path(d) / "n.parquet"))
print(f"cube      {rows} rows  {t_cube:.3f} s  numba kernel {t_numba:.3f} s  ratio {t_numba / t_cube:.1f}x")

tiny = "[parameters]\nm = 1.0\nk = 4.0\nc = 0.2\nwf = 1.0\n"


def per_call(**kwargs: object) -> float:
    for _ in range(200):
        msd_sweep.evaluate(tiny, **kwargs)  # type: ignore[arg-type]
    samples = []
    for _ in range(20):
        t0 = time.perf_counter()
        for _ in range(200):
            msd_sweep.evaluate(tiny, **kwargs)  # type: ignore[arg-type]
        samples.append((time.perf_counter() - t0) / 200)
    return statistics.median(samples) * 1e6


print(f"one-row evaluate: median {per_call():.1f} us per call (25 columns), "
      f"{per_call(columns=['amplitude']):.1f} us with one column")

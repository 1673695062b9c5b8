"""SALib's analysers on msd-sweep's designs equal `msd-sweep sensitivity`.

Usage: python check_salib.py MSD_SWEEP_BINARY SCRATCH_DIR

Sweeps a saltelli design and a morris design of the mechanical model, reads
each output with pyarrow, and runs `SALib.analyze.sobol.analyze` on each wf
value's column (the rows in SALib's order) and `SALib.analyze.morris.analyze`
with X from the parameter columns. Their S1, ST, S2 and mu, mu_star, sigma
must equal the command's `--json` to 1e-10. The confidence intervals are
bootstrap draws of different generators and are not compared.
"""
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
from SALib.analyze import morris, sobol

binary, scratch = sys.argv[1], Path(sys.argv[2])
TOL = 1e-10

SALTELLI = """
[parameters]
m = { dist = "loguniform", min = 0.5, max = 2.0 }
k = { dist = "uniform", min = 0.5, max = 2.0 }
c = { dist = "triangular", min = 0.05, mode = 0.2, max = 0.6 }
f0 = { dist = "truncnormal", mean = 1.0, sd = 0.2, min = 0.5, max = 1.5 }
wf = [0.6, 1.0, 1.4]
[design]
kind = "saltelli"
samples = 512
seed = 4
"""

MORRIS = """
[parameters]
m = { dist = "uniform", min = 0.5, max = 2.0 }
k = { dist = "loguniform", min = 0.5, max = 2.0 }
c = { dist = "uniform", min = 0.05, max = 0.6 }
wf = [0.8, 1.2]
[design]
kind = "morris"
samples = 60
levels = 6
seed = 8
"""


def sweep(name, text):
    grid = scratch / f"{name}.toml"
    grid.write_text(text)
    out = scratch / f"{name}.parquet"
    subprocess.run([binary, str(grid), "-o", str(out)], check=True)
    return out


def indices(path, column):
    r = subprocess.run([binary, "sensitivity", str(path), "--y", column, "--json"],
                       check=True, capture_output=True, text=True)
    return json.loads(r.stdout)


def close(a, b, what):
    if not abs(a - b) <= TOL:
        raise SystemExit(f"{what}: msd-sweep {a!r}, SALib {b!r}")


checked = 0
out = sweep("saltelli", SALTELLI)
t = pq.read_table(out).to_pandas()
names = ["m", "k", "c", "f0"]
problem = {"num_vars": 4, "names": names, "bounds": [[0.0, 1.0]] * 4}
# peak_amplitude is the same at every wf: its indices come once, wf null.
for column, wfs in [("amplitude", [0.6, 1.0, 1.4]), ("phase", [0.6, 1.0, 1.4]),
                    ("peak_amplitude", [None])]:
    ours = indices(out, column)
    for wf in wfs:
        y = t[t.wf == (wf or 0.6)][column].to_numpy()
        si = sobol.analyze(problem, y, calc_second_order=True, num_resamples=10, seed=1)
        rows = {r["parameter"]: r for r in ours["rows"] if r["wf"] == wf}
        for i, p in enumerate(names):
            close(rows[p]["S1"], si["S1"][i], f"{column} S1 {p} at wf={wf}")
            close(rows[p]["ST"], si["ST"][i], f"{column} ST {p} at wf={wf}")
            for j, q in enumerate(names):
                if i < j:
                    close(rows[p]["S2"][q], si["S2"][i, j], f"{column} S2 {p}×{q} at wf={wf}")
                    checked += 1
            checked += 2

out = sweep("morris", MORRIS)
t = pq.read_table(out).to_pandas()
names = ["m", "k", "c"]
problem = {"num_vars": 3, "names": names, "bounds": [[0.0, 1.0]] * 3}
for column, wfs in [("amplitude", [0.8, 1.2]), ("wn", [None])]:
    ours = indices(out, column)
    for wf in wfs:
        block = t[t.wf == (wf or 0.8)]
        x = block[names].to_numpy()
        y = block[column].to_numpy()
        si = morris.analyze(problem, x, y, num_levels=6, num_resamples=10, seed=1)
        rows = {r["parameter"]: r for r in ours["rows"] if r["wf"] == wf}
        for i, p in enumerate(names):
            for ours_key, theirs in [("mu", "mu"), ("mu_star", "mu_star"), ("sigma", "sigma")]:
                close(rows[p][ours_key], si[theirs][i], f"{column} {ours_key} {p} at wf={wf}")
                checked += 1

print(f"SALib agrees with msd-sweep sensitivity on {checked} indices to {TOL}")

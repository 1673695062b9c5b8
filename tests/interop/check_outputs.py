"""Reads a real msd-sweep output with pandas, polars, pyarrow and DuckDB and
checks it against values computed independently in numpy.

Usage: check_outputs.py MSD_SWEEP_BINARY SCRATCH_DIR

The grid covers every damping class: c = 0 (undamped, with the resonance
wf = wn = 2 on the wf axis for m = 1, k = 4), c = 4 with m = 1, k = 4
(zeta = 4 / (2 sqrt(4)) = 1 exactly: critically damped), c = 1 and, for m = 2,
c = 4 (underdamped), and c = 10 (overdamped). Small row groups make every
reader merge several row groups, each with its own dictionary page.

Exits 1 with the list of mismatches, or prints a summary and exits 0.
"""

import subprocess
import sys
from pathlib import Path

import duckdb
import numpy as np
import pandas as pd
import polars as pl
import pyarrow
import pyarrow.parquet as pq

GRID = """\
# msd-sweep interop check: every damping class, several row groups
model = "mechanical"

[parameters]
m = [1.0, 2.0]
k = 4.0
c = [0.0, 1.0, 4.0, 10.0]
f0 = [0.5, -1.0]
wf = { start = 0.0, stop = 4.0, num = 41 }

[metrics]
groups = ["system", "response"]

[output]
row_group_rows = 100
"""

CLASSES = ["undamped", "underdamped", "critically_damped", "overdamped"]
CRITICAL_TOLERANCE = 1e-9  # the grid's default
# Filter thresholds chosen away from grid values, so no reader's rounding of
# the boundary matters.
C_ABOVE = 0.5
WF_BELOW = 2.55

failures: list[str] = []


def check(ok, message: str) -> None:
    if not bool(ok):
        failures.append(message)


def expected_grid() -> dict[str, np.ndarray]:
    """The rows in the SPEC's order: mixed radix, slowest to fastest
    m, k, c, f0, y0, v0, wf."""
    axes = {
        "m": np.array([1.0, 2.0]),
        "k": np.array([4.0]),
        "c": np.array([0.0, 1.0, 4.0, 10.0]),
        "f0": np.array([0.5, -1.0]),
        "y0": np.array([0.0]),
        "v0": np.array([0.0]),
        "wf": np.linspace(0.0, 4.0, 41),
    }
    mesh = np.meshgrid(*axes.values(), indexing="ij")
    return {name: g.ravel() for name, g in zip(axes, mesh)}


def expected_class(m: np.ndarray, k: np.ndarray, c: np.ndarray) -> np.ndarray:
    zeta = c / (2.0 * np.sqrt(k * m))
    return np.select(
        [c == 0.0, np.abs(zeta - 1.0) <= CRITICAL_TOLERANCE, zeta < 1.0],
        ["undamped", "critically_damped", "underdamped"],
        "overdamped",
    ).astype(object)


def counts(classes) -> dict[str, int]:
    names, n = np.unique(np.asarray(classes, dtype=str), return_counts=True)
    return {str(a): int(b) for a, b in zip(names, n)}


def check_pandas(path: Path, exp: dict[str, np.ndarray], exp_class: np.ndarray) -> None:
    df = pd.read_parquet(path)
    n = len(exp["m"])
    check(len(df) == n, f"pandas: {len(df)} rows, expected {n}")
    if len(df) != n:
        return
    check(
        (df["point"].to_numpy() == np.arange(n)).all(),
        "pandas: point is not 0..n-1 in order",
    )
    for name in ["m", "k", "c", "f0", "y0", "v0"]:
        check(
            (df[name].to_numpy() == exp[name]).all(),
            f"pandas: parameter column {name} is not the grid's mixed-radix expansion",
        )
    # linspace may differ from the binary's range arithmetic in the last bit.
    check(
        np.allclose(df["wf"].to_numpy(), exp["wf"], rtol=1e-14, atol=1e-15),
        "pandas: wf is not linspace(0, 4, 41) repeated",
    )

    dtype = df["damping_class"].dtype
    check(
        isinstance(dtype, pd.CategoricalDtype),
        f"pandas: damping_class dtype is {dtype}, expected category",
    )
    if isinstance(dtype, pd.CategoricalDtype):
        cats = sorted(str(x) for x in dtype.categories)
        check(
            cats == sorted(CLASSES),
            f"pandas: damping_class categories {cats}, expected {sorted(CLASSES)}",
        )
    got_class = df["damping_class"].astype(str).to_numpy()
    bad = np.flatnonzero(got_class != exp_class)
    check(
        bad.size == 0,
        f"pandas: damping_class differs from numpy's at points {bad[:10].tolist()}: "
        f"{got_class[bad[:3]].tolist()} vs {exp_class[bad[:3]].tolist()}",
    )

    # wd does not exist without a damped oscillation.
    no_oscillation = np.isin(exp_class, ["critically_damped", "overdamped"])
    wd_null = df["wd"].isna().to_numpy()
    check(
        (wd_null == no_oscillation).all(),
        f"pandas: wd null at {int(wd_null.sum())} rows, expected exactly the "
        f"{int(no_oscillation.sum())} critically damped or overdamped ones",
    )

    m, k, c, f0, wf = (df[x].to_numpy() for x in ["m", "k", "c", "f0", "wf"])
    amp = df["amplitude"].to_numpy()
    denom = np.sqrt((k - m * wf**2) ** 2 + (c * wf) ** 2)
    resonance = denom == 0.0
    check(
        resonance.sum() == 2,
        f"pandas: expected 2 undamped-resonance rows (m=1, c=0, wf=2, two f0), "
        f"found {int(resonance.sum())}",
    )
    check(
        np.isposinf(amp[resonance]).all(),
        f"pandas: amplitude at the undamped resonance is {amp[resonance].tolist()}, expected inf",
    )
    with np.errstate(divide="ignore"):
        want = np.abs(f0) / denom
    finite = ~resonance
    rel = np.abs(amp[finite] - want[finite]) / np.abs(want[finite])
    worst = float(rel.max()) if rel.size else 0.0
    check(
        worst <= 1e-12,
        f"pandas: amplitude differs from abs(f0)/sqrt((k-m wf^2)^2+(c wf)^2) by a "
        f"relative {worst:.3g} (> 1e-12)",
    )
    check(np.isfinite(amp[finite]).all(), "pandas: non-finite amplitude off resonance")


def check_polars(path: Path, exp: dict[str, np.ndarray], exp_class: np.ndarray) -> None:
    df = pl.read_parquet(path)
    check(df.height == len(exp["m"]), f"polars: {df.height} rows, expected {len(exp['m'])}")

    # m = 1, k = 4, c = 4: critically damped, 2 f0 x 41 wf rows.
    crit = df.filter((pl.col("m") == 1.0) & (pl.col("c") == 4.0))
    crit_classes = crit["damping_class"].cast(pl.String).unique().to_list()
    check(crit.height == 82, f"polars: m == 1 & c == 4 gives {crit.height} rows, expected 82")
    check(
        crit_classes == ["critically_damped"],
        f"polars: m == 1 & c == 4 classes {crit_classes}, expected critically_damped",
    )
    check(
        crit["wd"].null_count() == crit.height,
        "polars: wd is not null for the critically damped rows",
    )

    grouped = df.group_by(pl.col("damping_class").cast(pl.String)).len()
    got = {r[0]: r[1] for r in grouped.iter_rows()}
    want = counts(exp_class)
    check(got == want, f"polars: group_by damping_class counts {got}, expected {want}")

    under = df.filter(pl.col("damping_class").cast(pl.String) == "underdamped")
    check(
        under["wd"].null_count() == 0,
        "polars: wd is null for some underdamped rows",
    )


def check_metadata(path: Path, binary: str) -> None:
    schema = pq.read_schema(path)
    units = {
        "m": "kg",
        "k": "N/m",
        "c": "N·s/m",
        "wf": "rad/s",
        "wn": "rad/s",
        "fn_hz": "Hz",
        "amplitude": "m",
        "acceleration_amplitude": "m/s²",
    }
    for name, unit in units.items():
        meta = schema.field(name).metadata or {}
        got = meta.get(b"unit")
        check(
            got == unit.encode(),
            f"pyarrow: field {name} unit metadata {got!r}, expected {unit.encode()!r}",
        )
    kv = pq.read_metadata(path).metadata or {}
    check(b"msd-sweep.grid" in kv, "pyarrow: no msd-sweep.grid key-value metadata")
    check(
        kv.get(b"msd-sweep.grid") == GRID.encode(),
        "pyarrow: msd-sweep.grid differs from the grid file's text",
    )
    version = kv.get(b"msd-sweep.version", b"").decode()
    check(version != "", "pyarrow: no msd-sweep.version key-value metadata")
    cli = subprocess.run([binary, "--version"], capture_output=True, text=True)
    cli_version = cli.stdout.split()[-1] if cli.stdout.split() else ""
    check(
        version == cli_version,
        f"pyarrow: msd-sweep.version {version!r}, the binary says {cli_version!r}",
    )
    # Where each reader's users look (the README's "Reading the output").
    want = {b"msd-sweep.grid": GRID.encode(), b"msd-sweep.version": cli_version.encode()}
    for how, meta in [
        ("pq.read_schema(p).metadata", pq.read_schema(path).metadata),
        ("pq.read_table(p).schema.metadata", pq.read_table(path).schema.metadata),
    ]:
        got = {k: v for k, v in (meta or {}).items() if k in want}
        check(got == want, f"pyarrow: {how} has {got!r}, expected {want!r}")


def check_metadata_polars_duckdb(path: Path, binary: str) -> None:
    cli = subprocess.run([binary, "--version"], capture_output=True, text=True)
    cli_version = cli.stdout.split()[-1] if cli.stdout.split() else ""
    meta = pl.read_parquet_metadata(path)
    check(
        meta.get("msd-sweep.grid") == GRID,
        "polars: pl.read_parquet_metadata(p)['msd-sweep.grid'] differs from the grid text",
    )
    check(
        meta.get("msd-sweep.version") == cli_version,
        f"polars: msd-sweep.version {meta.get('msd-sweep.version')!r}, expected {cli_version!r}",
    )
    con = duckdb.connect()
    rows = con.execute(
        "SELECT decode(key), decode(value) FROM parquet_kv_metadata($1)", [str(path)]
    ).fetchall()
    con.close()
    keys = [k for k, _ in rows]
    kv = dict(rows)
    for key in ["msd-sweep.grid", "msd-sweep.version"]:
        check(keys.count(key) == 1, f"duckdb: {key} {keys.count(key)} times in {keys}")
    check(
        kv.get("msd-sweep.grid") == GRID,
        "duckdb: parquet_kv_metadata's msd-sweep.grid differs from the grid text",
    )
    check(
        kv.get("msd-sweep.version") == cli_version,
        f"duckdb: msd-sweep.version {kv.get('msd-sweep.version')!r}, expected {cli_version!r}",
    )


def check_duckdb(path: Path, exp: dict[str, np.ndarray], exp_class: np.ndarray) -> None:
    con = duckdb.connect()
    rows = con.execute(
        "SELECT CAST(damping_class AS VARCHAR), count(*) FROM read_parquet($1) "
        "GROUP BY damping_class",
        [str(path)],
    ).fetchall()
    got = {name: int(n) for name, n in rows}
    want = counts(exp_class)
    check(got == want, f"duckdb: GROUP BY damping_class counts {got}, expected {want}")

    (n,) = con.execute(
        "SELECT count(*) FROM read_parquet($1) WHERE c > $2 AND wf < $3",
        [str(path), C_ABOVE, WF_BELOW],
    ).fetchone()
    want_n = int(((exp["c"] > C_ABOVE) & (exp["wf"] < WF_BELOW)).sum())
    check(
        n == want_n,
        f"duckdb: WHERE c > {C_ABOVE} AND wf < {WF_BELOW} counts {n}, numpy {want_n}",
    )
    con.close()


def check_dataset(binary: str, grid: Path, single: Path, scratch: Path) -> None:
    """The sharded run's dataset directory (7 uneven shards, with status's
    _SUCCESS beside them) read as one table by pyarrow.dataset, polars and
    DuckDB equals the single file, row for row, ordered by point."""
    import pyarrow.dataset as ds

    directory = scratch / "interop-dataset"
    for i in range(7):
        run = subprocess.run(
            [binary, str(grid), "--shard", f"{i}/7", "-o", str(directory)],
            capture_output=True,
            text=True,
        )
        check(run.returncode == 0, f"shard {i}/7 exited {run.returncode}: {run.stderr}")
    status = subprocess.run([binary, "status", str(directory)], capture_output=True, text=True)
    check(status.returncode == 0, f"status exited {status.returncode}: {status.stdout}")
    check((directory / "_SUCCESS").exists(), "status wrote no _SUCCESS")
    want = pq.read_table(single)
    # pyarrow.dataset skips _SUCCESS (and dot files) by itself.
    got = ds.dataset(directory, format="parquet").to_table().sort_by("point")
    check(got.num_rows == want.num_rows, f"pyarrow.dataset: {got.num_rows} rows, {want.num_rows}")
    check(got.schema.names == want.schema.names, "pyarrow.dataset: other columns")
    for name in want.schema.names:
        check(
            got.column(name).to_pylist() == want.column(name).to_pylist(),
            f"pyarrow.dataset: column {name} differs from the single run",
        )
    pol = pl.scan_parquet(str(directory / "*.parquet")).sort("point").collect()
    check(
        pol.equals(pl.read_parquet(single)),
        "polars scan_parquet(DIR/*.parquet) differs from the single run",
    )
    con = duckdb.connect()
    glob = str(directory / "*.parquet").replace("'", "''")
    path = str(single).replace("'", "''")
    diff = con.execute(
        f"SELECT count(*) FROM (SELECT * FROM read_parquet('{glob}') "
        f"EXCEPT ALL SELECT * FROM read_parquet('{path}'))"
    ).fetchone()[0]
    n = con.execute(f"SELECT count(*) FROM read_parquet('{glob}')").fetchone()[0]
    points = con.execute(
        f"SELECT min(point), max(point), count(DISTINCT point) FROM read_parquet('{glob}')"
    ).fetchone()
    con.close()
    check(diff == 0 and n == want.num_rows, f"duckdb: {diff} rows differ, {n} rows")
    check(
        points == (0, want.num_rows - 1, want.num_rows),
        f"duckdb: points {points}, expected 0..{want.num_rows - 1} once each",
    )


# One small grid per model (and a trajectory table): the plain-encoded output
# of each must be readable by fastparquet and hold the default file's values.
MODEL_GRIDS = {
    "mechanical": GRID,
    "electrical": """model = "electrical"
[parameters]
L = [0.5, 1.0]
C = 1.0
R = [0.0, 0.5, 3.0]
V0 = 0.1
wf = { start = 0.0, stop = 3.0, num = 31 }
[metrics]
groups = ["system", "response", "transient"]
""",
    "chain": """model = "chain"
dofs = 3
excitation = "base"
[parameters]
m1 = 1.0
m2 = [0.5, 1.0]
m3 = 1.0
k1 = 1.0
k2 = 2.0
k3 = [1.0, 3.0]
c1 = 0.05
c2 = [0.0, 0.1]
c3 = 0.1
u0 = 0.01
wf = { start = 0.0, stop = 3.0, num = 41 }
""",
    "absorber": """model = "absorber"
[parameters]
m = 1.0
k = 1.0
c = 0.0
mu = 0.05
tuning = [0.9, 0.95]
zeta_a = [0.0, 0.1]
f0 = 1.0
wf = { start = 0.0, stop = 2.0, num = 41 }
""",
    "quarter_car": """model = "quarter_car"
[parameters]
ms = [250.0, 400.0]
mu_s = 40.0
ks = 20000.0
cs = [0.0, 1500.0]
kt = 200000.0
ct = 0.0
z0 = 0.01
f_hz = { start = 0.5, stop = 25.0, num = 30, scale = "log" }
""",
    "trajectory": """[parameters]
m = 1.0
k = [1.0, 4.0]
c = [0.0, 0.5, 3.0]
f0 = 0.1
wf = [0.0, 1.0]
y0 = 0.1
[trajectory]
t = { start = 0.0, stop = 10.0, num = 101 }
""",
}


def same_frames(a, b, what: str) -> None:
    check(list(a.columns) == list(b.columns), f"{what}: columns {list(a.columns)} vs {list(b.columns)}")
    check(len(a) == len(b), f"{what}: {len(a)} rows vs {len(b)}")
    for name in b.columns:
        x, y = a[name], b[name]
        if str(y.dtype) == "category" or y.dtype == object:
            xs = [None if v is None or (isinstance(v, float) and np.isnan(v)) else str(v) for v in x]
            ys = [None if v is None or (isinstance(v, float) and np.isnan(v)) else str(v) for v in y]
            check(xs == ys, f"{what}: column {name} differs")
        else:
            xv = np.asarray(x, dtype="float64")
            yv = np.asarray(y, dtype="float64")
            ok = np.array_equal(np.isnan(xv), np.isnan(yv)) and np.array_equal(
                xv[~np.isnan(xv)], yv[~np.isnan(yv)]
            )
            check(ok, f"{what}: column {name} differs")


def check_fastparquet(binary: str, scratch: Path) -> None:
    """Every model's `--float-encoding plain` output (and a trajectory table)
    read by fastparquet equals pyarrow's reading of the default file; the
    default file is refused by fastparquet (its missing BYTE_STREAM_SPLIT)."""
    import fastparquet

    refused = False
    for name, text in MODEL_GRIDS.items():
        grid = scratch / f"fp-{name}.toml"
        grid.write_text(text, encoding="utf-8")
        outs = {}
        for enc in ("byte_stream_split", "plain"):
            out = scratch / f"fp-{name}-{enc}.parquet"
            run = subprocess.run(
                [binary, str(grid), "-o", str(out), "--overwrite", "--float-encoding", enc],
                capture_output=True,
                text=True,
            )
            check(run.returncode == 0, f"{name} {enc}: exited {run.returncode}: {run.stderr}")
            outs[enc] = out
        tables = [(outs["plain"], outs["byte_stream_split"])]
        if name == "trajectory":
            tables.append(
                (
                    scratch / f"fp-{name}-plain-trajectory.parquet",
                    scratch / f"fp-{name}-byte_stream_split-trajectory.parquet",
                )
            )
        for plain, default in tables:
            got = fastparquet.ParquetFile(str(plain)).to_pandas()
            want = pq.read_table(default).to_pandas()
            same_frames(got, want, f"fastparquet {plain.name}")
            try:
                fastparquet.ParquetFile(str(default)).to_pandas()
            except NotImplementedError:
                refused = True
    check(refused, "fastparquet read a BYTE_STREAM_SPLIT file: the README's table is wrong")


def main() -> int:
    if len(sys.argv) != 3:
        print(f"usage: {sys.argv[0]} MSD_SWEEP_BINARY SCRATCH_DIR", file=sys.stderr)
        return 64
    binary, scratch = sys.argv[1], Path(sys.argv[2])
    scratch.mkdir(parents=True, exist_ok=True)
    grid = scratch / "interop.toml"
    out = scratch / "interop.parquet"
    grid.write_text(GRID, encoding="utf-8")
    run = subprocess.run(
        [binary, str(grid), "-o", str(out), "--overwrite"],
        capture_output=True,
        text=True,
    )
    if run.returncode != 0:
        print(
            f"check_outputs: msd-sweep exited {run.returncode}:\n{run.stderr}",
            file=sys.stderr,
        )
        return 1

    exp = expected_grid()
    exp_class = expected_class(exp["m"], exp["k"], exp["c"])
    for name, fn in [
        ("pandas", lambda: check_pandas(out, exp, exp_class)),
        ("polars", lambda: check_polars(out, exp, exp_class)),
        ("pyarrow metadata", lambda: check_metadata(out, binary)),
        ("polars and duckdb metadata", lambda: check_metadata_polars_duckdb(out, binary)),
        ("duckdb", lambda: check_duckdb(out, exp, exp_class)),
        ("sharded dataset", lambda: check_dataset(binary, grid, out, scratch)),
        ("fastparquet", lambda: check_fastparquet(binary, scratch)),
    ]:
        try:
            fn()
        except Exception as e:  # a reader that cannot read the file is a mismatch too
            failures.append(f"{name}: {type(e).__name__}: {e}")

    if failures:
        print(f"check_outputs: {len(failures)} mismatch(es) in {out}:", file=sys.stderr)
        for f in failures:
            print(f"  - {f}", file=sys.stderr)
        return 1
    print(
        f"check_outputs: ok: {len(exp['m'])} rows, classes {counts(exp_class)}; "
        f"pandas {pd.__version__}, polars {pl.__version__}, duckdb {duckdb.__version__}, "
        f"pyarrow {pyarrow.__version__}, numpy {np.__version__}, "
        f"fastparquet {__import__('fastparquet').__version__}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())

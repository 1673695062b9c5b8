"""The mechanical sweep as a polars lazy query.

Computes the `system` and `response` columns of msd-sweep (wn, fn_hz, period,
static_deflection, zeta, damping_class, wd, resonance_frequency, peak_amplitude,
q_factor, bandwidth; amplitude, phase, velocity_amplitude, acceleration_amplitude,
amplification, transmissibility) with `point` and the parameters, in msd-sweep's row
order: the rows are an index range, each parameter gathered from its axis by index
arithmetic, the metrics polars expressions, and the query streamed to Parquet with
`sink_parquet` (zstd level 1, row groups of 2^20 rows).

Usage: python polars_sweep.py GRID.toml OUT.parquet
       python polars_sweep.py GRID.toml -     (in memory: collect, no file)
"""
import math, sys, time
import polars as pl
from grid import load, ORDER

axes = load(sys.argv[1])
t0 = time.perf_counter()
sizes = [len(axes[a]) for a in ORDER]
n = math.prod(sizes)
point = pl.col("point")
lf = pl.LazyFrame().select(pl.int_range(n, dtype=pl.UInt64).alias("point")).with_columns(
    pl.lit(pl.Series(axes[a])).gather((point // math.prod(sizes[j + 1:])) % sizes[j]).alias(a)
    for j, a in enumerate(ORDER))
m, k, c, f0, wf = (pl.col(x) for x in ["m", "k", "c", "f0", "wf"])
wn = (k / m).sqrt()
z = c / (2 * (k * m).sqrt())
den = ((k - m * wf**2) ** 2 + (c * wf) ** 2).sqrt()
amp = pl.when(f0 == 0).then(0.0).otherwise(f0.abs() / den)
cls = (pl.when(c == 0).then(pl.lit("undamped"))
       .when((z - 1).abs() <= 1e-9).then(pl.lit("critically_damped"))
       .when(z < 1).then(pl.lit("underdamped")).otherwise(pl.lit("overdamped")))
lf = lf.with_columns(
    wn=wn, fn_hz=wn / (2 * math.pi), period=2 * math.pi / wn,
    static_deflection=m * 9.80665 / k, zeta=z,
    damping_class=cls.cast(pl.Categorical),
    wd=pl.when(z < 1).then(wn * (1 - z**2).sqrt()),
    resonance_frequency=pl.when(z**2 < 0.5).then(wn * (1 - 2 * z**2).sqrt()),
    peak_amplitude=pl.when(f0 == 0).then(0.0).when(c == 0).then(float("inf"))
        .when(z**2 < 0.5).then(f0.abs() / (k * 2 * z * (1 - z**2).sqrt())).otherwise(f0.abs() / k),
    q_factor=1 / (2 * z), bandwidth=c / m,
    amplitude=amp, phase=pl.when(den == 0).then(math.pi / 2).otherwise(pl.arctan2(c * wf, k - m * wf**2)),
    velocity_amplitude=wf * amp, acceleration_amplitude=wf**2 * amp,
    amplification=k / den,
    transmissibility=(k**2 + (c * wf) ** 2).sqrt() / den,
)
if sys.argv[2] == "-":
    df = lf.collect()
    print(f"polars collect {time.perf_counter() - t0:.3f}s rows {df.height}")
else:
    lf.sink_parquet(sys.argv[2], compression="zstd", compression_level=1, row_group_size=1 << 20)
    print(f"polars wall {time.perf_counter() - t0:.3f}s")

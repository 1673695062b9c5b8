"""The mechanical sweep as a numba parallel kernel, written with pyarrow.

Computes the `system` and `response` columns of msd-sweep (the same as
polars_sweep.py) with `point` and the parameters, in msd-sweep's row order: one
`@njit(parallel=True)` loop over the systems fills a float array per column (the
kernel is compiled once and cached beside this file), then pyarrow writes the table
to Parquet (zstd level 1, row groups of 2^20 rows). The whole table is in memory
before the write starts.

Usage: python numba_sweep.py GRID.toml OUT.parquet
"""
import sys, time, math
import numpy as np, pyarrow as pa, pyarrow.parquet as pq
from numba import njit, prange
from grid import load, ORDER

NAMES = ["wn", "fn_hz", "period", "static_deflection", "zeta", "wd", "resonance_frequency", "peak_amplitude", "q_factor",
         "bandwidth", "amplitude", "phase", "velocity_amplitude", "acceleration_amplitude",
         "amplification", "transmissibility"]
CLASSES = ["undamped", "underdamped", "critically_damped", "overdamped"]


@njit(parallel=True, cache=True)
def kernel(ax, sizes, strides, params, out, cls):
    nw = sizes[6]
    for s in prange(params.shape[1] // nw):
      for j in range(nw):
        i = s * nw + j
        for a in range(6):
            params[a, i] = ax[a, (s * nw // strides[a]) % sizes[a]]
        params[6, i] = ax[6, j]
        m, k, c, f0, wf = params[0, i], params[1, i], params[2, i], params[3, i], params[6, i]
        wn = math.sqrt(k / m); z = c / (2 * math.sqrt(k * m))
        out[0, i] = wn; out[1, i] = wn / (2 * math.pi); out[2, i] = 2 * math.pi / wn
        out[3, i] = m * 9.80665 / k; out[4, i] = z
        cls[i] = 0 if c == 0 else (2 if abs(z - 1) <= 1e-9 else (1 if z < 1 else 3))
        out[5, i] = wn * math.sqrt(1 - z * z) if z < 1 else np.nan
        out[6, i] = wn * math.sqrt(1 - 2 * z * z) if z * z < 0.5 else np.nan
        out[7, i] = 0.0 if f0 == 0 else (np.inf if c == 0 else (
            abs(f0) / (k * 2 * z * math.sqrt(1 - z * z)) if z * z < 0.5 else abs(f0) / k))
        out[8, i] = np.inf if c == 0 else 1 / (2 * z)
        out[9, i] = c / m
        den = math.sqrt((k - m * wf * wf) ** 2 + (c * wf) ** 2)
        amp = 0.0 if f0 == 0 else (abs(f0) / den if den > 0 else np.inf)
        out[10, i] = amp; out[11, i] = math.pi / 2 if den == 0 else math.atan2(c * wf, k - m * wf * wf)
        out[12, i] = wf * amp; out[13, i] = wf * wf * amp
        out[14, i] = k / den if den > 0 else np.inf
        out[15, i] = math.sqrt(k * k + (c * wf) ** 2) / den if den > 0 else np.inf


axes = load(sys.argv[1])
sizes = np.array([len(axes[a]) for a in ORDER], dtype=np.int64)
ax = np.zeros((7, sizes.max()))
for j, a in enumerate(ORDER):
    ax[j, : sizes[j]] = axes[a]
strides = np.array([int(np.prod(sizes[j + 1:])) for j in range(7)], dtype=np.int64)
one = np.ones(7, np.int64)
kernel(ax, one, one, np.empty((7, 1)), np.empty((16, 1)), np.empty(1, np.uint8))  # compile
t0 = time.perf_counter()
n = int(np.prod(sizes))
params = np.empty((7, n)); out = np.empty((16, n)); cls = np.empty(n, np.uint8)
kernel(ax, sizes, strides, params, out, cls)
t1 = time.perf_counter()
cols = {"point": np.arange(n, dtype=np.uint64)}
cols.update({a: params[j] for j, a in enumerate(ORDER)})
cols.update({nm: out[j] for j, nm in enumerate(NAMES[:5])})
cols["damping_class"] = pa.DictionaryArray.from_arrays(pa.array(cls), pa.array(CLASSES))
cols.update({nm: pa.array(out[j], from_pandas=True) for j, nm in enumerate(NAMES) if j >= 5})
pq.write_table(pa.table(cols), sys.argv[2], compression="zstd", compression_level=1, row_group_size=1 << 20)
print(f"numba kernel {t1 - t0:.3f}s wall {time.perf_counter() - t0:.3f}s")

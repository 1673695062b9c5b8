"""A chain of n masses (`model = "chain"` grids) swept with numpy, written with pyarrow.

Computes msd-sweep's chain columns for `excitation = "force"` (the force f0 on
`forced_mass`) or `"base"` (the ground moved by u0): per mode r, wn_r, zeta_r,
wd_r and damping_class_r; per mass j, peak_amplitude_j and resonance_frequency_j,
amplitude_j and phase_j (and transmissibility_j for base excitation), with `point`
and the parameters m1..mn, k1..kn, c1..cn, f0 or u0, wf, in msd-sweep's row order.
The systems go in blocks: batched eigenvalues for the modes, one batched complex
solve per block for the response. The peak of each mass is the largest amplitude
among the grid's own wf samples (a sampled estimate, as a user's group-by would take
it; msd-sweep's peak is the exact maximum over all frequencies). Parquet with zstd
level 1, row groups of 2^20 rows.

Usage: python chain_numpy.py GRID.toml OUT.parquet
"""
import math, sys, time
import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
from grid import axis, read

t0 = time.perf_counter()
spec = read(sys.argv[1])
if spec.get("model") != "chain":
    sys.exit(f"{sys.argv[1]}: model = {spec.get('model', 'mechanical')!r}: this peer computes chain grids only")
n = spec["dofs"]
base = spec.get("excitation", "force") == "base"
forced = spec.get("forced_mass", 1) - 1
p = spec["parameters"]
drive = "u0" if base else "f0"
order = [f"m{i}" for i in range(1, n + 1)] + [f"k{i}" for i in range(1, n + 1)] \
    + [f"c{i}" for i in range(1, n + 1)] + [drive, "wf"]
defaults = {drive: 1.0, "wf": 0.0, **{f"c{i}": 0.0 for i in range(1, n + 1)}}
unknown = sorted(set(p) - set(order))
if unknown:
    sys.exit(f"{sys.argv[1]}: parameter(s) {', '.join(unknown)}: this peer knows {', '.join(order)}")
axes = [axis(p.get(a, defaults.get(a))) for a in order]
sizes = [len(a) for a in axes]
nw = sizes[-1]
wf = axes[-1]
systems = math.prod(sizes[:-1])
CLASSES = ["undamped", "underdamped", "critically_damped", "overdamped"]


def system_params(idx):
    """Parameter values of systems idx (mixed radix over all axes but wf)."""
    out, rest = {}, idx.copy()
    for name, a, s in zip(reversed(order[:-1]), reversed(axes[:-1]), reversed(sizes[:-1])):
        out[name] = a[rest % s]
        rest //= s
    return out


def matrices(par, b):
    m = np.stack([par[f"m{i}"] for i in range(1, n + 1)], 1)
    k = np.stack([par[f"k{i}"] for i in range(1, n + 1)], 1)
    c = np.stack([par[f"c{i}"] for i in range(1, n + 1)], 1)
    K = np.zeros((b, n, n)); C = np.zeros((b, n, n))
    for i in range(n):
        K[:, i, i] += k[:, i]; C[:, i, i] += c[:, i]
        if i + 1 < n:
            K[:, i, i] += k[:, i + 1]; C[:, i, i] += c[:, i + 1]
            K[:, i, i + 1] = K[:, i + 1, i] = -k[:, i + 1]
            C[:, i, i + 1] = C[:, i + 1, i] = -c[:, i + 1]
    return m, K, C, k[:, 0], c[:, 0]


def modes(m, K, C):
    """Per mode: wn from (K, M); zeta, wd, class from the state matrix's poles."""
    b = len(m)
    d = 1 / np.sqrt(m)
    wn = np.sqrt(np.clip(np.linalg.eigvalsh(d[:, :, None] * K * d[:, None, :]), 0, None))
    A = np.zeros((b, 2 * n, 2 * n))
    A[:, :n, n:] = np.eye(n)
    A[:, n:, :n] = -K / m[:, :, None]
    A[:, n:, n:] = -C / m[:, :, None]
    lam = np.linalg.eigvals(A)
    zeta = np.empty((b, n)); wd = np.full((b, n), np.nan); cls = np.empty((b, n), dtype=object)
    for s in range(b):
        if not C[s].any():  # no damper: every mode undamped, its poles on the axis
            zeta[s] = 0.0; wd[s] = wn[s]; cls[s] = "undamped"
            continue
        l = lam[s]
        cpx = l[l.imag > 1e-12 * np.abs(l).max()]
        real = np.sort(l[np.abs(l.imag) <= 1e-12 * np.abs(l).max()].real)
        rows = [(abs(x), -x.real / abs(x), abs(x.imag)) for x in cpx]
        for a, bb in zip(real[0::2], real[1::2]):  # real poles paired in order
            w = math.sqrt(a * bb)
            rows.append((w, -(a + bb) / (2 * w), math.nan))
        rows.sort()
        for r, (w, z, q) in enumerate(rows[:n]):
            zeta[s, r] = z; wd[s, r] = q
            cls[s, r] = "undamped" if z == 0 else "critically_damped" if abs(z - 1) <= 1e-9 \
                else "underdamped" if z < 1 else "overdamped"
    return wn, zeta, wd, cls


writer = None
block = max(1, (1 << 20) // nw)
for start in range(0, systems, block):
    idx = np.arange(start, min(systems, start + block))
    b = len(idx)
    par = system_params(idx)
    m, K, C, k1, c1 = matrices(par, b)
    wn, zeta, wd, cls = modes(m, K, C)
    w = wf[None, :, None, None]
    Z = K[:, None] - w**2 * (m[:, None, :, None] * np.eye(n)) + 1j * w * C[:, None]
    F = np.zeros((b, nw, n, 1), dtype=complex)
    amp_in = par[drive][:, None]
    if base:
        F[:, :, 0, 0] = amp_in * (k1[:, None] + 1j * wf[None, :] * c1[:, None])
    else:
        F[:, :, forced, 0] = amp_in
    X = np.linalg.solve(Z, F)[..., 0]  # (b, nw, n)
    amp = np.abs(X)
    cols = {"point": pa.array(((idx[:, None] * nw) + np.arange(nw)[None, :]).ravel().astype(np.uint64))}
    for name in order[:-1]:
        cols[name] = np.repeat(par[name], nw)
    cols["wf"] = np.tile(wf, b)
    for r in range(n):
        cols[f"wn_{r + 1}"] = np.repeat(wn[:, r], nw)
        cols[f"zeta_{r + 1}"] = np.repeat(zeta[:, r], nw)
        cols[f"wd_{r + 1}"] = pa.array(np.repeat(wd[:, r], nw), from_pandas=True)
        cols[f"damping_class_{r + 1}"] = pa.array(np.repeat(cls[:, r], nw)).dictionary_encode()
    for j in range(n):
        a = amp[:, :, j]
        top = a.argmax(1)
        cols[f"peak_amplitude_{j + 1}"] = np.repeat(a.max(1), nw)
        cols[f"resonance_frequency_{j + 1}"] = pa.array(np.repeat(np.where(top > 0, wf[top], np.nan), nw), from_pandas=True)
        cols[f"amplitude_{j + 1}"] = a.ravel()
        lag = -np.angle(X[:, :, j] / amp_in)  # behind the force, or the ground's motion
        cols[f"phase_{j + 1}"] = np.where(lag <= -np.pi, np.pi, lag).ravel()  # in (-pi, pi]
        if base:
            cols[f"transmissibility_{j + 1}"] = (a / np.abs(amp_in)).ravel()
    table = pa.table(cols)
    if writer is None:
        writer = pq.ParquetWriter(sys.argv[2], table.schema, compression="zstd", compression_level=1)
    writer.write_table(table, row_group_size=1 << 20)
writer.close()
print(f"chain numpy wall {time.perf_counter() - t0:.3f}s, {systems * nw} rows")

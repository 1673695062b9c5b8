"""Check that the peers compute the same values as msd-sweep.

Runs msd-sweep and each peer (polars_sweep.py and numba_sweep.py on mechanical
grids, chain_numpy.py on chain grids) on a few small grids written to a temporary
directory, covering every damping class, undamped resonance, f0 = 0, negative f0,
initial conditions, log and step ranges, force and base excitation. Then it
compares, row by row, every column the two files share: the same rows and nulls,
the same infinities, the same strings, and floats within a relative tolerance
(RTOL, or ATOL near zero). The chain peer's peaks are sampled among the grid's wf
values, so for those two columns it checks that the peer's peak is the largest of
msd-sweep's own amplitudes of that system, at the peer's resonance frequency, and
is not above msd-sweep's exact peak; a chain's phase is left out where the mass's
amplitude is rounding noise (an antiresonance, where no phase is defined). It
prints the columns with the largest relative differences for each peer and grid,
and exits 1 on any mismatch.

Usage: benches/compare/check.sh    (builds msd-sweep, the venv PEERS_VENV)
   or: /tmp/peers/bin/python benches/compare/check.py [path/to/msd-sweep]
"""
import os, subprocess, sys, tempfile
import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq

RTOL, ATOL = 1e-9, 1e-12
PEERS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "peers")

GRIDS = {
    # every class (c = 4 is critical for m = 1, k = 4), c = 0 at wf = wn (m = k = 1, wf = 1),
    # f0 = 0 and negative, initial conditions
    "mechanical-classes": """
[parameters]
m = [0.5, 1.0, 2.0]
k = [1.0, 4.0]
c = [0.0, 0.3, 2.0, 4.0, 10.0]
f0 = [0.0, 0.1, -2.0]
y0 = [0.0, 0.1]
v0 = 0.5
wf = { start = 0.0, stop = 3.0, num = 31 }
""",
    "mechanical-ranges": """
[parameters]
m = { start = 0.1, stop = 10.0, num = 5, scale = "log" }
k = { start = 0.5, stop = 2.0, step = 0.5 }
c = { start = 0.0, stop = 1.0, num = 6 }
wf = { start = 0.01, stop = 100.0, num = 41, scale = "log" }
""",
    "chain-force": """
model = "chain"
dofs = 2
excitation = "force"
forced_mass = 1

[parameters]
m1 = 1.0
m2 = [0.05, 0.1]
k1 = 1.0
k2 = [0.05, 0.1]
c1 = [0.0, 0.02]
c2 = [0.0, 0.01, 0.05, 1.0]
f0 = [1.0, -0.5]
wf = { start = 0.0, stop = 2.0, num = 201 }
""",
    "chain8-force": """
model = "chain"
dofs = 8
excitation = "force"
forced_mass = 8

[parameters]
m1 = [1.0, 1.5]
m2 = 1.1
m3 = 1.15
m4 = 1.2
m5 = 1.25
m6 = 1.3
m7 = 1.35
m8 = 1.4
k1 = 1.03
k2 = [1.0, 1.5]
k3 = 1.09
k4 = 1.12
k5 = 1.15
k6 = 1.18
k7 = 1.21
k8 = 1.24
c1 = 0.014
c2 = 0.018
c3 = [0.01, 0.05]
c4 = 0.026
c5 = 0.03
c6 = 0.034
c7 = 0.038
c8 = 0.042
wf = { start = 0.0, stop = 3.0, num = 301 }
""",
    "chain-base": """
model = "chain"
dofs = 3
excitation = "base"

[parameters]
m1 = [1.0, 2.0]
m2 = 1.5
m3 = 0.5
k1 = 10.0
k2 = [5.0, 20.0]
k3 = 2.0
c1 = 0.5
c2 = [0.1, 3.0]
c3 = 0.2
u0 = [0.01, -0.02]
wf = { start = 0.0, stop = 8.0, num = 161 }
""",
}


def floats(col):
    """A float column as (values with nulls as nan, null mask)."""
    col = (col.combine_chunks() if isinstance(col, pa.ChunkedArray) else col).cast(pa.float64())
    return pc.fill_null(col, np.nan).to_numpy(zero_copy_only=False).astype(float), \
        col.is_null().to_numpy(zero_copy_only=False)


def compare(name, a, b, problems, skip=None):
    """Column `name` of msd-sweep (a) against a peer's (b), but for the rows `skip`;
    returns the largest relative difference."""
    if skip is not None:
        keep = pa.array(~skip)
        a, b = a.filter(keep), b.filter(keep)
    if pa.types.is_dictionary(a.type) or pa.types.is_string(a.type):
        sa, sb = a.cast(pa.string()).to_pylist(), b.cast(pa.string()).to_pylist()
        bad = [i for i, (x, y) in enumerate(zip(sa, sb)) if x != y]
        if bad:
            problems.append(f"{name}: {len(bad)} rows differ, first row {bad[0]}: {sa[bad[0]]!r} vs {sb[bad[0]]!r}")
        return 0.0
    x, nx = floats(a)
    y, ny = floats(b)
    bad = np.flatnonzero(nx != ny)
    if len(bad):
        problems.append(f"{name}: null in one file only in {len(bad)} rows, first row {bad[0]}: {x[bad[0]]} vs {y[bad[0]]}")
    inf = np.isinf(x) | np.isinf(y)
    bad = np.flatnonzero(inf & (x != y))
    if len(bad):
        problems.append(f"{name}: infinite in one file only in {len(bad)} rows, first row {bad[0]}: {x[bad[0]]} vs {y[bad[0]]}")
    fin = ~nx & ~ny & ~inf
    diff = np.abs(x[fin] - y[fin])
    scale = np.maximum(np.abs(x[fin]), np.abs(y[fin]))
    bad = np.flatnonzero(diff > RTOL * scale + ATOL)
    if len(bad):
        i = np.flatnonzero(fin)[bad[0]]
        problems.append(f"{name}: {len(bad)} rows beyond the tolerance, first row {i}: {x[i]!r} vs {y[i]!r}")
    big = scale > ATOL / RTOL  # below, ATOL decides
    rel = diff[big] / scale[big]
    return float(rel.max()) if len(rel) else 0.0


def vanishing(amplitude, nw):
    """Rows where a mass's amplitude is rounding noise (below 1e-12 of its system's
    largest): an antiresonance, where the phase is not defined."""
    amp = floats(amplitude)[0].reshape(-1, nw)
    top = np.nanmax(np.where(np.isinf(amp), np.nan, amp), axis=1, keepdims=True)
    return (amp <= 1e-12 * top).ravel()


def sampled_peaks(msd, peer, nw, problems):
    """The chain peer's sampled peaks against msd-sweep's amplitudes and exact peaks."""
    j = 1
    while f"peak_amplitude_{j}" in peer.column_names:
        amp = floats(msd[f"amplitude_{j}"])[0].reshape(-1, nw)
        wf = floats(msd["wf"])[0].reshape(-1, nw)
        top = amp.argmax(1)
        sampled = amp.max(1)
        exact = floats(msd[f"peak_amplitude_{j}"])[0].reshape(-1, nw)[:, 0]
        peak = floats(peer[f"peak_amplitude_{j}"])[0].reshape(-1, nw)[:, 0]
        res, res_null = floats(peer[f"resonance_frequency_{j}"])
        res, res_null = res.reshape(-1, nw)[:, 0], res_null.reshape(-1, nw)[:, 0]
        name = f"peak_amplitude_{j}"
        if not np.allclose(peak, sampled, rtol=RTOL, atol=ATOL):
            problems.append(f"{name}: the peer's peak is not the largest of msd-sweep's amplitudes")
        if np.any(peak > exact * (1 + RTOL) + ATOL):
            problems.append(f"{name}: the peer's sampled peak is above msd-sweep's exact peak")
        at = np.where(res_null, wf[:, 0], res)
        if not np.allclose(at, wf[np.arange(len(top)), top], rtol=RTOL, atol=ATOL):
            problems.append(f"resonance_frequency_{j}: the peer's is not where msd-sweep's amplitudes peak")
        j += 1
    return {f"peak_amplitude_{i}" for i in range(1, j)} | {f"resonance_frequency_{i}" for i in range(1, j)}


def run(args, cwd=None):
    """Run a command; on failure print its stderr and stop."""
    done = subprocess.run(args, cwd=cwd, capture_output=True, text=True)
    if done.returncode:
        sys.exit(f"check: {' '.join(args)} exited {done.returncode}:\n{done.stderr}")


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    binary = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "..", "..", "target", "release", "msd-sweep")
    failed = 0
    with tempfile.TemporaryDirectory() as tmp:
        for label, text in GRIDS.items():
            grid = os.path.join(tmp, f"{label}.toml")
            with open(grid, "w") as f:
                f.write(text)
            ref = os.path.join(tmp, f"{label}-msd.parquet")
            run([binary, grid, "-o", ref])
            msd = pq.read_table(ref)
            chain = 'model = "chain"' in text
            for peer in (["chain_numpy.py"] if chain else ["polars_sweep.py", "numba_sweep.py"]):
                out = os.path.join(tmp, f"{label}-{peer}.parquet")
                run([sys.executable, peer, grid, out], cwd=PEERS)
                got = pq.read_table(out)
                problems = []
                if got.num_rows != msd.num_rows:
                    problems.append(f"{got.num_rows} rows against msd-sweep's {msd.num_rows}")
                shared = [c for c in msd.column_names if c in got.column_names]
                only_msd = [c for c in msd.column_names if c not in got.column_names]
                only_peer = [c for c in got.column_names if c not in msd.column_names]
                sampled = set()
                nw = len(set(msd["wf"].to_pylist()))
                if chain and not problems:
                    sampled = sampled_peaks(msd, got, nw, problems)
                worst, undefined = {}, 0
                if not problems:
                    for c in shared:
                        if c in sampled:
                            continue
                        skip = None
                        if chain and c.startswith("phase_"):
                            skip = vanishing(msd[c.replace("phase", "amplitude")], nw)
                            undefined += int(skip.sum())
                        worst[c] = compare(c, msd[c], got[c], problems, skip)
                print(f"{label} ({msd.num_rows} rows), {peer}: {len(shared)} shared columns"
                      + (f", msd-sweep only: {', '.join(only_msd)}" if only_msd else "")
                      + (f", peer only: {', '.join(only_peer)}" if only_peer else ""))
                if sampled:
                    print(f"  sampled by the peer, checked against msd-sweep's amplitudes: {', '.join(sorted(sampled))}")
                if undefined:
                    print(f"  phases left out where the amplitude vanishes (an antiresonance): {undefined} values")
                if worst:
                    top = sorted(worst.items(), key=lambda kv: -kv[1])[:3]
                    print(f"  largest relative differences (of values above {ATOL / RTOL:g}): "
                          + ", ".join(f"{c} {d:.1e}" for c, d in top))
                for p in problems:
                    print(f"  MISMATCH {p}")
                if only_peer:
                    problems.append("columns msd-sweep does not have")
                failed += bool(problems)
    print("check: all peers agree with msd-sweep" if not failed else f"check: {failed} peer run(s) disagree")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()

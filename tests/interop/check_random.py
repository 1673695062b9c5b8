"""The random group against scipy.linalg.solve_continuous_lyapunov.

Usage: python check_random.py MSD_SWEEP_BINARY SCRATCH_DIR

Sweeps (1) a quarter car on ISO 8608 roads, with damped and undamped
tyres, and (2) a 3-mass force chain, then solves each system's Lyapunov
equation with scipy in coordinates of its own (the quarter car's through
benches/compare/peers/scipy_random.py, the user's loop) and compares
every figure to 1e-9, relative. Then (3) a lightly damped 16-mass chain
(ζ about 0.003), where a float Lyapunov solve itself loses digits, against
the integral evaluated in exact rational arithmetic (Python's fractions:
the chain's exact det(M s² + C s + K) and adjugate, and Åström's
recursion), to 1e-9.
"""
import math, pathlib, subprocess, sys
from fractions import Fraction

import numpy as np
import pyarrow.parquet as pq
from scipy.linalg import solve_continuous_lyapunov

root = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(root / "benches" / "compare" / "peers"))
import scipy_random  # noqa: E402

binary, scratch = sys.argv[1], pathlib.Path(sys.argv[2])


def sweep(name, text):
    grid = scratch / f"{name}.toml"
    grid.write_text(text)
    out = scratch / f"{name}.parquet"
    subprocess.run([binary, str(grid), "-o", str(out)], check=True, capture_output=True)
    return pq.read_table(out).to_pylist()


def rel(got, want):
    return abs(got - want) / abs(want)


worst = 0.0
car = sweep("car", """model = "quarter_car"
[metrics]
groups = ["random"]
[parameters]
ms = [250.0, 480.0]
mu_s = [35.0, 55.0]
ks = [12000.0, 30000.0, 55000.0]
cs = [400.0, 2500.0]
kt = [150000.0, 260000.0]
ct = [0.0, 80.0]
speed = [8.0, 33.0]
[random]
input = "road"
road_class = "D"
duration = 120.0
""")
for row in car:
    want = scipy_random.figures(*(row[k] for k in scipy_random.ORDER), "D", 120.0)
    for name, w in want.items():
        g = row[name]
        if w is None:
            assert g is None, (name, row)
        else:
            worst = max(worst, rel(g, w))

# A 3-mass chain forced at mass 2, in second-order form: M x'' + C x' + K x = e2 w.
m, k, c = [1.5, 0.7, 2.2], [30.0, 12.0, 20.0], [0.4, 0.9, 0.2]
chain = sweep("chain", f"""model = "chain"
dofs = 3
forced_mass = 2
[metrics]
groups = ["random"]
[parameters]
m1 = {m[0]}
m2 = {m[1]}
m3 = {m[2]}
k1 = {k[0]}
k2 = {k[1]}
k3 = {k[2]}
c1 = {c[0]}
c2 = {c[1]}
c3 = {c[2]}
psd = [0.01, 2.0]
""")
def tridiagonal(x):
    n = len(x)
    out = np.zeros((n, n))
    for j in range(n):
        out[j, j] = x[j] + (x[j + 1] if j + 1 < n else 0.0)
        if j + 1 < n:
            out[j, j + 1] = out[j + 1, j] = -x[j + 1]
    return out
M, K, C = np.diag(m), tridiagonal(k), tridiagonal(c)
Minv = np.linalg.inv(M)
A = np.block([[np.zeros((3, 3)), np.eye(3)], [-Minv @ K, -Minv @ C]])
B = np.concatenate([np.zeros(3), Minv @ np.array([0.0, 1.0, 0.0])])
for row in chain:
    P = solve_continuous_lyapunov(A, -2 * math.pi * row["psd"] * np.outer(B, B))
    for j in range(3):
        worst = max(worst, rel(row[f"rms_displacement_{j + 1}"], math.sqrt(P[j, j])))
        worst = max(worst, rel(row[f"rms_velocity_{j + 1}"], math.sqrt(P[3 + j, 3 + j])))
        acc = A[3 + j]
        if j == 1:
            assert row["rms_acceleration_2"] is None  # the white force acts on it
        else:
            worst = max(worst, rel(row[f"rms_acceleration_{j + 1}"], math.sqrt(acc @ P @ acc)))
assert worst <= 1e-9, worst


def pmul(a, b):
    out = [Fraction(0)] * (len(a) + len(b) - 1)
    for i, x in enumerate(a):
        for j, y in enumerate(b):
            out[i + j] += x * y
    return out


def padd(a, b, sign=1):
    out = [Fraction(0)] * max(len(a), len(b))
    for i, x in enumerate(a):
        out[i] += x
    for i, x in enumerate(b):
        out[i] += sign * x
    return out


def exact_chain(m, k, c, forced):
    """D = det(M s² + C s + K) and the force's numerators adj(T)[j][forced],
    low order first, exactly."""
    n = len(m)
    m, k, c = ([Fraction(x) for x in v] for v in (m, k, c))
    link = [[k[i], c[i]] for i in range(n)] + [[Fraction(0)]]
    diag = [padd(padd([0, 0, m[j]], link[j]), link[j + 1]) for j in range(n)]
    theta = [[Fraction(1)]]
    for i in range(n):
        t = pmul(diag[i], theta[i])
        if i > 0:
            t = padd(t, pmul(pmul(link[i], link[i]), theta[i - 1]), -1)
        theta.append(t)
    phi = [None] * (n + 1) + [[Fraction(0)]]
    phi[n] = [Fraction(1)]
    for i in range(n - 1, -1, -1):
        t = pmul(diag[i], phi[i + 1])
        if i < n - 1:
            t = padd(t, pmul(pmul(link[i + 1], link[i + 1]), phi[i + 2]), -1)
        phi[i] = t
    nums = []
    for j in range(n):
        lo, hi = min(j, forced), max(j, forced)
        t = pmul(theta[lo], phi[hi + 1])
        for i in range(lo + 1, hi + 1):
            t = pmul(t, link[i])
        nums.append(t)
    return theta[n], nums


def reduction(d):
    """Åström's reduction of D (high order first), shared by all numerators."""
    a, steps = d[::-1], []
    for k in range(len(a) - 1, 0, -1):
        alpha = a[0] / a[1]
        steps.append((alpha, a))
        a = [a[i + 1] if i % 2 == 0 else a[i + 1] - alpha * (a[i + 2] if i + 2 <= k else 0)
             for i in range(k)]
    return steps


def integral(steps, num):
    """(1/2π) ∫ |N(iω)/D(iω)|² dω, exactly."""
    deg = len(steps)
    b, total = (list(num) + [Fraction(0)] * deg)[:deg][::-1], Fraction(0)
    for alpha, a in steps:
        k = len(a) - 1
        beta = b[0] / a[1]
        total += beta * beta / (2 * alpha)
        b = [b[i] - beta * a[i + 1] if i % 2 == 0 else b[i] for i in range(1, k)]
    return total


worst_exact = 0.0
for forced, tilt in [(6, 0.4)]:
    n = 16
    m = [1.0 + 0.1 * i for i in range(n)]
    k = [100.0 * (1.0 + tilt * (i % 3)) for i in range(n)]
    c = [0.05 * (1.0 + 0.3 * (i % 2)) for i in range(n)]
    text = f'model = "chain"\ndofs = {n}\nforced_mass = {forced}\n[metrics]\ngroups = ["random"]\n[parameters]\npsd = 0.5\n'
    for i in range(n):
        text += f"m{i + 1} = {m[i]!r}\nk{i + 1} = {k[i]!r}\nc{i + 1} = {c[i]!r}\n"
    (row,) = sweep(f"chain16_{forced}", text)
    d, nums = exact_chain(m, k, c, forced - 1)
    steps = reduction(d)
    q = 2 * math.pi * 0.5
    for j in [0, 4, 9, 15]:
        y, v = nums[j], [Fraction(0)] + nums[j]
        sy, sv = (math.sqrt(q * float(integral(steps, p))) for p in (y, v))
        worst_exact = max(worst_exact, rel(row[f"rms_displacement_{j + 1}"], sy))
        worst_exact = max(worst_exact, rel(row[f"rms_velocity_{j + 1}"], sv))
        worst_exact = max(worst_exact, rel(row[f"zero_upcrossing_rate_{j + 1}"], sv / (2 * math.pi * sy)))
        if j != forced - 1:
            sa = math.sqrt(q * float(integral(steps, [Fraction(0)] * 2 + nums[j])))
            worst_exact = max(worst_exact, rel(row[f"rms_acceleration_{j + 1}"], sa))
assert worst_exact <= 1e-9, worst_exact
print(f"scipy agrees: {len(car)} quarter cars and {len(chain)} chains, worst relative difference {worst:.1e}; "
      f"exact arithmetic agrees on a 16-mass chain to {worst_exact:.1e}")

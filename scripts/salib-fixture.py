"""Writes the SALib reference fixtures of src/sensitivity's tests.

The Rust estimators (src/sensitivity/) must agree with SALib's to 1e-10; this
script records what SALib computes, so the tests need no Python:

- sobol_ishigami2.f64: Y of the Ishigami function on SALib's Sobol'-Saltelli
  sample, N = 256, D = 3, second order (2048 values);
- sobol_ishigami1.f64: the same without second order (1280 values);
- morris_x.f64, morris_y.f64: SALib's Morris sample (50 trajectories, D = 3,
  4 levels, in the parameters' own bounds) and Ishigami's Y on it;
- large: no file, Y is regenerated in Rust. N = 2^20 base samples, D = 4, the
  A and B matrices drawn from a SplitMix64 counter hash (the tests' `uniform`)
  and Y = ishigami(x1, x2, x3) + 0.5 x4 x2, to check the sums at scale;
- reference.json: SALib's S1, ST, S2 (upper triangle) and mu, mu_star, sigma.

The .f64 files are little-endian IEEE doubles, row-major.

Usage: python scripts/salib-fixture.py   (SALib 1.6.0, numpy 2.4.6, scipy 1.17.1)
"""
import json
import pathlib

import numpy as np
from SALib.analyze import morris as morris_analyze
from SALib.analyze import sobol as sobol_analyze
from SALib.sample import morris as morris_sample
from SALib.sample import sobol as sobol_sample
from SALib.test_functions import Ishigami

OUT = pathlib.Path(__file__).resolve().parent.parent / "src" / "sensitivity" / "testdata"
PI = np.pi
PROBLEM = {"num_vars": 3, "names": ["x1", "x2", "x3"], "bounds": [[-PI, PI]] * 3}
M64 = np.uint64(0xFFFFFFFFFFFFFFFF)


def splitmix64(x):
    """SplitMix64's finaliser of the counter x (numpy uint64, wrapping)."""
    z = x + np.uint64(0x9E3779B97F4A7C15)
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return z ^ (z >> np.uint64(31))


def uniform(seed, counter):
    """The tests' uniform in [0, 1): 53 bits of splitmix64(seed ^ splitmix64(counter))."""
    h = splitmix64(np.uint64(seed) ^ splitmix64(counter))
    return (h >> np.uint64(11)).astype(np.float64) * 2.0**-53


def large_y(n, d, seed):
    """Y of the large case in SALib's row order: per base sample i the rows
    A, AB_1..AB_d, BA_1..BA_d, B (A_ij: counter 2(i d + j), B_ij: + 1)."""
    i = np.arange(n, dtype=np.uint64)[:, None]
    j = np.arange(d, dtype=np.uint64)[None, :]
    c = (i * np.uint64(d) + j) * np.uint64(2)
    a = uniform(seed, c) * (2.0 * PI) - PI
    b = uniform(seed, c + np.uint64(1)) * (2.0 * PI) - PI
    rows = [a]
    for k in range(d):
        ab = a.copy()
        ab[:, k] = b[:, k]
        rows.append(ab)
    for k in range(d):
        ba = b.copy()
        ba[:, k] = a[:, k]
        rows.append(ba)
    rows.append(b)
    x = np.stack(rows, axis=1).reshape(-1, d)
    x1, x2, x3, x4 = x[:, 0], x[:, 1], x[:, 2], x[:, 3]
    s2 = np.sin(x2)
    return np.sin(x1) + 7.0 * s2 * s2 + 0.1 * (x3 * x3) * (x3 * x3) * np.sin(x1) + 0.5 * x4 * x2


def sobol_ref(y, d, second):
    s = sobol_analyze.analyze({"num_vars": d, "names": [f"x{i}" for i in range(d)],
                               "bounds": [[0, 1]] * d}, y,
                              calc_second_order=second, num_resamples=2, seed=1)
    ref = {"S1": s["S1"].tolist(), "ST": s["ST"].tolist()}
    if second:
        ref["S2"] = [[j, k, float(s["S2"][j, k])] for j in range(d) for k in range(j + 1, d)]
    return ref


def main():
    OUT.mkdir(parents=True, exist_ok=True)
    ref = {}
    x2 = sobol_sample.sample(PROBLEM, 256, calc_second_order=True, seed=7)
    y2 = Ishigami.evaluate(x2)
    y2.astype("<f8").tofile(OUT / "sobol_ishigami2.f64")
    ref["sobol_ishigami2"] = sobol_ref(y2, 3, True)

    x1 = sobol_sample.sample(PROBLEM, 256, calc_second_order=False, seed=7)
    y1 = Ishigami.evaluate(x1)
    y1.astype("<f8").tofile(OUT / "sobol_ishigami1.f64")
    ref["sobol_ishigami1"] = sobol_ref(y1, 3, False)

    xm = morris_sample.sample(PROBLEM, 50, num_levels=4, seed=11)
    ym = Ishigami.evaluate(xm)
    xm.astype("<f8").tofile(OUT / "morris_x.f64")
    ym.astype("<f8").tofile(OUT / "morris_y.f64")
    m = morris_analyze.analyze(PROBLEM, xm, ym, num_resamples=10, num_levels=4, seed=1)
    ref["morris_ishigami"] = {"delta": 4 / (2 * (4 - 1)), "mu": list(map(float, m["mu"])),
                              "mu_star": list(map(float, m["mu_star"])),
                              "sigma": list(map(float, m["sigma"]))}

    yl = large_y(1 << 20, 4, 2024)
    ref["sobol_large"] = {"n": 1 << 20, "dims": 4, "seed": 2024, **sobol_ref(yl, 4, True)}

    (OUT / "reference.json").write_text(json.dumps(ref, indent=1) + "\n")


if __name__ == "__main__":
    main()

"""Sobol' indices of the mass-spring-damper the way a user writes it today with SALib.

SALib's Saltelli (Sobol' sequence) sample of D = 4 uniform parameters, m in [0.5, 2],
k in [0.5, 2], c in [0.05, 0.5] and f0 in [0.05, 0.2], second order, N base samples
(N (2D + 2) model runs); msd-sweep's closed forms in numpy; then
`SALib.analyze.sobol.analyze` with 100 resamples, once per output: `peak_amplitude`
(|f0| / (k 2 zeta sqrt(1 - zeta^2)) when zeta^2 < 1/2, else |f0| / k; 0 when f0 = 0;
zeta = c / (2 sqrt(k m))), and with `--wf NUM` also `amplitude` =
|f0| / sqrt((k - m wf^2)^2 + (c wf)^2) at each of NUM forcing frequencies
linspace(0.5, 1.5, NUM), one analysis per frequency, as msd-sweep will do per wf.

Prints the wall time of each stage (sample, model, analyze) and the total, and the
S1 and ST of peak_amplitude, so that a run can be compared with msd-sweep's.

Usage: python salib_pipeline.py [--n 65536] [--wf NUM] [--seed 1]
"""
import argparse
import time

import numpy as np
from SALib.analyze import sobol as sobol_analyze
from SALib.sample import sobol as sobol_sample

PROBLEM = {
    "num_vars": 4,
    "names": ["m", "k", "c", "f0"],
    "bounds": [[0.5, 2.0], [0.5, 2.0], [0.05, 0.5], [0.05, 0.2]],
}

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--n", type=int, default=65536, help="base samples N (a power of 2)")
parser.add_argument("--wf", type=int, default=0, metavar="NUM",
                    help="forcing frequencies of the amplitude output (0: none)")
parser.add_argument("--seed", type=int, default=1, help="seed of the sample and the bootstrap")
args = parser.parse_args()

t0 = time.perf_counter()
x = sobol_sample.sample(PROBLEM, args.n, calc_second_order=True, seed=args.seed)
t1 = time.perf_counter()

m, k, c, f0 = x.T
zeta = c / (2 * np.sqrt(k * m))
with np.errstate(divide="ignore", invalid="ignore"):
    peak = np.where(zeta**2 < 0.5,
                    np.abs(f0) / (k * 2 * zeta * np.sqrt(1 - zeta**2)),
                    np.abs(f0) / k)
peak = np.where(f0 == 0, 0.0, peak)
outputs = [("peak_amplitude", peak)]
if args.wf > 0:
    wf = np.linspace(0.5, 1.5, args.wf)
    amplitude = np.abs(f0)[:, None] / np.sqrt(
        (k[:, None] - m[:, None] * wf**2) ** 2 + (c[:, None] * wf) ** 2)
    outputs += [(f"amplitude[wf={w:.6g}]", amplitude[:, i]) for i, w in enumerate(wf)]
t2 = time.perf_counter()

results = [(name, sobol_analyze.analyze(PROBLEM, np.ascontiguousarray(y), calc_second_order=True,
                                        num_resamples=100, seed=args.seed))
           for name, y in outputs]
t3 = time.perf_counter()

print(f"N = {args.n}, D = 4, {x.shape[0]} model runs, {len(outputs)} output(s)")
print(f"sample   {t1 - t0:8.3f} s")
print(f"model    {t2 - t1:8.3f} s")
print(f"analyze  {t3 - t2:8.3f} s")
print(f"total    {t3 - t0:8.3f} s")
name, s = results[0]
print(f"{name}:")
for j, p in enumerate(PROBLEM["names"]):
    print(f"  {p:3s} S1 = {s['S1'][j]: .6f} ± {s['S1_conf'][j]:.6f}"
          f"   ST = {s['ST'][j]: .6f} ± {s['ST_conf'][j]:.6f}")

"""Read an msd-sweep grid file and expand its axes, as the peers need them.

`axis(value)` turns a parameter's value (a number, a list, or a range table with
`num`, optionally `scale = "log"`, or `step`) into a numpy array; `load(path)` gives
the mechanical model's axes m, k, c, f0, y0, v0, wf in the row order of msd-sweep
(slowest to fastest), with the defaults of an omitted parameter.

Run alone, it prints the axes' lengths and the row count:
    python grid.py GRID.toml
"""
import math, sys, tomllib
import numpy as np

ORDER = ["m", "k", "c", "f0", "y0", "v0", "wf"]  # slowest to fastest
DEFAULTS = {"f0": 1.0, "y0": 0.0, "v0": 0.0, "wf": 0.0}


def axis(v):
    """The values of one parameter: a number, a list or a range table."""
    if isinstance(v, (int, float)):
        return np.array([float(v)])
    if isinstance(v, list):
        return np.array([float(x) for x in v])
    if "num" in v:
        if v.get("scale") == "log":
            return np.geomspace(v["start"], v["stop"], v["num"])
        return np.linspace(v["start"], v["stop"], v["num"])
    n = math.floor((v["stop"] - v["start"]) / v["step"] * (1 + 1e-9)) + 1
    return v["start"] + v["step"] * np.arange(n)


def read(path):
    """The grid file as a dict."""
    with open(path, "rb") as f:
        return tomllib.load(f)


def load(path):
    """The mechanical grid's axes by name, in ORDER."""
    spec = read(path)
    model = spec.get("model", "mechanical")
    if model != "mechanical":
        sys.exit(f"{path}: model = {model!r}: this peer computes the mechanical model only")
    p = spec["parameters"]
    unknown = sorted(set(p) - set(ORDER))
    if unknown:
        sys.exit(f"{path}: parameter(s) {', '.join(unknown)}: this peer knows {', '.join(ORDER)}")
    return {name: axis(p.get(name, DEFAULTS.get(name))) for name in ORDER}


if __name__ == "__main__":
    axes = load(sys.argv[1])
    print({k: len(v) for k, v in axes.items()}, "rows:", math.prod(len(v) for v in axes.values()))

#!/usr/bin/env bash
# Side-by-side end-to-end comparison against the peers in ../shared/peers:
# msd-sweep (2 threads; 1 compute thread, whose file writes still overlap on
# the second core; and everything pinned to one core), the polars peer and the
# numba peer on the same grid, alternating in one hyperfine run, then the ratios.
#
# Usage: benches/compare/run.sh [GRID] [RUNS]
#   GRID defaults to ../shared/peers/bench16m.toml, RUNS to 5.
# Needs hyperfine (Debian package) and a peers venv; PEERS_VENV (default
# /tmp/peers) is created with numpy, polars, pyarrow and numba when missing.
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
peers=${PEERS_DIR:-$here/../shared/peers}
grid=$(realpath "${1:-$peers/bench16m.toml}")
runs=${2:-5}
venv=${PEERS_VENV:-/tmp/peers}
out=${COMPARE_OUT:-$(mktemp -d)}
mkdir -p "$out"

command -v hyperfine >/dev/null || { echo "hyperfine is needed: apt-get install hyperfine" >&2; exit 1; }
[ -x "$venv/bin/python" ] || { python3 -m venv "$venv" && "$venv/bin/pip" install -q numpy polars pyarrow numba; }
(cd "$here" && cargo build --release --locked -q)
bin=$here/target/release/msd-sweep

cd "$peers"
hyperfine -N -w 1 -r "$runs" --export-json "$out/compare.json" \
  -n msd-sweep "$bin $grid -o $out/msd.parquet --overwrite" \
  -n msd-sweep-1-thread "$bin $grid -o $out/msd1.parquet --overwrite --threads 1" \
  -n msd-sweep-1-core "taskset -c 0 $bin $grid -o $out/msd1c.parquet --overwrite --threads 1" \
  -n polars "$venv/bin/python polars_sweep.py $grid $out/polars.parquet" \
  -n numba "$venv/bin/python numba_sweep.py $grid $out/numba.parquet"

python3 - "$out/compare.json" <<'PY'
import json, sys
r = {x["command"]: x for x in json.load(open(sys.argv[1]))["results"]}
base = r["msd-sweep"]["mean"]
print(f"\nmean wall time, {len(r['msd-sweep']['times'])} runs each (ratios of means):")
for name, x in r.items():
    print(f"  {name:<20} {x['mean']:7.3f} s  ± {x['stddev']:.3f}   {x['mean'] / base:5.2f}x msd-sweep's time")
print(f"  scaling 2 threads vs 1: {r['msd-sweep-1-thread']['mean'] / base:.2f}x, "
      f"2 cores vs 1 core: {r['msd-sweep-1-core']['mean'] / base:.2f}x")
PY
ls -l "$out"/*.parquet

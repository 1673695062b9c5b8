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
base, base_med = r["msd-sweep"]["mean"], r["msd-sweep"]["median"]
print(f"\nwall time, {len(r['msd-sweep']['times'])} runs each (ratios to msd-sweep's time):")
print(f"  {'':<20} {'mean':>8} {'± sd':>8} {'median':>8} {'mean x':>7} {'median x':>8}")
for name, x in r.items():
    print(f"  {name:<20} {x['mean']:7.3f}s {x['stddev']:7.3f}s {x['median']:7.3f}s "
          f"{x['mean'] / base:6.2f}x {x['median'] / base_med:7.2f}x")
for other in ("msd-sweep-1-thread", "msd-sweep-1-core"):
    print(f"  scaling, 2 threads vs {other}: {r[other]['mean'] / base:.2f}x of means, "
          f"{r[other]['median'] / base_med:.2f}x of medians")
PY
ls -l "$out"/*.parquet

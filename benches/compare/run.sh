#!/usr/bin/env bash
# Side-by-side end-to-end comparison of msd-sweep with the peers in peers/,
# in one hyperfine run (each command's runs in turn), then the ratios:
# msd-sweep (2 threads; 1 compute thread, whose file writes still overlap on
# the second core; everything pinned to one core; and 2 threads replacing an
# existing output), the peers on the same grid (polars_sweep.py and
# numba_sweep.py for a mechanical grid, chain_numpy.py for a chain grid), and
# the disk floor: `dd` writing as many bytes as msd-sweep's output (O_DIRECT,
# fsync), the disk's own time for the file, the floor of any writer.
#
# Every run starts with its output removed (hyperfine --prepare), except the
# replacing one: on ext4 mounted with `discard`, freeing an old 600 MB file
# takes about 0.1 s, which the program that replaces it pays (in a rename, or
# in the truncating open of the peers), whatever it does.
#
# Usage: benches/compare/run.sh [GRID] [RUNS]
#   GRID is a grid file, or the name of one kept here: bench16m (the default)
#   or chain16m in peers/, chain8 or chain2-systems beside this script. The
#   peers write the system and response groups; a grid that selects other
#   metric groups (chain2-systems) runs msd-sweep alone. RUNS defaults to 5.
# Needs hyperfine (Debian package) and a peers venv: PEERS_VENV (default
# /tmp/peers) is created from peers/requirements.txt when missing.
# COMPARE_OUT (default a new temporary directory) is where the outputs go.
set -euo pipefail
. "$(dirname "$0")/setup.sh"
grid=${1:-bench16m}
for dir in "$peers" "$compare"; do
    [ -f "$grid" ] || [ ! -f "$dir/$grid.toml" ] || grid=$dir/$grid.toml
done
[ -f "$grid" ] || { echo "run.sh: no grid file $grid (nor bench16m, chain16m, chain8, chain2-systems)" >&2; exit 64; }
grid=$(realpath "$grid")
runs=${2:-5}
setup_tools

# The peers for the grid's model, when it asks for what they compute.
kind=$("$venv/bin/python" - "$grid" <<'PY'
import sys, tomllib
spec = tomllib.load(open(sys.argv[1], "rb"))
groups = spec.get("metrics", {}).get("groups", ["system", "response"])
model = spec.get("model", "mechanical")
print(model if sorted(groups) == ["response", "system"] else f"{model}, groups {groups}")
PY
)
py=$venv/bin/python
case "$kind" in
    mechanical) peer_cmds=(polars "$py polars_sweep.py $grid $out/polars.parquet"
                           numba "$py numba_sweep.py $grid $out/numba.parquet") ;;
    chain) peer_cmds=(chain-numpy "$py chain_numpy.py $grid $out/chain-numpy.parquet") ;;
    *) peer_cmds=(); echo "run.sh: no peer computes $kind: msd-sweep alone" >&2 ;;
esac

# One run first, for the output's size (the disk floor writes as many bytes).
"$bin" "$grid" -o "$out/msd.parquet" --overwrite
mib=$(( ($(stat -c %s "$out/msd.parquet") + (1 << 20) - 1) >> 20 ))
# Direct I/O where the file system has it (tmpfs has not).
direct=oflag=direct
dd if=/dev/zero of="$out/floor.bin" bs=1M count=1 $direct status=none 2>/dev/null || direct=
rm -f "$out/floor.bin"

args=()
for ((i = 0; i < ${#peer_cmds[@]}; i += 2)); do
    args+=(--prepare "rm -f $out/${peer_cmds[i]}.parquet" -n "${peer_cmds[i]}" "${peer_cmds[i + 1]}")
done
cd "$peers"
hyperfine -N -w 1 -r "$runs" --export-json "$out/compare.json" \
  --prepare "rm -f $out/msd.parquet" \
  -n msd-sweep "$bin $grid -o $out/msd.parquet" \
  --prepare "rm -f $out/msd1.parquet" \
  -n msd-sweep-1-thread "$bin $grid -o $out/msd1.parquet --threads 1" \
  --prepare "rm -f $out/msd1c.parquet" \
  -n msd-sweep-1-core "taskset -c 0 $bin $grid -o $out/msd1c.parquet --threads 1" \
  --prepare "true" \
  -n msd-sweep-replacing "$bin $grid -o $out/msdr.parquet --overwrite" \
  "${args[@]}" \
  --prepare "rm -f $out/floor.bin" \
  -n disk-floor "dd if=/dev/zero of=$out/floor.bin bs=1M count=$mib $direct conv=fsync status=none"

python3 - "$out/compare.json" "$grid" <<'PY'
import json, sys
r = {x["command"]: x for x in json.load(open(sys.argv[1]))["results"]}
base, base_med = r["msd-sweep"]["mean"], r["msd-sweep"]["median"]
print(f"\n{sys.argv[2]}: wall time, {len(r['msd-sweep']['times'])} runs each (ratios to msd-sweep's time):")
print(f"  {'':<20} {'mean':>8} {'± sd':>8} {'median':>8} {'mean x':>7} {'median x':>8}")
for name, x in r.items():
    print(f"  {name:<20} {x['mean']:7.3f}s {x['stddev']:7.3f}s {x['median']:7.3f}s "
          f"{x['mean'] / base:6.2f}x {x['median'] / base_med:7.2f}x")
for other in ("msd-sweep-1-thread", "msd-sweep-1-core"):
    print(f"  scaling, 2 threads vs {other}: {r[other]['mean'] / base:.2f}x of means, "
          f"{r[other]['median'] / base_med:.2f}x of medians")
floor = r["disk-floor"]
print(f"  msd-sweep takes {base / floor['mean']:.2f}x the disk's time for its file "
      f"({base_med / floor['median']:.2f}x of medians)")
PY
ls -l "$out"/*.parquet

#!/usr/bin/env bash
# The sensitivity analysis a user writes today against msd-sweep's, in one
# hyperfine run: peers/salib_pipeline.py (SALib's Saltelli sample of m, k,
# c and f0, the closed forms in numpy, SALib.analyze.sobol with 100
# resamples) against `msd-sweep peers/sensitivity65k.toml` followed by
# `msd-sweep sensitivity` on its output (100 resamples), N = 2^16, second
# order, the output peak_amplitude. Then each one's peak RSS, and the same
# pair at N = 2^20 for msd-sweep's memory.
#
# Usage: benches/compare/sensitivity.sh [RUNS]   (RUNS defaults to 3)
# Needs hyperfine and the peers venv (PEERS_VENV, default /tmp/peers, made
# from peers/requirements.txt when missing); COMPARE_OUT is where the
# outputs go (default a new temporary directory).
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
peers=$here/benches/compare/peers
runs=${1:-3}
venv=${PEERS_VENV:-/tmp/peers}
out=${COMPARE_OUT:-$(mktemp -d)}
mkdir -p "$out"
command -v hyperfine >/dev/null || { echo "hyperfine is needed: apt-get install hyperfine" >&2; exit 1; }
[ -x "$venv/bin/python" ] || { python3 -m venv "$venv" && "$venv/bin/pip" install -q -r "$peers/requirements.txt"; }
(cd "$here" && cargo build --release --locked -q)
target=${CARGO_TARGET_DIR:-target}
case "$target" in /*) ;; *) target=$here/$target ;; esac
bin=$target/release/msd-sweep
ours="sh -c '$bin $peers/sensitivity65k.toml -o $out/s.parquet --overwrite 2>/dev/null && $bin sensitivity $out/s.parquet --y peak_amplitude >/dev/null'"
cd "$peers"
hyperfine -N -w 1 -r "$runs" --export-json "$out/sensitivity.json" \
    -n msd-sweep "$ours" \
    -n salib "$venv/bin/python salib_pipeline.py --n 65536"
for cmd in msd-sweep salib; do
    case $cmd in
        msd-sweep) c=("sh" "-c" "$bin $peers/sensitivity65k.toml -o $out/s.parquet --overwrite 2>/dev/null && $bin sensitivity $out/s.parquet --y peak_amplitude >/dev/null") ;;
        salib) c=("$venv/bin/python" salib_pipeline.py --n 65536) ;;
    esac
    /usr/bin/time -f "$cmd peak RSS: %M kB" "${c[@]}" >/dev/null
done
# N = 2^20: msd-sweep's sweep and sensitivity, each one's peak RSS.
sed 's/^samples = 65536$/samples = 1048576/' sensitivity65k.toml > "$out/sensitivity1m.toml"
/usr/bin/time -f "msd-sweep N = 2^20 sweep: %e s, peak RSS %M kB" \
    "$bin" "$out/sensitivity1m.toml" -o "$out/s1m.parquet" --overwrite 2>&1 | grep -v wrote
/usr/bin/time -f "msd-sweep N = 2^20 sensitivity: %e s, peak RSS %M kB" \
    "$bin" sensitivity "$out/s1m.parquet" --y peak_amplitude >/dev/null

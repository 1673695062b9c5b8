#!/usr/bin/env bash
# The sensitivity analysis a user writes today against msd-sweep's, in one
# hyperfine run: peers/salib_pipeline.py (SALib's Saltelli sample of m, k,
# c and f0, the closed forms in numpy, SALib.analyze.sobol with 100
# resamples) against `msd-sweep peers/sensitivity65k.toml` followed by
# `msd-sweep sensitivity` on its output (100 resamples), N = 2^16, second
# order, the output peak_amplitude. Then each one's peak RSS, and msd-sweep's
# sweep and analysis at N = 2^20, for its memory.
#
# Usage: benches/compare/sensitivity.sh [RUNS]   (RUNS defaults to 3)
# Needs hyperfine and the peers venv (see setup.sh).
set -euo pipefail
. "$(dirname "$0")/setup.sh"
runs=${1:-3}
setup_tools
ours="$bin $peers/sensitivity65k.toml -o $out/s.parquet --overwrite 2>/dev/null && $bin sensitivity $out/s.parquet --y peak_amplitude >/dev/null"
theirs="$venv/bin/python salib_pipeline.py --n 65536"
cd "$peers"
hyperfine -N -w 1 -r "$runs" --export-json "$out/sensitivity.json" \
    -n msd-sweep "sh -c '$ours'" -n salib "$theirs"
/usr/bin/time -f "msd-sweep peak RSS: %M kB" sh -c "$ours"
/usr/bin/time -f "salib peak RSS: %M kB" $theirs >/dev/null
# N = 2^20: msd-sweep's sweep and sensitivity, each one's peak RSS.
sed 's/^samples = 65536$/samples = 1048576/' sensitivity65k.toml > "$out/sensitivity1m.toml"
/usr/bin/time -f "msd-sweep N = 2^20 sweep: %e s, peak RSS %M kB" \
    "$bin" "$out/sensitivity1m.toml" -o "$out/s1m.parquet" --overwrite 2>&1 | grep -v wrote
/usr/bin/time -f "msd-sweep N = 2^20 sensitivity: %e s, peak RSS %M kB" \
    "$bin" sensitivity "$out/s1m.parquet" --y peak_amplitude >/dev/null

#!/usr/bin/env bash
# Check that the peers in peers/ compute the same values as msd-sweep: builds
# msd-sweep in release and runs check.py (small grids, every shared column
# compared with a relative tolerance; see its header). Exits 1 on a mismatch.
#
# Usage: benches/compare/check.sh
# PEERS_VENV (default /tmp/peers) is created from peers/requirements.txt when
# missing.
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
venv=${PEERS_VENV:-/tmp/peers}
[ -x "$venv/bin/python" ] || { python3 -m venv "$venv" &&
    "$venv/bin/pip" install -q -r "$here/benches/compare/peers/requirements.txt"; }
(cd "$here" && cargo build --release --locked -q)
target=${CARGO_TARGET_DIR:-target}
case "$target" in /*) ;; *) target=$here/$target ;; esac
exec "$venv/bin/python" "$here/benches/compare/check.py" "$target/release/msd-sweep"

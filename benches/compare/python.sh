#!/usr/bin/env bash
# The Python package against its peers, in one run (benches/compare/python.py):
# evaluate(bench16m) against polars in memory, cube(bench16m) against the
# numba kernel, and the cost of a one-row call. Builds the package in
# release into the peers' venv (PEERS_VENV, default /tmp/peers).
set -euo pipefail
source "$(dirname "$0")/setup.sh"
[ -x "$venv/bin/python" ] || { python3 -m venv "$venv" && "$venv/bin/pip" install -q -r "$peers/requirements.txt"; }
"$venv/bin/pip" install -q "maturin==1.16.0"
(cd "$here/python" && VIRTUAL_ENV="$venv" "$venv/bin/maturin" develop --release --locked --quiet >&2)
"$venv/bin/python" "$compare/python.py"

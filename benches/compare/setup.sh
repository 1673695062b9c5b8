# Sourced by run.sh and sensitivity.sh: the paths they share, and
# `setup_tools`, which checks for hyperfine, makes the peers' venv when it is
# missing (PEERS_VENV, default /tmp/peers, from peers/requirements.txt) and
# builds msd-sweep in release, setting `bin`. COMPARE_OUT (default a new
# temporary directory) is where the outputs go, as `out`.
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
compare=$here/benches/compare
peers=$compare/peers
venv=${PEERS_VENV:-/tmp/peers}

setup_tools() {
    out=${COMPARE_OUT:-$(mktemp -d)}
    mkdir -p "$out"
    command -v hyperfine >/dev/null || { echo "hyperfine is needed: apt-get install hyperfine" >&2; exit 1; }
    [ -x "$venv/bin/python" ] || { python3 -m venv "$venv" && "$venv/bin/pip" install -q -r "$peers/requirements.txt"; }
    (cd "$here" && cargo build --release --locked -q)
    # Where cargo put it: CARGO_TARGET_DIR (relative to the repository, as
    # cargo takes it there) or target/.
    local target=${CARGO_TARGET_DIR:-target}
    case "$target" in /*) ;; *) target=$here/$target ;; esac
    bin=$target/release/msd-sweep
}

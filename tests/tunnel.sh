#!/usr/bin/env bash
# The network path (issue 20): builds cik-tunnel with its `tunnel` feature (Zenoh: minutes to
# build, so the default build and tests/run.sh's first steps stay without it), lints it, runs
# the end-to-end tests between two iceoryx2 domains (Rust; Python when the venv has collisionik)
# and a short `cik-bench ipc --tunnel`. tests/run.sh calls it last (with
# CIK_TUNNEL_REQUIRE_PYTHON=1: the Python test must run); it also runs on its own.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
target="${CARGO_TARGET_DIR:-$root/target}"
venv="${CIK_VENV:-$root/.venv}"

step() { printf '\n==> %s\n' "$*"; }

step "release binaries with the tunnel (cargo build --release -p cik-tunnel --features tunnel)"
started=$(date +%s)
cargo build --release -p cik-service -p cik-bench
cargo build --release -p cik-tunnel --features tunnel
echo "cik-tunnel built in $(( $(date +%s) - started )) s"
export CIK_SERVICE_BIN="$target/release/cik-service"
export CIK_TUNNEL_BIN="$target/release/cik-tunnel"

step "cargo clippy -p cik-tunnel --features tunnel -D warnings"
cargo clippy -p cik-tunnel --features tunnel --all-targets -- -D warnings

step "cargo test: a client in another domain through the tunnel"
cargo test -p cik-tests --features tunnel --test tunnel

step "python: collisionik.Client(remote=True) and ViewStream through the tunnel"
if [ -x "$venv/bin/python" ] && "$venv/bin/python" -c 'import collisionik' 2>/dev/null; then
    "$venv/bin/python" tests/tunnel_client.py
elif [ "${CIK_TUNNEL_REQUIRE_PYTHON:-0}" = 1 ]; then
    echo "collisionik is not installed in $venv"; exit 1
else
    echo "skipped: collisionik is not installed in $venv (tests/run.sh installs it)"
fi

step "cik-bench ipc --tunnel, 5 s"
mkdir -p target
"$target/release/cik-bench" ipc --tunnel --seconds 5 --json > target/ipc-tunnel.json
python3 - target/ipc-tunnel.json <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
e = d["end_to_end_us"]
print("through the tunnel: goal to solution p50 %.0f us, p99 %.0f us; lost goals %d, timeouts %d"
      % (e["p50"], e["p99"], d["service"]["lost_goals"], d["timeouts"]))
sys.exit(0 if d["round_trips_measured"] > 0 else 1)
PY

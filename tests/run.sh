#!/usr/bin/env bash
# The single test command: lint, build, every Rust test, and the Python-side checks.
# Installs what it needs itself (a venv in .venv, Python packages from PyPI).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
venv="${CIK_VENV:-$root/.venv}"
target="${CARGO_TARGET_DIR:-$root/target}"

step() { printf '\n==> %s\n' "$*"; }

step "python venv ($venv)"
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
fi
"$venv/bin/python" -m pip install --quiet --upgrade pip
"$venv/bin/python" -m pip install --quiet -r tests/python/requirements.txt maturin mypy playwright

# The live view's browser test drives Debian's Chromium (never a downloaded browser).
if [ ! -x "${CIK_CHROMIUM:-/usr/bin/chromium}" ]; then
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
        apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium fonts-dejavu-core
    else
        echo "Chromium is missing: apt install chromium (the live view's browser test needs it)"; exit 1
    fi
fi

# Vendor robot descriptions with collision meshes and SRDFs (example-robot-data, from PyPI):
# the Rust tests that load them find them here and fail, not skip, when they are missing.
CIK_EXAMPLE_ROBOT_DATA="$("$venv/bin/python" -c 'import cmeel, pathlib; print(pathlib.Path(cmeel.__file__).parents[1] / "cmeel.prefix/share/example-robot-data")' 2>/dev/null || true)"
if [ ! -d "$CIK_EXAMPLE_ROBOT_DATA/robots/ur_description" ]; then
    CIK_EXAMPLE_ROBOT_DATA="$(find "$venv" -type d -path '*share/example-robot-data' | head -n 1)"
fi
test -d "$CIK_EXAMPLE_ROBOT_DATA/robots/ur_description" || { echo "example-robot-data not found in $venv"; exit 1; }
export CIK_EXAMPLE_ROBOT_DATA CIK_REQUIRE_EXAMPLE_ROBOT_DATA=1
echo "example-robot-data: $CIK_EXAMPLE_ROBOT_DATA"

step "cargo fmt --check"
cargo fmt --all -- --check

step "cargo clippy -D warnings"
cargo clippy --workspace --all-targets -- -D warnings

step "cargo doc"
RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps --quiet

step "release binaries (the end-to-end tests run the real cik-service)"
cargo build --release -p cik-bench -p cik-service
export CIK_BENCH="$target/release/cik-bench"
export CIK_SERVICE_BIN="$target/release/cik-service"

step "cargo test"
cargo test --workspace

step "benchmark smoke runs"
"$CIK_BENCH" fk --robot ur5 --calls 20000 --json > /dev/null
"$CIK_BENCH" solve --robot ur5 --scene spheres4 --period 400 --instants 400 --json > /dev/null
# Scene clouds: fails unless every input point lies inside a part.
"$CIK_BENCH" scene-cloud --clouds 2 --points 100000 --grid-m 0.02 --json > /dev/null
# Pick problems in cluttered cells, with and without the escape: fails on any collision.
mkdir -p target
"$CIK_BENCH" escape --problems 2 --json > target/escape-cells-smoke.json
"$venv/bin/python" - target/escape-cells-smoke.json <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
bad = []
for robot in d["robots"]:
    for cell in robot["cells"]:
        for condition in ("CIK", "CIK+E"):
            s = cell[condition]
            print(robot["robot"], cell["cell"], condition, "reached", s["reached"], "of", s["problems"])
            if s["env_collisions"] + s["self_collisions"]:
                bad.append((cell["cell"], condition, s["env_collisions"], s["self_collisions"]))
print("collisions in the escape cells:", bad or "none")
sys.exit(1 if bad else 0)
PY
# The solve time beside a planning thread (figures only; never asserted).
"$CIK_BENCH" escape --load-s 2 --block-s 0.5 --json > /dev/null
# The same through the real service (its cik-escape thread; fails if it never planned).
"$CIK_BENCH" escape --load-s 12 --block-s 3 --service --json > /dev/null

step "the live demo (README command 1), 3 s"
cargo run --release --quiet -p cik-client --example live_demo -- --seconds 3

step "soak: 30 s at 1 kHz (fails on RSS growth > 1 MiB after warm-up or a lost goal)"
mkdir -p target/soak
"$CIK_BENCH" soak --robot ur5 --rate-hz 1000 --seconds 30 --plots target/soak --json > target/soak/soak-30s.json
test -s target/soak/soak-latency-histogram.svg && test -s target/soak/soak-rss.svg
"$venv/bin/python" - target/soak/soak-30s.json <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
print("RSS growth after warm-up:", d["rss_kib"]["growth_after_warmup"], "KiB;",
      "goals sent/answered/superseded:", d["goals"]["sent"], d["goals"]["answered"],
      d["goals"]["superseded"], "; overruns:", d["loop"]["overruns"],
      "; latency p99:", round(d["latency_us"]["p99"]), "us")
PY

step "paper experiments, quick mode (one robot, one run per task and condition)"
# A small goal file in the reference format (t;x,y,z;qw,qx,qy,qz): 2 s of a 5 cm circle.
"$venv/bin/python" - > target/circle.anim <<'PY'
import math
for k in range(200):
    a = 2 * math.pi * k / 200
    print(f"{k * 0.01:.2f};{0.05 * math.sin(a)},{0.05 * (1 - math.cos(a))},0.0;1.0,0.0,0.0,0.0")
PY
"$CIK_BENCH" paper --quick --out target/paper-quick --animation target/circle.anim
test -s target/paper-quick/animation/animation-circle.anim.json
"$venv/bin/python" - target/paper-quick <<'PY'
import json, pathlib, sys
bad = []
for f in sorted(pathlib.Path(sys.argv[1], "exp1").glob("*.json")):
    for r in json.loads(f.read_text())["runs"]:
        m = r["measures"]
        if r["condition"] == "CIK" and m["env_collisions"] + m["self_collisions"] + m["singularities"]:
            bad.append((f.name, m["env_collisions"], m["self_collisions"], m["singularities"]))
# Experiment 2 (the table through the path's centre): CIK and CIK+E touch nothing, whether or
# not the escape gets under the table in this run (its planner's bounds are wall-clock).
for r in json.loads(pathlib.Path(sys.argv[1], "exp2", "ur5.json").read_text())["runs"]:
    m = r["measures"]
    if r["condition"] in ("CIK", "CIK+E") and m["env_collisions"] + m["self_collisions"]:
        bad.append(("exp2 " + r["condition"], m["env_collisions"], m["self_collisions"], 0))
print("CIK collisions/singularities in the quick paper run:", bad or "none")
sys.exit(1 if bad else 0)
PY

step "python package (maturin, pip install ./client-py)"
"$venv/bin/python" -m pip install --quiet './client-py[view]'
"$venv/bin/python" -m mypy.stubtest collisionik

step "pytest: forward kinematics against pinocchio"
"$venv/bin/python" -m pytest -q tests/python

step "pytest: the Python client and the live view (headless Chromium) against the real service"
"$venv/bin/python" -m pytest -q client-py/tests

step "the network path: cik-tunnel over Zenoh between two iceoryx2 domains (tests/tunnel.sh)"
CIK_VENV="$venv" CIK_TUNNEL_REQUIRE_PYTHON=1 tests/tunnel.sh

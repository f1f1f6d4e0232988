"""Shared fixtures for the Python tests: the cik-bench binary and a runner for `cik-bench fk`."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO_ROOT = Path(__file__).resolve().parents[2]  # tests/python/ -> repo root
ROBOTS_DIR = REPO_ROOT / "robots"

sys.path.insert(0, str(Path(__file__).resolve().parent))  # fkref


def _find_binary() -> Path:
    env = os.environ.get("CIK_BENCH")
    if env:
        path = Path(env)
        if not path.is_file() or not os.access(path, os.X_OK):
            pytest.fail(f"CIK_BENCH={env} is not an executable file", pytrace=False)
        return path
    candidates = [REPO_ROOT / "target" / p / "cik-bench" for p in ("release", "debug")]
    for path in candidates:
        if path.is_file():
            return path
    # Not built yet: build it, as the run script would.
    cargo = shutil.which("cargo")
    if cargo is None:
        pytest.fail(
            "cik-bench binary not found (looked at $CIK_BENCH, "
            + ", ".join(str(c) for c in candidates)
            + ") and cargo is not on PATH: build it with `cargo build --release -p cik-bench`",
            pytrace=False,
        )
    proc = subprocess.run(
        [cargo, "build", "--release", "-p", "cik-bench"],
        cwd=REPO_ROOT,
        capture_output=True,
        text=True,
    )
    if proc.returncode != 0 or not candidates[0].is_file():
        pytest.fail(
            "cik-bench binary not found and `cargo build --release -p cik-bench` failed "
            f"(exit {proc.returncode}):\n{proc.stderr[-4000:]}",
            pytrace=False,
        )
    return candidates[0]


@pytest.fixture(scope="session")
def cik_bench() -> Path:
    """Path of the cik-bench binary ($CIK_BENCH, else target/release, else target/debug)."""
    return _find_binary()


@pytest.fixture(scope="session")
def run_fk(cik_bench):
    """Runs `cik-bench fk ARGS... --json` and returns the parsed JSON output."""

    def run(*args: str):
        cmd = [str(cik_bench), "fk", *args, "--json"]
        env = dict(os.environ, CIK_ROBOTS_DIR=str(ROBOTS_DIR))
        proc = subprocess.run(cmd, cwd=REPO_ROOT, env=env, capture_output=True, text=True, timeout=120)
        if proc.returncode != 0:
            pytest.fail(
                f"`{' '.join(cmd)}` exited {proc.returncode}:\n{proc.stderr[-4000:]}", pytrace=False
            )
        try:
            return json.loads(proc.stdout)
        except json.JSONDecodeError as e:
            pytest.fail(f"`{' '.join(cmd)}` printed no valid JSON ({e}):\n{proc.stdout[:2000]}", pytrace=False)

    return run


@pytest.fixture
def write_configs(tmp_path):
    """Writes configurations to a JSON file for --q-file and returns its path."""

    def write(configs, name: str = "q.json") -> Path:
        path = tmp_path / name
        # json uses repr(float): shortest round-trip text, so Rust reads back the same f64s.
        path.write_text(json.dumps(configs))
        return path

    return write

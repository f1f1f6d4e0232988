"""Fixtures: the real cik-service binary, started per test with a unique instance name."""

from __future__ import annotations

import itertools
import os
import signal
import subprocess
import threading
from pathlib import Path
from typing import Iterator

import pytest

ROOT = Path(__file__).resolve().parents[2]
_counter = itertools.count()


def service_bin() -> Path:
    """``$CIK_SERVICE_BIN``, else the release build, else the debug build."""
    env = os.environ.get("CIK_SERVICE_BIN")
    if env:
        p = Path(env)
        return p if p.is_absolute() else ROOT / p
    for profile in ("release", "debug"):
        p = ROOT / "target" / profile / "cik-service"
        if p.is_file():
            return p
    raise RuntimeError("cik-service is not built: run `cargo build --release -p cik-service`")


class Service:
    """A running cik-service process."""

    def __init__(self, args: list[str]) -> None:
        self.instance = f"py{os.getpid()}-{next(_counter)}"
        self.proc = subprocess.Popen(
            [str(service_bin()), "--instance", self.instance, *args],
            stdout=subprocess.PIPE,
            text=True,
        )
        ready = threading.Event()

        def read() -> None:
            assert self.proc.stdout is not None
            for line in self.proc.stdout:
                if "ready" in line:
                    ready.set()

        threading.Thread(target=read, daemon=True).start()
        if not ready.wait(30):
            self.proc.kill()
            raise RuntimeError("cik-service did not become ready within 30 s")

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(5)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()


@pytest.fixture
def service() -> Iterator[Service]:
    """The service on ur5, solving on every goal."""
    s = Service(["--robot", "ur5"])
    yield s
    s.stop()


@pytest.fixture
def service_1khz() -> Iterator[Service]:
    """The service on ur5 at a fixed 1 kHz."""
    s = Service(["--robot", "ur5", "--rate-hz", "1000"])
    yield s
    s.stop()

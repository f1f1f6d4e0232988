"""Fixtures: the real cik-service, started per test on a fresh instance through
``collisionik.ServiceProcess``."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Iterator, Optional

import pytest

import collisionik

ROOT = Path(__file__).resolve().parents[2]


def find_exe() -> Optional[Path]:
    """The binary for ``ServiceProcess(exe=...)``: None (its own search, ``$CIK_SERVICE_BIN``
    first) unless that variable is unset and this checkout has a build."""
    if os.environ.get("CIK_SERVICE_BIN"):
        return None
    for profile in ("release", "debug"):
        p = ROOT / "target" / profile / "cik-service"
        if p.is_file():
            return p
    return None


def start(*args: str) -> collisionik.ServiceProcess:
    """The service on ur5 with ``args``."""
    return collisionik.ServiceProcess("ur5", args=list(args), exe=find_exe())


@pytest.fixture
def service_exe() -> Optional[Path]:
    """The ``exe`` argument for a test's own ``ServiceProcess``."""
    return find_exe()


@pytest.fixture
def service() -> Iterator[collisionik.ServiceProcess]:
    """The service on ur5, solving on every goal."""
    with start() as s:
        yield s


@pytest.fixture
def service_1khz() -> Iterator[collisionik.ServiceProcess]:
    """The service on ur5 at a fixed 1 kHz."""
    with start("--rate-hz", "1000") as s:
        yield s

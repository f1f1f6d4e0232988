"""``collisionik.ServiceProcess``, the launcher, with the real service: ready once its status
is published, a refused start as a ServiceStartError carrying the service's message, and the
process gone once the ``with`` block is left."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Optional

import pytest

import collisionik


def test_ready_service_answers_and_stops_on_exit(service_exe: Optional[Path]) -> None:
    with collisionik.ServiceProcess("ur5", exe=service_exe) as svc:
        pid = svc.pid
        assert svc.is_running
        assert Path(f"/proc/{pid}").exists()
        with svc.connect() as c:
            assert c.robot_info().name == "ur5"
            assert c.stats()["cycles"] >= 0
        ready = svc.ready_line
        assert ready is not None and svc.instance in ready, ready
    assert not svc.is_running
    assert not Path(f"/proc/{pid}").exists(), f"process {pid} is still there"


def test_a_given_instance_name_is_used(service_exe: Optional[Path]) -> None:
    name = f"py-named-{os.getpid()}"
    with collisionik.ServiceProcess("ur5", instance=name, exe=service_exe) as svc:
        assert svc.instance == name
        with collisionik.Client(name, timeout=5.0) as c:
            assert c.robot_info().dof == 6


def test_a_bad_robot_raises_service_start_error_with_the_services_message(
    service_exe: Optional[Path],
) -> None:
    with pytest.raises(collisionik.ServiceStartError, match="no-such-robot") as e:
        collisionik.ServiceProcess("no-such-robot", exe=service_exe)
    assert "exited before it was ready" in str(e.value)
    assert issubclass(collisionik.ServiceStartError, collisionik.CikError)


def test_a_missing_binary_names_where_it_looked(tmp_path: Path) -> None:
    missing = tmp_path / "cik-service"
    with pytest.raises(collisionik.ServiceStartError, match=str(missing)):
        collisionik.ServiceProcess("ur5", exe=missing)

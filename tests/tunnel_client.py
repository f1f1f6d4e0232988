"""The Python client through the network path (run by tests/tunnel.sh): the real service in an
iceoryx2 domain of its own, this process in the default one, two real ``cik-tunnel``s between
them on loopback. ``collisionik.Client(instance, remote=True)`` sets goals, adds a point cloud
and reads solutions across; ``collisionik.ViewStream`` reads the robot model and the scene
across; killing the client's tunnel raises ``DisconnectedError`` and the client answers again
once a new tunnel is up.

Needs ``$CIK_SERVICE_BIN`` and ``$CIK_TUNNEL_BIN``; the binaries are real processes, nothing is
mocked."""

import os
import socket
import subprocess
import sys
import time

import numpy as np

import collisionik

# Far above the 3 s heartbeat and any stall of the host.
PATIENCE_S = 60.0


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def spawn(exe: str, args: list[str], domain: str | None = None) -> subprocess.Popen[bytes]:
    """Starts ``exe`` in domain ``domain`` (None: this process's)."""
    env = dict(os.environ)
    if domain is not None:
        env["CIK_DOMAIN"] = domain
    return subprocess.Popen([exe, *args], env=env, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL)


def until(what: str, check):  # type: ignore[no-untyped-def]
    """Calls ``check`` until it returns something other than None, for PATIENCE_S."""
    deadline = time.monotonic() + PATIENCE_S
    while True:
        got = check()
        if got is not None:
            return got
        assert time.monotonic() < deadline, f"never: {what}"
        time.sleep(0.05)


def round_trip(c: collisionik.Client, dx: float) -> "collisionik.Solution | str":
    """One goal and its answer, or the name of the error that stopped it."""
    try:
        seq = c.set_goal([dx, 0.0, 0.0], relative=True)
        return c.wait_for_goal(seq, timeout=2.0)
    except collisionik.DisconnectedError:
        return "disconnected"
    except collisionik.WaitTimeoutError:
        return "timeout"


def answered(c: collisionik.Client, dx: float) -> "collisionik.Solution | None":
    s = round_trip(c, dx)
    return None if isinstance(s, str) else s


def check(c: collisionik.Client, s: collisionik.Solution) -> None:
    info = c.robot_info()
    q = np.asarray(s.q)
    assert q.shape == (info.dof,) and np.all(np.isfinite(q)), q
    assert np.all(q >= info.lower - 1e-9) and np.all(q <= info.upper + 1e-9), q


def connect(instance: str) -> collisionik.Client:
    def attempt() -> "collisionik.Client | None":
        try:
            return collisionik.Client(instance, timeout=1.0, remote=True)
        except collisionik.ConnectError:
            return None

    return until("a remote connection", attempt)


def main() -> int:
    service_bin = os.environ["CIK_SERVICE_BIN"]
    tunnel_bin = os.environ["CIK_TUNNEL_BIN"]
    far = f"pyfar-{os.getpid()}"
    instance = f"pytunnel{os.getpid()}"
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    procs: list[subprocess.Popen[bytes]] = []
    try:
        procs.append(spawn(service_bin, ["--robot", "ur5", "--instance", instance], far))
        procs.append(spawn(tunnel_bin, ["--instance", instance, "--listen", endpoint], far))
        near = spawn(tunnel_bin, ["--instance", instance, "--connect", endpoint])
        procs.append(near)

        # The service runs in another domain only: a local connection finds nothing.
        try:
            collisionik.Client(instance, timeout=0.3)
            raise AssertionError("the service's domain leaked into this one")
        except collisionik.ServiceAbsentError:
            pass

        c = connect(instance)
        assert c.robot_info().name == "ur5" and c.robot_info().dof == 6
        check(c, until("an answer through the tunnel", lambda: answered(c, 0.02)))

        # A 50,000-point cloud crosses: the service builds it, the arm's clearance shows it.
        rng = np.random.default_rng(5)
        cloud = rng.uniform(-0.05, 0.05, size=(50_000, 3))
        c.add_point_cloud(7, cloud, [0.3, 0.3, 0.3])
        until("the cloud in the service's scene", lambda: True if c.stats()["obstacles"] == 1 else None)
        assert c.stats()["shapes_refused"] == 0
        s = until("an answer with the cloud", lambda: answered(c, 0.0))
        check(c, s)
        assert np.isfinite(s.min_distance_m) and s.min_distance_m < 1.0, s.min_distance_m

        # A viewer on this side: the model's capsules and the scene with the cloud's hull.
        view = collisionik.ViewStream(instance)
        model = view.robot_model(timeout=PATIENCE_S)
        assert model["capsules"] and len(model["link_names"]) > 0, model
        scene = until(
            "the scene with the cloud through the tunnel",
            lambda: (lambda sc: sc if sc is not None and sc["obstacle_count"] == 1 else None)(view.scene()),
        )
        assert any(p["id"] == 7 and len(p["vertices"]) >= 4 for p in scene["parts"]), scene["parts"]

        # The client's tunnel dies: a typed error, not a hang; a new tunnel, answers again.
        near.kill()
        near.wait()
        started = time.monotonic()
        until("DisconnectedError after the tunnel died", lambda: True if round_trip(c, 0.01) == "disconnected" else None)
        noticed = time.monotonic() - started
        procs.append(spawn(tunnel_bin, ["--instance", instance, "--connect", endpoint]))
        check(c, until("an answer through the new tunnel", lambda: answered(c, 0.02)))
        until("the cloud still in the scene", lambda: True if c.stats()["obstacles"] == 1 else None)
        assert procs[0].poll() is None, "the service died"
        print(f"python remote client through the tunnel: ok (tunnel death noticed after {noticed:.1f} s)")
        return 0
    finally:
        for p in reversed(procs):
            if p.poll() is None:
                p.terminate()
        for p in procs:
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()


if __name__ == "__main__":
    sys.exit(main())

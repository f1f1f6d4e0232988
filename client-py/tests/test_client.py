"""The Python client against the real service: connect, robot info, goals, obstacles,
point clouds from numpy, typed errors, context-manager cleanup."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

import collisionik
from collisionik import ServiceProcess


def check(info: collisionik.RobotInfo, sol: collisionik.Solution) -> None:
    """Output invariants: finite and inside the joint limits."""
    q = sol.q
    assert q.dtype == np.float64 and q.shape == (info.dof,)
    assert np.all(np.isfinite(q))
    assert np.all(q >= info.lower - 1e-12) and np.all(q <= info.upper + 1e-12)


def test_connect_and_robot_info(service: ServiceProcess) -> None:
    with collisionik.Client(service.instance) as c:
        info = c.robot_info()
        assert info.name == "ur5"
        assert info.dof == 6
        assert info.joint_names[0] == "shoulder_pan_joint"
        assert info.chains == [("base_link", "ee_link")]
        assert info.start.shape == (6,)
        assert np.allclose(info.start, [3.14, -0.38, -1.2, -1.57, -1.57, -1.57])
        assert np.all(info.velocity > 0)


def test_goal_is_reached_within_tolerance(service: ServiceProcess) -> None:
    with collisionik.Client(service.instance) as c:
        info = c.robot_info()
        sol = None
        for _ in range(300):
            seq = c.set_goal([0.05, -0.03, 0.04], [0.0, 0.0, 0.0, 1.0], relative=True)
            sol = c.wait_for_goal(seq, timeout=2.0)
            assert sol.goal_seq == seq
            check(info, sol)
            time.sleep(0.005)
        assert sol is not None
        assert sol.position_error_m < 1e-3, sol
        assert sol.rotation_error_rad < 1e-2, sol
        assert sol.solve_time_s > 0


FOREARM = np.array([0.35, -0.02, 0.48])  # near the UR5's forearm at the start


def sweep_through_forearm(c: collisionik.Client, id: int) -> float:
    """Moves obstacle ``id`` (added at FOREARM - 0.6 m in y) along +y at 0.5 m/s through the
    forearm for 1.5 s, checking every solution; returns the closest approach."""
    info = c.robot_info()
    time.sleep(0.2)
    closest = math.inf
    t0 = time.monotonic()
    while time.monotonic() - t0 < 1.5:
        y = min(0.5 * (time.monotonic() - t0), 0.8)
        c.move_obstacle(id, (FOREARM + [0.0, y - 0.6, 0.0]).tolist())
        sol = c.wait_solution(timeout=1.0)
        check(info, sol)
        assert sol.min_distance_m >= 0.0, sol
        closest = min(closest, sol.min_distance_m)
    return closest


def test_sphere_added_moved_removed_and_avoided(service_1khz: ServiceProcess) -> None:
    with collisionik.Client(service_1khz.instance) as c:
        c.set_goal([0.0, 0.0, 0.0], relative=True)
        c.add_sphere(5, 0.06, (FOREARM - [0.0, 0.6, 0.0]).tolist())
        closest = sweep_through_forearm(c, 5)
        assert closest < 0.15, f"the sphere never came close ({closest})"
        c.remove_obstacle(5)
        deadline = time.monotonic() + 3
        while c.stats()["obstacles"] != 0:
            assert time.monotonic() < deadline, c.stats()
            time.sleep(0.02)
        with pytest.raises(collisionik.ObstacleError):
            c.remove_obstacle(5)  # already gone


def test_cylinder_added_avoided_and_bad_ones_refused(service_1khz: ServiceProcess) -> None:
    with collisionik.Client(service_1khz.instance) as c:
        c.set_goal([0.0, 0.0, 0.0], relative=True)
        # Upright, 20 cm tall, 4 cm in radius.
        c.add_cylinder(6, 0.1, 0.04, (FOREARM - [0.0, 0.6, 0.0]).tolist())
        closest = sweep_through_forearm(c, 6)
        assert closest < 0.15, f"the cylinder never came close ({closest})"
        with pytest.raises(collisionik.ObstacleError):
            c.add_cylinder(7, 0.1, 0.0, [1.0, 1.0, 1.0])  # zero radius: refused by the client
        with pytest.raises(collisionik.ObstacleError):
            c.add_cylinder(7, math.nan, 0.05, [1.0, 1.0, 1.0])
        before = c.stats()["shapes_refused"]
        c.add_cylinder(7, 1e9, 0.05, [1.0, 1.0, 1.0])  # beyond the size bound: the service's
        deadline = time.monotonic() + 5
        while c.stats()["shapes_refused"] != before + 1:
            assert time.monotonic() < deadline, c.stats()
            time.sleep(0.02)
        assert c.stats()["obstacles"] == 1


def box_mesh(h: tuple[float, float, float]) -> tuple[np.ndarray, np.ndarray]:
    """A box mesh with these half extents: 8 vertices, 12 outward triangles."""
    v = np.array([[(1 if i >> b & 1 else -1) * h[b] for b in range(3)] for i in range(8)])
    faces = [[0, 2, 6, 4], [1, 5, 7, 3], [0, 4, 5, 1], [2, 3, 7, 6], [0, 1, 3, 2], [4, 6, 7, 5]]
    t = np.array([tri for a, b, c, d in faces for tri in ([a, b, c], [a, c, d])], dtype=np.int64)
    return v.astype(np.float64), t


def wait_stats(c: collisionik.Client, done: object) -> dict[str, object]:
    """The first statistics for which ``done`` holds (within 10 s)."""
    deadline = time.monotonic() + 10
    while True:
        s = c.stats()
        if done(s):  # type: ignore[operator]
            return s
        assert time.monotonic() < deadline, s
        time.sleep(0.02)


def test_mesh_added_avoided_and_bad_ones_refused_by_type(service_1khz: ServiceProcess) -> None:
    with collisionik.Client(service_1khz.instance) as c:
        c.set_goal([0.0, 0.0, 0.0], relative=True)
        v, t = box_mesh((0.04, 0.04, 0.1))
        c.add_mesh(9, v, t, (FOREARM - [0.0, 0.6, 0.0]).tolist())
        closest = sweep_through_forearm(c, 9)
        assert closest < 0.15, f"the mesh never came close ({closest})"
        # Refused by the client: empty, an index out of range, a NaN vertex, zero area.
        for vertices, triangles in [
            (np.zeros((0, 3)), t),
            (v, np.array([[0, 1, 8]])),
            (np.where(np.arange(24).reshape(8, 3) == 5, np.nan, v), t),
            (v, np.array([[0, 0, 1]])),
            (v, np.array([[0, -1, 2]])),
        ]:
            with pytest.raises(collisionik.ObstacleError):
                c.add_mesh(10, vertices, triangles, [1.0, 1.0, 1.0])
        # A flat mesh passes the client's checks; the service refuses it, typed and counted.
        before = c.stats()["shapes_refused"]
        flat = np.array([[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, 0.1, 0.0]])
        seq = c.add_mesh(10, flat, np.array([[0, 1, 2]]), [1.0, 1.0, 1.0])
        s = wait_stats(c, lambda s: s["shapes_refused"] == before + 1)
        assert s["last_refused_shape_seq"] == seq
        assert s["last_refused_shape_reason"] == 10  # ShapeRefusal::MeshHull
        assert s["obstacles"] == 1


def rotate(q: list[float], v: list[float]) -> np.ndarray:
    """``v`` rotated by the unit quaternion ``q`` (x, y, z, w)."""
    u, w = np.array(q[:3]), q[3]
    t = 2.0 * np.cross(u, v)
    return np.array(v) + w * t + np.cross(u, t)


def test_touch_allowed_gripper_reaches_the_objects_surface(service_1khz: ServiceProcess) -> None:
    with collisionik.Client(service_1khz.instance) as c:
        info = c.robot_info()
        assert "wrist_3_link" in info.link_names
        p0, q0 = info.start_tip_poses[0]
        ahead = rotate(list(q0), [1.0, 0.0, 0.0])  # the UR5 ee_link's tool axis
        # A box whose near face is 5 cm ahead of the tip, aligned with the tool: the goal.
        v, t = box_mesh((0.05, 0.04, 0.04))
        c.add_mesh(11, v, t, (np.array(p0) + 0.10 * ahead).tolist(), list(q0))
        with pytest.raises(collisionik.ObstacleError):
            c.allow_touch(11, ["no_such_link"])

        def settle() -> collisionik.Solution:
            c.set_goal((0.05 * ahead).tolist(), relative=True)
            for _ in range(1500):  # 1.5 s at 1 kHz
                sol = c.wait_solution(timeout=1.0)
                check(info, sol)
                assert sol.min_distance_m >= 0.0, sol
            return sol

        held = settle()
        assert held.position_error_m > 0.01, "reached with every link's clearance: proves nothing"
        applied = c.stats()["shapes_applied"]
        assert isinstance(c.allow_touch(11, ["wrist_3_link", "ee_link"]), int)
        wait_stats(c, lambda s: s["shapes_applied"] > applied)
        touching = settle()
        assert touching.position_error_m < 0.003, touching
        assert touching.min_distance_m > 0.0  # the other links keep clear
def box_on_plate_cloud() -> np.ndarray:
    """A camera-like cloud of a box (8 x 8 x 20 cm, centred) standing on a 12 x 12 cm plate,
    every 5 mm, with 1 mm of noise."""
    rng = np.random.default_rng(11)
    g = np.linspace(-0.06, 0.06, 25)
    px, py = np.meshgrid(g, g)
    keep = (np.abs(px) > 0.04) | (np.abs(py) > 0.04)
    plate = np.stack([px[keep], py[keep], np.full(keep.sum(), -0.1)], axis=1)
    t, z = np.meshgrid(np.linspace(-0.04, 0.04, 17), np.linspace(-0.1, 0.1, 41))
    t, z = t.ravel(), z.ravel()
    w = np.full(t.size, 0.04)
    faces = ((t, -w, z), (t, w, z), (-w, t, z), (w, t, z))
    sides = [np.stack(f, axis=1) for f in faces]
    u, v = np.meshgrid(np.linspace(-0.04, 0.04, 17), np.linspace(-0.04, 0.04, 17))
    top = np.stack([u.ravel(), v.ravel(), np.full(u.size, 0.1)], axis=1)
    cloud = np.concatenate([plate, *sides, top])
    return cloud + rng.uniform(-0.001, 0.001, size=cloud.shape)


def test_scene_cloud_avoided_and_bad_ones_refused(service_1khz: ServiceProcess) -> None:
    cloud = box_on_plate_cloud()
    with collisionik.Client(service_1khz.instance) as c:
        c.set_goal([0.0, 0.0, 0.0], relative=True)
        c.add_scene_cloud(10, cloud, (FOREARM - [0.0, 0.6, 0.0]).tolist())
        deadline = time.monotonic() + 5
        while c.stats()["obstacles"] != 1:
            assert time.monotonic() < deadline, c.stats()
            time.sleep(0.02)
        closest = sweep_through_forearm(c, 10)  # asserts min_distance_m >= 0 throughout
        assert closest < 0.15, f"the scene cloud never came close ({closest})"
        with pytest.raises(collisionik.ObstacleError):
            c.add_scene_cloud(11, np.zeros((0, 3)))  # no point: refused by the client
        bad = cloud.copy()
        bad[3, 1] = math.nan
        with pytest.raises(collisionik.ObstacleError):
            c.add_scene_cloud(11, bad)
        with pytest.raises(collisionik.ObstacleError):
            c.add_scene_cloud(11, cloud, voxel=-0.01)
        # One plane only (a table top with nothing on it): the service's refusal, counted.
        u, v = np.meshgrid(np.linspace(0.0, 0.5, 50), np.linspace(0.0, 0.5, 50))
        plane = np.stack([u.ravel(), v.ravel(), 0.3 * u.ravel()], axis=1)
        before = c.stats()["shapes_refused"]
        c.add_scene_cloud(11, plane, [1.5, 1.5, 1.0])
        deadline = time.monotonic() + 5
        while c.stats()["shapes_refused"] != before + 1:
            assert time.monotonic() < deadline, c.stats()
            time.sleep(0.02)
        assert c.stats()["obstacles"] == 1
        assert c.stats()["rate_hz"] > 0


def test_padded_sphere_is_kept_outside_its_padding(service_1khz: ServiceProcess) -> None:
    with collisionik.Client(service_1khz.instance) as c:
        with pytest.raises(collisionik.ObstacleError):
            c.set_padding(8, -0.01)
        assert c.set_padding(8, 0.05) is None  # not added yet: the add carries it
        c.set_goal([0.0, 0.0, 0.0], relative=True)
        c.add_sphere(8, 0.06, (FOREARM - [0.0, 0.6, 0.0]).tolist())
        closest = sweep_through_forearm(c, 8)  # asserts min_distance_m >= 0 throughout
        assert closest < 0.1, f"the padded sphere never came close ({closest})"
        assert isinstance(c.set_padding(8, 0.0), int)  # sent again
        assert c.stats()["shapes_refused"] == 0


def test_point_cloud_from_numpy(service_1khz: ServiceProcess) -> None:
    rng = np.random.default_rng(3)
    cloud = rng.normal(size=(5000, 3)) * 0.05
    with collisionik.Client(service_1khz.instance) as c:
        c.set_goal([0.0, 0.0, 0.0], relative=True)
        c.add_point_cloud(9, cloud, [0.6, 0.3, 0.4])
        deadline = time.monotonic() + 5
        while c.stats()["obstacles"] != 1:
            assert time.monotonic() < deadline, c.stats()
            time.sleep(0.02)
        stats = c.stats()
        assert stats["shapes_refused"] == 0
        assert stats["last_shape_build_ns"] > 0
        sol = c.wait_solution(timeout=1.0)
        assert math.isfinite(sol.min_distance_m) and sol.min_distance_m > 0.0
        # A degenerate (coplanar) cloud is refused by the service and counted.
        flat = np.c_[rng.random((100, 2)), np.zeros(100)]
        c.add_point_cloud(10, flat, [0.6, -0.3, 0.4])
        while c.stats()["shapes_refused"] != 1:
            assert time.monotonic() < deadline + 5, c.stats()
            time.sleep(0.02)
        with pytest.raises(collisionik.ObstacleError):
            c.add_point_cloud(11, np.zeros((10, 2)))
        with pytest.raises(collisionik.ObstacleError):
            c.add_point_cloud(11, np.array([[0.0, 0.0, math.nan]] * 10))


def test_missing_service_raises_service_absent() -> None:
    with pytest.raises(collisionik.ServiceAbsentError, match="no CollisionIK service"):
        collisionik.Client("nobody-runs-this")
    assert issubclass(collisionik.ServiceAbsentError, collisionik.ConnectError)
    assert issubclass(collisionik.ConnectError, collisionik.CikError)
    with pytest.raises(collisionik.ConnectError):
        collisionik.Client("bad/name")


def test_bad_arguments_raise_the_right_exception(service: ServiceProcess) -> None:
    with collisionik.Client(service.instance) as c:
        with pytest.raises(collisionik.GoalError):
            c.set_goal([0.1, 0.2])  # 2 values
        with pytest.raises(collisionik.GoalError):
            c.set_goal([math.nan, 0.0, 0.0])
        with pytest.raises(collisionik.GoalError):
            c.set_goal([0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0])
        with pytest.raises(collisionik.GoalError):
            c.set_goal([0.0, 0.0, 0.0], mode="fastest")
        with pytest.raises(collisionik.GoalError):
            c.set_goals([([0.0] * 3, [0.0, 0.0, 0.0, 1.0])] * 2)  # two chains on a one-chain robot
        with pytest.raises(collisionik.ObstacleError):
            c.add_sphere(1, -0.1, [0.0, 0.0, 0.0])
        with pytest.raises(collisionik.ObstacleError):
            c.move_obstacle(77, [0.0, 0.0, 0.0])  # never added
        with pytest.raises(collisionik.WaitTimeoutError):
            c.wait_for_goal(10**9, timeout=0.05)
        with pytest.raises(ValueError):
            c.wait_solution(timeout=-1.0)


def test_context_manager_closes_the_client(service: ServiceProcess) -> None:
    with collisionik.Client(service.instance) as c:
        assert c.is_open
    assert not c.is_open
    with pytest.raises(collisionik.DisconnectedError):
        c.set_goal([0.0, 0.0, 0.0], relative=True)


def test_set_configuration_resyncs_and_bad_vectors_are_refused_by_type(
    service: ServiceProcess,
) -> None:
    with collisionik.Client(service.instance) as c:
        info = c.robot_info()
        synced = [2.5, -0.8, -1.6, -1.2, -1.57, -1.0]
        with pytest.raises(collisionik.ConfigurationError, match="6 joints"):
            c.set_configuration(synced[:5])
        with pytest.raises(collisionik.ConfigurationError, match="not finite"):
            c.set_configuration([math.nan] + synced[1:])
        with pytest.raises(collisionik.ConfigurationError, match=info.joint_names[1]):
            c.set_configuration([synced[0], float(info.upper[1]) + 0.5] + synced[2:])
        # While a goal 30 cm away is pursued: the answer starts from the synced q and says so.
        seq = c.set_goal([0.0, 0.3, 0.0], relative=True)
        c.wait_for_goal(seq, timeout=2.0)
        seq = c.set_configuration(synced)
        sol = c.wait_for_goal(seq, timeout=2.0)
        check(info, sol)
        assert sol.resynced and sol.held, sol
        assert np.max(np.abs(sol.q - synced)) <= 1e-9, sol.q
        # The next goal moves on from it by one velocity-bounded step (dt at most 0.1 s).
        seq = c.set_goal([0.0, 0.0, 0.05], relative=True)
        nxt = c.wait_for_goal(seq, timeout=2.0)
        check(info, nxt)
        assert np.all(np.abs(nxt.q - synced) <= info.velocity * 0.1 + 1e-9), nxt.q
        assert not nxt.resynced


def test_escape_switched_per_goal_and_its_state_in_flags_and_stats(service: ServiceProcess) -> None:
    """A plate under the tip and a goal under the plate: with ``escape=False`` the solver
    stays above it; with ``escape=True`` a way out is planned and followed to the goal."""
    from collisionik.view import escape_state

    with collisionik.Client(service.instance) as c:
        info = c.robot_info()
        p0, quat = c.robot_info().start_tip_poses[0]
        c.add_box(1, [0.10, 0.12, 0.01], [p0[0], p0[1], p0[2] - 0.115])
        goal = [p0[0], p0[1], p0[2] - 0.215]
        time.sleep(0.3)
        seq = c.set_goal(goal, quat, escape=False)
        deadline = time.monotonic() + 3.0
        while time.monotonic() < deadline:
            sol = c.latest_solution()
            if sol is not None and sol.goal_seq >= seq:
                check(info, sol)
                assert escape_state(sol) == "idle", sol
                assert sol.position_error_m > 0.05, sol
            time.sleep(0.005)
        seq = c.set_goal(goal, quat, escape=True)
        states = set()
        deadline = time.monotonic() + 40.0
        reached = None
        while time.monotonic() < deadline and reached is None:
            sol = c.latest_solution()
            if sol is not None and sol.goal_seq >= seq:
                check(info, sol)
                states.add(escape_state(sol))
                if sol.position_error_m < 0.01 and escape_state(sol) == "idle":
                    reached = sol
            time.sleep(0.002)
        assert reached is not None, states
        assert "planning" in states and "following" in states, states
        deadline = time.monotonic() + 5.0
        while c.stats()["escape_succeeded"] < 1:
            assert time.monotonic() < deadline, c.stats()
            time.sleep(0.05)
        assert c.stats()["escape_planned"] >= 1

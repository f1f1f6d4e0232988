"""``cik-view``: a live 3D view of a CollisionIK service in the browser, built on viser.

It draws what the service models and nothing of its own: the robot's collision capsules
(from the service's ``robot-model`` topic, placed by the link poses of its ``view-frame``
topic and coloured by each link's clearance), the obstacles as modelled (``scene-view``:
primitives, and the convex hulls the solver really uses), the goal and tip frames. It needs
no URDF and computes no kinematics. The goal is a gizmo to drag (the viewer publishes goals
as a client does), an obstacle can be picked and dragged, and a button adds a sphere.

It reads at most at its own frame rate, so attaching it does not change the solver's work.

Install with ``pip install ./client-py[view]`` and run ``cik-view --instance ur5``, then
open http://127.0.0.1:8080/. viser serves its web client from the package itself: the page
loads nothing from outside the host.
"""

from __future__ import annotations

import argparse
import math
import sys
import threading
import time
from typing import Any, Optional

import numpy as np
import numpy.typing as npt

import collisionik

__all__ = ["Viewer", "capsule_mesh", "clearance_color", "escape_state", "main"]

#: Colour of a link far from every obstacle (RGB).
ROBOT_COLOR = (66, 135, 245)
#: Colour of a link at or inside its clearance (RGB).
NEAR_COLOR = (235, 64, 52)
#: Below this clearance (m) a link's colour moves from ROBOT_COLOR toward NEAR_COLOR.
WARN_CLEARANCE_M = 0.10
#: At or below this clearance (m) a link is drawn in NEAR_COLOR.
NEAR_CLEARANCE_M = 0.02
#: Colour of obstacles (RGB).
OBSTACLE_COLOR = (240, 170, 40)
#: First obstacle id the viewer gives the spheres it adds.
VIEWER_SPHERE_ID0 = 900_000


def clearance_color(clearance_m: float) -> tuple[int, int, int]:
    """The colour of a link at ``clearance_m`` from the nearest obstacle."""
    if clearance_m >= WARN_CLEARANCE_M:
        return ROBOT_COLOR
    t = (WARN_CLEARANCE_M - max(clearance_m, NEAR_CLEARANCE_M)) / (WARN_CLEARANCE_M - NEAR_CLEARANCE_M)
    return tuple(int(round(a + (b - a) * t)) for a, b in zip(ROBOT_COLOR, NEAR_COLOR))  # type: ignore[return-value]


def capsule_mesh(
    a: Any, b: Any, radius: float, segments: int = 20, rings: int = 6
) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.uint32]]:
    """A triangle mesh of the capsule with core segment ``a``-``b`` and ``radius`` (m)."""
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    axis = b - a
    length = float(np.linalg.norm(axis))
    z = axis / length if length > 1e-12 else np.array([0.0, 0.0, 1.0])
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    # Profile from the bottom pole to the top pole: (height along z, radius of the ring).
    profile = []
    for i in range(rings + 1):
        phi = -math.pi / 2 + (math.pi / 2) * i / rings
        profile.append((radius * math.sin(phi), radius * math.cos(phi)))
    for i in range(rings + 1):
        phi = (math.pi / 2) * i / rings
        profile.append((length + radius * math.sin(phi), radius * math.cos(phi)))
    vertices = []
    for h, r in profile:
        for k in range(segments):
            t = 2 * math.pi * k / segments
            vertices.append(a + z * h + x * (r * math.cos(t)) + y * (r * math.sin(t)))
    faces = []
    for i in range(len(profile) - 1):
        for k in range(segments):
            p0 = i * segments + k
            p1 = i * segments + (k + 1) % segments
            q0, q1 = p0 + segments, p1 + segments
            faces.append((p0, p1, q1))
            faces.append((p0, q1, q0))
    return np.asarray(vertices, dtype=np.float32), np.asarray(faces, dtype=np.uint32)


def _wxyz(q_xyzw: Any) -> tuple[float, float, float, float]:
    x, y, z, w = q_xyzw
    return (float(w), float(x), float(y), float(z))


def _xyzw(wxyz: Any) -> list[float]:
    w, x, y, z = wxyz
    return [float(x), float(y), float(z), float(w)]


def _hull_faces(vertices: npt.NDArray[np.float64]) -> npt.NDArray[np.uint32]:
    """The triangles of the convex hull of ``vertices`` (Qhull, through SciPy)."""
    from scipy.spatial import ConvexHull  # type: ignore[import-untyped]  # the view extra's

    return np.asarray(ConvexHull(vertices).simplices, dtype=np.uint32)



def escape_state(solution: object) -> str:
    """The escape's state in a solution's flags: planning, following, failed, or idle."""
    for name in ("planning", "following", "failed"):
        if getattr(solution, f"escape_{name}", False):
            return name
    return "idle"

class Viewer:
    """The live view of one service instance, served by viser on ``host:port``."""

    def __init__(
        self, instance: str, host: str = "127.0.0.1", port: int = 8080, rate_hz: float = 30.0, remote: bool = False
    ):
        import viser  # the view extra's dependency

        self.instance = instance
        self.period_s = 1.0 / rate_hz
        # remote: the service is served here by cik-tunnel (its liveness is its heartbeat).
        self.client = collisionik.Client(instance, timeout=5.0, remote=remote)
        self.stream = collisionik.ViewStream(instance)
        self.server = viser.ViserServer(host=host, port=port, label=f"CollisionIK: {instance}", verbose=False)
        self.server.scene.set_up_direction("+z")
        # Plain lights and no image-based lighting: colours read as they are (a clearance
        # colour must not be washed out by an environment's reflections).
        self.server.scene.configure_environment_map(hdri=None)
        self.server.scene.configure_default_lights(enabled=True, cast_shadow=False)
        self.server.initial_camera.position = (0.9, -1.1, 0.8)
        self.server.initial_camera.look_at = (0.1, 0.0, 0.3)
        self.server.scene.add_grid("/ground", width=2.0, height=2.0, cell_size=0.1)
        self._lock = threading.Lock()
        self._links: list[Any] = []
        self._capsules: list[list[Any]] = []
        self._link_colors: list[tuple[int, int, int]] = []
        self._parts: dict[tuple[int, int], tuple[Any, Any]] = {}
        self._obstacle_ids: list[int] = []
        self._next_sphere = VIEWER_SPHERE_ID0
        self._goal_sent = 0
        self._dragging_goal = False
        self._build_robot()
        self._build_goal()
        self._build_panel()

    # The robot: a frame per link that carries capsules, its capsules as children.
    def _build_robot(self) -> None:
        model = self.stream.robot_model(timeout=5.0)
        for i, name in enumerate(model["link_names"]):
            self._links.append(self.server.scene.add_frame(f"/robot/{i}_{name}", show_axes=False))
            self._capsules.append([])
            self._link_colors.append(ROBOT_COLOR)
        for k, (link, a, b, radius) in enumerate(model["capsules"]):
            vertices, faces = capsule_mesh(a, b, radius)
            name = model["link_names"][link]
            handle = self.server.scene.add_mesh_simple(
                f"/robot/{link}_{name}/capsule_{k}", vertices, faces, color=ROBOT_COLOR, flat_shading=False
            )
            self._capsules[link].append(handle)

    def _build_goal(self) -> None:
        info = self.client.robot_info()
        self._tips = [
            self.server.scene.add_frame(f"/tip_{c}", axes_length=0.08, axes_radius=0.004)
            for c in range(len(info.chains))
        ]
        self._goals = []
        for c, (position, quaternion) in enumerate(info.start_tip_poses):
            gizmo = self.server.scene.add_transform_controls(
                f"/goal_{c}", scale=0.18, position=np.asarray(position, dtype=np.float64), wxyz=_wxyz(quaternion)
            )
            gizmo.on_update(lambda _event: self._send_goal())
            self._goals.append(gizmo)

    def _send_goal(self) -> None:
        targets = [(list(g.position), _xyzw(g.wxyz)) for g in self._goals]
        with self._lock:
            try:
                self.client.set_goals(targets)
                self._goal_sent += 1
            except collisionik.CikError as e:
                print(f"cik-view: goal refused: {e}", file=sys.stderr)

    def _build_panel(self) -> None:
        gui = self.server.gui
        self._stats = gui.add_markdown("connecting...")
        self._pick = gui.add_dropdown("Obstacle to drag", options=("none",), initial_value="none")
        self._pick.on_update(lambda _event: self._attach_obstacle_gizmo())
        self._obstacle_gizmo: Optional[Any] = None
        add = gui.add_button("Add sphere")
        add.on_click(lambda _event: self._add_sphere())

    def _add_sphere(self) -> None:
        tip = self._tips[0]
        position = np.asarray(tip.position) + np.array([0.15, 0.0, 0.0])
        with self._lock:
            try:
                self.client.add_sphere(self._next_sphere, 0.05, list(position))
                self._next_sphere += 1
            except collisionik.CikError as e:
                print(f"cik-view: sphere refused: {e}", file=sys.stderr)

    def _attach_obstacle_gizmo(self) -> None:
        if self._obstacle_gizmo is not None:
            self._obstacle_gizmo.remove()
            self._obstacle_gizmo = None
        if self._pick.value == "none":
            return
        oid = int(self._pick.value)
        part = next((h for (i, _), (h, _) in self._parts.items() if i == oid), None)
        if part is None:
            return
        gizmo = self.server.scene.add_transform_controls(
            f"/obstacle_gizmo_{oid}", scale=0.15, position=part.position, wxyz=part.wxyz
        )

        def moved(_event: Any) -> None:
            with self._lock:
                try:
                    self.client.move_obstacle(oid, list(gizmo.position), _xyzw(gizmo.wxyz))
                except collisionik.CikError as e:
                    print(f"cik-view: obstacle move refused: {e}", file=sys.stderr)

        gizmo.on_update(moved)
        self._obstacle_gizmo = gizmo

    def _apply_frame(self, frame: dict[str, Any]) -> None:
        for handle, (position, quaternion) in zip(self._links, frame["link_poses"]):
            handle.position = tuple(position)
            handle.wxyz = _wxyz(quaternion)
        for i, clearance in enumerate(frame["link_clearance_m"]):
            color = clearance_color(clearance)
            if color != self._link_colors[i]:
                self._link_colors[i] = color
                for capsule in self._capsules[i]:
                    capsule.color = color
        for handle, (position, quaternion) in zip(self._tips, frame["tips"]):
            handle.position = tuple(position)
            handle.wxyz = _wxyz(quaternion)
        self._min_distance_m = frame["min_distance_m"]

    def _apply_scene(self, scene: dict[str, Any]) -> None:
        seen = set()
        for p in scene["parts"]:
            key = (p["id"], p["part"])
            seen.add(key)
            shape = (p["kind"], tuple(p["size"]), p["padding_m"], len(p["vertices"]), tuple(map(tuple, p["vertices"][:4])))
            position, quaternion = p["pose"]
            existing = self._parts.get(key)
            if existing is not None and existing[1] == shape:
                existing[0].position = tuple(position)
                existing[0].wxyz = _wxyz(quaternion)
                continue
            if existing is not None:
                existing[0].remove()
            self._parts[key] = (self._add_part(key, p), shape)
        for key in [k for k in self._parts if k not in seen]:
            self._parts.pop(key)[0].remove()
        ids = sorted({k[0] for k in self._parts})
        if ids != self._obstacle_ids:
            self._obstacle_ids = ids
            self._pick.options = ("none", *map(str, ids))

    def _add_part(self, key: tuple[int, int], p: dict[str, Any]) -> Any:
        name = f"/obstacles/{key[0]}_{key[1]}"
        position, quaternion = p["pose"]
        at = (float(position[0]), float(position[1]), float(position[2]))
        wxyz = _wxyz(quaternion)
        size, pad = p["size"], p["padding_m"]
        scene = self.server.scene
        if p["kind"] == "sphere":
            return scene.add_icosphere(name, radius=size[0] + pad, color=OBSTACLE_COLOR, subdivisions=3, position=at, wxyz=wxyz)
        if p["kind"] == "box":
            dims = tuple(2 * (s + pad) for s in size[:3])
            return scene.add_box(name, dimensions=dims, color=OBSTACLE_COLOR, position=at, wxyz=wxyz)
        if p["kind"] == "cylinder":
            return scene.add_cylinder(
                name, radius=size[1] + pad, height=2 * (size[0] + pad), color=OBSTACLE_COLOR, position=at, wxyz=wxyz
            )
        if p["kind"] == "capsule":
            vertices, faces = capsule_mesh((0, 0, -size[0]), (0, 0, size[0]), size[1] + pad)
            return scene.add_mesh_simple(name, vertices, faces, color=OBSTACLE_COLOR, position=at, wxyz=wxyz)
        hull = np.asarray(p["vertices"], dtype=np.float64)
        return scene.add_mesh_simple(
            name, hull.astype(np.float32), _hull_faces(hull), color=OBSTACLE_COLOR, flat_shading=True, position=at, wxyz=wxyz
        )

    def _update_panel(self) -> None:
        with self._lock:
            stats = self.client.stats()
            latest = self.client.latest_solution()
        lines = [f"**{self.instance}**"]
        if stats:
            p50, _, p99 = (v / 1000.0 for v in stats["solve_ns"][:3])
            lines.append(f"rate {stats['rate_hz']:.0f} Hz · solve p50 {p50:.1f} us · p99 {p99:.1f} us")
            lines.append(f"obstacles {stats['obstacles']}")
        clearance = getattr(self, "_min_distance_m", float("nan"))
        lines.append(f"min clearance {clearance * 100:.1f} cm")
        if latest is not None:
            flags = [n for n in ("converged", "near_collision", "out_of_reach", "blocked", "lagging", "held") if getattr(latest, n)]
            lines.append(f"position error {latest.position_error_m * 1000:.2f} mm · {', '.join(flags) or '-'}")
            lines.append(f"escape: {escape_state(latest)}")
        if stats:
            lines.append(
                f"escapes {stats['escape_planned']} planned · {stats['escape_succeeded']} reached"
                f" · {stats['escape_failed']} failed · {stats['escape_replans']} replans"
            )
        self._stats.content = "  \n".join(lines)

    def step(self) -> None:
        """Draws what came since the last step."""
        frame = self.stream.frame()
        if frame is not None:
            self._apply_frame(frame)
        scene = self.stream.scene()
        if scene is not None:
            self._apply_scene(scene)

    def run(self, seconds: Optional[float] = None) -> None:
        """Draws at the frame rate until Ctrl-C (or for ``seconds``)."""
        end = None if seconds is None else time.monotonic() + seconds
        next_panel = 0.0
        try:
            while end is None or time.monotonic() < end:
                started = time.monotonic()
                self.step()
                if started >= next_panel:
                    self._update_panel()
                    next_panel = started + 0.5
                time.sleep(max(0.0, self.period_s - (time.monotonic() - started)))
        except KeyboardInterrupt:
            pass
        finally:
            self.server.stop()


def main(argv: Optional[list[str]] = None) -> int:
    """The ``cik-view`` command."""
    ap = argparse.ArgumentParser(prog="cik-view", description=__doc__.split("\n\n")[0])
    ap.add_argument("--instance", default="ur5", help="service instance (default ur5)")
    ap.add_argument("--host", default="127.0.0.1", help="address to serve on (default 127.0.0.1)")
    ap.add_argument("--port", type=int, default=8080, help="port to serve on (default 8080)")
    ap.add_argument("--rate-hz", type=float, default=30.0, help="frames drawn per second (default 30)")
    ap.add_argument("--seconds", type=float, default=None, help="stop after this long")
    ap.add_argument(
        "--remote", action="store_true", help="the service is on another host, served here by cik-tunnel"
    )
    args = ap.parse_args(argv)
    try:
        viewer = Viewer(args.instance, args.host, args.port, args.rate_hz, args.remote)
    except collisionik.CikError as e:
        print(f"cik-view: {e}", file=sys.stderr)
        return 1
    print(f"cik-view: http://{args.host}:{args.port}/ shows instance {args.instance}", flush=True)
    viewer.run(args.seconds)
    return 0


if __name__ == "__main__":
    sys.exit(main())

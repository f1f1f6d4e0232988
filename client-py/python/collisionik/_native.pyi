"""Type stubs of the native module of ``collisionik``."""

from types import TracebackType
from os import PathLike
from typing import Any, Mapping, Optional, Sequence, Union, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "SCHEMA_VERSION",
    "MAX_CHAINS",
    "MAX_TERMS",
    "topic",
    "Client",
    "Solution",
    "RobotInfo",
    "Pacer",
    "Tick",
    "ServiceProcess",
    "ViewStream",
    "CikError",
    "ConnectError",
    "ServiceAbsentError",
    "SchemaMismatchError",
    "GoalError",
    "ConfigurationError",
    "ObstacleError",
    "WaitTimeoutError",
    "DisconnectedError",
    "ServiceStartError",
]

SCHEMA_VERSION: int
"""Version of the message layouts; a service with another version is refused."""

MAX_CHAINS: int
"""Most end-effector chains a goal can carry."""

MAX_TERMS: int
"""Most objective terms a service may have; a service's own are ``RobotInfo.term_names``."""

_Weights = Union[Sequence[float], Mapping[str, float]]

def topic(instance: str, kind: str) -> str:
    """Full service name of one topic of a service instance, e.g. ``cik/ur5/goal``.

    ``kind`` is any of the instance's services (``goal``, ``solution``, ``status``, ``wake``,
    ...); ValueError names them all for another.
    """

class CikError(Exception):
    """Base class of every CollisionIK client error."""

class ConnectError(CikError):
    """The service could not be connected to."""

class ServiceAbsentError(ConnectError):
    """No service of that instance is running."""

class SchemaMismatchError(ConnectError):
    """The service speaks another schema version."""

class GoalError(CikError):
    """A goal was malformed."""

class ConfigurationError(CikError):
    """A configuration was refused before sending: wrong length, not finite, or outside a joint's limits."""

class ObstacleError(CikError):
    """An obstacle command was malformed or named an unknown obstacle."""

class WaitTimeoutError(CikError):
    """No solution arrived within the timeout."""

class DisconnectedError(CikError):
    """The service went away (the client reconnects on the next call)."""

class ServiceStartError(CikError):
    """The service process could not be started, or exited or stayed silent before it was ready."""

@final
class Tick:
    """One turn of a ``Pacer``."""

    @property
    def slot_ns(self) -> int:
        """The slot this turn is for (CLOCK_MONOTONIC, ns)."""
    @property
    def late_ns(self) -> int:
        """How long after the slot control came back (ns)."""
    @property
    def skipped(self) -> int:
        """Slots skipped just before this one because the loop was behind them."""

@final
class Pacer:
    """A controller's periodic loop on a grid of CLOCK_MONOTONIC.

    Slot ``k`` is at ``k / rate_hz + offset_s``; a slot that has passed when ``sleep`` or
    ``spin`` is called is skipped and counted, never served late.
    """

    def __new__(cls, rate_hz: float, offset_s: float = 0.0) -> "Pacer":
        """Raises ValueError for a rate outside 0.001-100000 Hz or an offset outside the period."""
    def sleep(self) -> Tick:
        """Sleeps (without the GIL) until the next slot."""
    def spin(self) -> Tick:
        """Spins (without the GIL) until the next slot: on time, one core busy."""
    @property
    def period_s(self) -> float:
        """The period (s)."""
    @property
    def offset_s(self) -> float:
        """The offset into every period (s)."""
    @property
    def skipped_total(self) -> int:
        """Slots skipped so far."""

@final
class Solution:
    """One solution of the service: joint positions answering a goal."""

    @property
    def q(self) -> npt.NDArray[np.float64]:
        """Joint positions (rad or m) in the robot's joint order."""
    @property
    def goal_seq(self) -> int:
        """Sequence number of the goal this answers."""
    @property
    def cycle(self) -> int:
        """Solver cycle that produced it."""
    @property
    def solve_time_s(self) -> float:
        """Time spent in the solver (s)."""
    @property
    def flags(self) -> int:
        """Status bits."""
    @property
    def min_distance_m(self) -> float:
        """Smallest link-obstacle distance within the 1 m margin (m); inf if none."""
    @property
    def position_error_m(self) -> float:
        """Largest tip position error (m)."""
    @property
    def rotation_error_rad(self) -> float:
        """Largest tip rotation error (rad)."""
    @property
    def iterations(self) -> int:
        """Optimizer iterations."""
    @property
    def converged(self) -> bool:
        """The optimizer met its tolerance."""
    @property
    def goal_rejected(self) -> bool:
        """The goal was rejected and the previous goal kept."""
    @property
    def near_collision(self) -> bool:
        """A link is within 5 cm of an obstacle."""
    @property
    def stale_goal(self) -> bool:
        """No new goal arrived since the previous solution."""
    @property
    def out_of_reach(self) -> bool:
        """The goal lies beyond the arm's reach (best effort)."""
    @property
    def resynced(self) -> bool:
        """The first solution from a configuration set with ``Client.set_configuration``."""
    @property
    def blocked(self) -> bool:
        """A collision term holds the tip back from its goal."""
    @property
    def lagging(self) -> bool:
        """The velocity bound cut the step: the arm is behind its goal."""
    @property
    def held(self) -> bool:
        """Held, not solved: no goal since the start or the last configuration set."""
    @property
    def escape_planning(self) -> bool:
        """A dead end was found: a way out is being planned (the solver keeps solving)."""
    @property
    def escape_following(self) -> bool:
        """A planned way out is being followed; ``position_error_m`` is to the goal."""
    @property
    def escape_failed(self) -> bool:
        """No way out was found for the goal: the plain solver holds it."""

@final
class RobotInfo:
    """The robot a service solves for."""

    @property
    def name(self) -> str:
        """Robot name."""
    @property
    def joint_names(self) -> list[str]:
        """Joint names in configuration order."""
    @property
    def chains(self) -> list[tuple[str, str]]:
        """Chains as (base link, tip link)."""
    @property
    def start_tip_poses(self) -> list[tuple[list[float], list[float]]]:
        """Pose of each chain's tip at the starting configuration (base frame), as (position
        [x, y, z] in m, quaternion [x, y, z, w]): what relative goals are offsets from."""
    @property
    def dof(self) -> int:
        """Degrees of freedom."""
    @property
    def term_names(self) -> list[str]:
        """Names of the objective terms, in the order of a goal's ``weights``."""
    @property
    def default_weights(self) -> npt.NDArray[np.float64]:
        """The weights the service started with, in the order of ``term_names``."""
    @property
    def link_names(self) -> list[str]:
        """The robot's links (its first 64), the names ``Client.allow_touch`` takes."""
    @property
    def lower(self) -> npt.NDArray[np.float64]:
        """Lower joint limits (rad or m)."""
    @property
    def upper(self) -> npt.NDArray[np.float64]:
        """Upper joint limits (rad or m)."""
    @property
    def velocity(self) -> npt.NDArray[np.float64]:
        """Velocity limits (rad/s or m/s)."""
    @property
    def start(self) -> npt.NDArray[np.float64]:
        """Starting configuration."""

@final
class Client:
    """A connection to a CollisionIK service instance (a context manager)."""

    def __new__(cls, instance: str, timeout: float = 1.0, remote: bool = False) -> "Client":
        """Connects to ``instance``, waiting up to ``timeout`` seconds; ``remote``: served by
        ``cik-tunnel`` (liveness from its status heartbeat)."""
    def __enter__(self) -> "Client":
        """Returns the client."""
    def __exit__(self, *_args: Any) -> bool:
        """Closes the client."""
    def close(self) -> None:
        """Closes the connection."""
    @property
    def is_open(self) -> bool:
        """Whether the client is open."""
    def robot_info(self) -> RobotInfo:
        """The robot: joint names, limits, chains, starting configuration."""
    def set_goal(
        self,
        position: Sequence[float],
        quaternion: Sequence[float] = ...,
        relative: bool = False,
        mode: Optional[str] = None,
        weights: Optional[_Weights] = None,
        escape: Optional[bool] = None,
    ) -> int:
        """Sends the goal of a single-chain robot; returns its sequence number.

        ``weights``: one value per term of ``RobotInfo.term_names``, in that order, or a
        dict {term name: weight} laid over ``RobotInfo.default_weights``. ``escape``: True or
        False switches the escape from dead ends on or off for this goal; None keeps the
        service's default (``cik-service --escape``).
        """
    def set_goals(
        self,
        targets: Sequence[tuple[Sequence[float], Sequence[float]]],
        relative: bool = False,
        mode: Optional[str] = None,
        weights: Optional[_Weights] = None,
        escape: Optional[bool] = None,
    ) -> int:
        """Sends one goal per chain; returns the sequence number."""
    def set_configuration(self, q: Sequence[float]) -> int:
        """Tells the service the robot's measured configuration (one value per joint): the
        solver continues from it, its motion history forgotten, and holds it until the next
        goal. Raises ConfigurationError before sending a bad one; returns the sequence number
        (the answering solution has ``resynced`` set)."""
    def wait_for_goal(self, seq: int, timeout: float = 1.0) -> Solution:
        """Waits for the solution answering goal ``seq``."""
    def wait_solution(self, timeout: float = 1.0) -> Solution:
        """Waits for the next solution."""
    def latest_solution(self) -> Optional[Solution]:
        """The newest solution received, or None."""
    def add_sphere(self, id: int, radius: float, position: Sequence[float], quaternion: Sequence[float] = ...) -> int:
        """Adds (or replaces) a sphere obstacle."""
    def add_box(
        self, id: int, half_extents: Sequence[float], position: Sequence[float], quaternion: Sequence[float] = ...
    ) -> int:
        """Adds (or replaces) a box obstacle."""
    def add_capsule(
        self, id: int, half_length: float, radius: float, position: Sequence[float], quaternion: Sequence[float] = ...
    ) -> int:
        """Adds (or replaces) a capsule obstacle along its local z axis."""
    def add_cylinder(
        self, id: int, half_height: float, radius: float, position: Sequence[float], quaternion: Sequence[float] = ...
    ) -> int:
        """Adds (or replaces) a cylinder obstacle along its local z axis, centred on ``position``:
        ``half_height`` is half its length (m), ``radius`` its radius (m)."""
    def add_point_cloud(
        self, id: int, points: npt.ArrayLike, position: Sequence[float] = ..., quaternion: Sequence[float] = ...
    ) -> int:
        """Adds (or replaces) a point-cloud obstacle from an (N, 3) array."""
    def add_mesh(
        self,
        id: int,
        vertices: npt.ArrayLike,
        triangles: npt.ArrayLike,
        position: Sequence[float] = ...,
        quaternion: Sequence[float] = ...,
        decompose: bool = ...,
    ) -> int:
        """Adds (or replaces) a triangle mesh: ``vertices`` an (N, 3) float64 array (obstacle
        frame, m), ``triangles`` an (M, 3) integer array of vertex indices. The service builds
        one conservative convex hull, or convex parts by decomposition with ``decompose``.
        Raises ObstacleError for an empty mesh, a vertex that is not finite, an index out of
        range or a triangle of zero area."""
    def allow_touch(self, id: int, links: Sequence[str]) -> Optional[int]:
        """Allows these links (``robot_info().link_names``), e.g. the gripper's, to touch
        obstacle ``id`` (the object to grasp): they keep no clearance from it, every other
        link keeps the full clearance. Held like the padding; returns the number of the
        command sent again, or None if ``id`` was not added yet. Raises ObstacleError for an
        unknown link."""
    def add_scene_cloud(
        self,
        id: int,
        points: npt.ArrayLike,
        position: Sequence[float] = ...,
        quaternion: Sequence[float] = ...,
        voxel: float = ...,
        cluster_tolerance: float = ...,
        plane_tolerance: float = ...,
        max_parts: int = ...,
    ) -> int:
        """Adds (or replaces) a scene cloud, a depth camera's whole cloud, from an (N, 3)
        float64 array (obstacle frame, m; position and quaternion the camera's pose): the
        service segments it into convex parts (a slab for the table top, a hull per cluster)
        holding every point; a new cloud with the same id replaces it whole. Settings 0 take
        the service's defaults (voxel 0.01 m, cluster_tolerance the voxel, plane_tolerance
        0.01 m, max_parts 32). Raises ObstacleError for no point, a non-finite point or a
        negative setting; clouds the service refuses are counted in
        ``stats()["shapes_refused"]``."""
    def set_padding(self, id: int, padding: float) -> Optional[int]:
        """Sets the clearance (m, >= 0) kept from obstacle ``id`` beyond its surface, as
        MoveIt's padding does: the service treats it as grown by ``padding`` and reports
        ``min_distance_m`` to that grown surface. Holds for its current shape (sent again) and
        every later add of ``id`` until it is removed; set it before adding to pad from the
        first cycle. Returns the number of the command sent again, or None if ``id`` was not
        added yet. Raises ObstacleError for a negative or non-finite padding."""
    def move_obstacle(self, id: int, position: Sequence[float], quaternion: Sequence[float] = ...) -> None:
        """Moves one obstacle."""
    def move_obstacles(self, moves: Sequence[tuple[int, Sequence[float], Sequence[float]]]) -> None:
        """Moves many obstacles in one sample."""
    def remove_obstacle(self, id: int) -> int:
        """Removes an obstacle this client added."""
    def stats(self) -> dict[str, Any]:
        """The service's latest statistics."""

@final
class ServiceProcess:
    """A running ``cik-service`` child on its own instance (a context manager).

    ``with collisionik.ServiceProcess("ur5") as svc: c = svc.connect()``; on exit the service
    is stopped (SIGTERM, then SIGKILL if it lingers).
    """

    def __new__(
        cls,
        robot: str = "ur5",
        args: Optional[Sequence[str]] = None,
        instance: Optional[str] = None,
        exe: Optional[Union[str, PathLike[str]]] = None,
        timeout: float = 30.0,
    ) -> "ServiceProcess":
        """Starts the service and waits until its status sample names the child.

        Raises ServiceStartError, with the service's last output, if it is not found, exits
        first or stays silent for ``timeout`` seconds.
        """
    def __enter__(self) -> "ServiceProcess":
        """Returns the service."""
    def __exit__(self, *_args: Any) -> bool:
        """Stops the service."""
    def stop(self) -> None:
        """Stops the service and reaps it."""
    def connect(self, timeout: float = 5.0) -> Client:
        """A client connected to the service."""
    @property
    def instance(self) -> str:
        """The instance name."""
    @property
    def pid(self) -> int:
        """The service's process id."""
    @property
    def is_running(self) -> bool:
        """Whether the service runs."""
    @property
    def ready_line(self) -> Optional[str]:
        """The service's ``cik-service: ready ...`` line, or None."""

@final
class ViewStream:
    """Subscriptions to a service instance's view topics (what the service models), read-only."""

    def __new__(cls, instance: str) -> "ViewStream": ...
    def robot_model(self, timeout: float = 1.0) -> dict[str, Any]:
        """The robot's collision capsules in their link frames."""
    def frame(self) -> Optional[dict[str, Any]]:
        """The newest link poses, clearances, tip and goal poses, or None."""
    def scene(self) -> Optional[dict[str, Any]]:
        """The newest obstacles as modelled, or None."""

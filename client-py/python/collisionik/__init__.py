"""Python client of the CollisionIK real-time inverse-kinematics service.

Connect to a running ``cik-service`` instance over iceoryx2 shared memory, send end-effector
goals and obstacles, and receive collision-free joint solutions::

    import collisionik

    with collisionik.Client("ur5") as c:
        seq = c.set_goal([0.05, 0.0, 0.0], relative=True)
        sol = c.wait_for_goal(seq, timeout=0.1)
        print(sol.q, sol.min_distance_m)

``ServiceProcess`` starts a service of one's own (for tests and demos)::

    with collisionik.ServiceProcess("ur5", args=["--rate-hz", "1000"]) as svc:
        c = svc.connect()

Units are SI (metres, radians, seconds), quaternions are (x, y, z, w), poses are in the
robot's base frame, joints in the order of ``Client.robot_info().joint_names``.
"""

from collisionik._native import (
    MAX_CHAINS,
    MAX_TERMS,
    SCHEMA_VERSION,
    CikError,
    Client,
    ConfigurationError,
    ConnectError,
    DisconnectedError,
    GoalError,
    ObstacleError,
    Pacer,
    RobotInfo,
    SchemaMismatchError,
    ServiceAbsentError,
    ServiceProcess,
    ServiceStartError,
    Solution,
    Tick,
    ViewStream,
    WaitTimeoutError,
    topic,
)

__all__ = [
    "MAX_CHAINS",
    "MAX_TERMS",
    "SCHEMA_VERSION",
    "CikError",
    "Client",
    "ConfigurationError",
    "ConnectError",
    "DisconnectedError",
    "GoalError",
    "ObstacleError",
    "Pacer",
    "RobotInfo",
    "SchemaMismatchError",
    "ServiceAbsentError",
    "ServiceProcess",
    "ServiceStartError",
    "Solution",
    "Tick",
    "ViewStream",
    "WaitTimeoutError",
    "topic",
]

"""Type stubs of the native module of `collisionik`."""

__all__ = ["MAX_CHAINS", "SCHEMA_VERSION", "topic"]

SCHEMA_VERSION: int
"""Version of the message layouts; a service with another version is refused."""

MAX_CHAINS: int
"""Most end-effector chains a goal can carry."""

def topic(instance: str, kind: str) -> str:
    """Full service name of one topic of a service instance, e.g. ``cik/ur5/goal``.

    Raises ValueError for an invalid instance name or an unknown kind.
    """

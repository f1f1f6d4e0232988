"""Python client of the CollisionIK real-time inverse-kinematics service."""

from collisionik._native import MAX_CHAINS, SCHEMA_VERSION, topic

__all__ = ["MAX_CHAINS", "SCHEMA_VERSION", "topic"]

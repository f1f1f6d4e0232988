"""The native module loads and converts its errors."""

import pytest

import collisionik


def test_topic_names_are_namespaced() -> None:
    assert collisionik.topic("ur5", "goal") == "cik/ur5/goal"
    assert collisionik.SCHEMA_VERSION >= 1


def test_bad_instance_raises_value_error() -> None:
    with pytest.raises(ValueError, match="instance names"):
        collisionik.topic("a/b", "goal")
    with pytest.raises(ValueError, match="unknown topic kind"):
        collisionik.topic("ur5", "nope")

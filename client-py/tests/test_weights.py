"""Objective weights against the real service: the term names and default weights in
``RobotInfo``, weights as a sequence of one value per term or by name over the defaults,
and typed errors that name what is valid."""

from __future__ import annotations

import math
import time
from typing import Mapping, Sequence, Union

import numpy as np
import pytest

import collisionik
from collisionik import ServiceProcess

OFFSET = [0.05, -0.03, 0.04]


def track(
    c: collisionik.Client, weights: Union[Sequence[float], Mapping[str, float]]
) -> collisionik.Solution:
    """Sends the same relative goal for a while, as a controller would (``weights`` with the
    first), and returns the last solution: the joints move at their velocity limits."""
    sol = None
    for k in range(300):
        seq = c.set_goal(OFFSET, relative=True, weights=weights if k == 0 else None)
        sol = c.wait_for_goal(seq, timeout=2.0)
        assert not sol.goal_rejected, sol
        time.sleep(0.005)
    assert sol is not None
    return sol


def test_robot_info_names_every_term_with_its_default_weight(service: ServiceProcess) -> None:
    with service.connect() as c:
        info = c.robot_info()
        n = len(info.term_names)
        assert 0 < n <= collisionik.MAX_TERMS
        assert len(set(info.term_names)) == n
        assert "ee-position" in info.term_names and "min-velocity" in info.term_names
        w = info.default_weights
        assert w.dtype == np.float64 and w.shape == (n,)
        assert np.all(np.isfinite(w)) and np.all(w >= 0.0)
        # ur5's cik.toml
        assert w[info.term_names.index("ee-position")] == 50.0


def test_weights_as_a_full_sequence(service: ServiceProcess) -> None:
    with service.connect() as c:
        info = c.robot_info()
        sol = track(c, weights=list(info.default_weights))
        assert sol.position_error_m < 1e-3, sol
        n = len(info.term_names)
        with pytest.raises(collisionik.GoalError, match=f"{n} values .*, got 3"):
            c.set_goal(OFFSET, relative=True, weights=[1.0, 2.0, 3.0])
        with pytest.raises(collisionik.GoalError, match=f"{n} numbers"):
            c.set_goal(OFFSET, relative=True, weights="ee-position")  # type: ignore[arg-type]


def test_weights_by_name_are_laid_over_the_defaults(service: ServiceProcess) -> None:
    with service.connect() as c:
        info = c.robot_info()
        # Without the pose terms nothing pulls the tip to the goal: it stays near the start.
        loose = track(c, weights={"ee-position": 0.0, "ee-orientation": 0.0})
        assert loose.position_error_m > 0.02, loose
        # Back to the defaults (by name), the goal is reached again.
        tight = track(c, weights={"ee-position": 50.0, "ee-orientation": 40.0})
        assert tight.position_error_m < 1e-3, tight
        # A bad value is reported with the index of the named term.
        index = info.term_names.index("min-velocity")
        with pytest.raises(collisionik.GoalError, match=f"weight {index} "):
            c.set_goal(OFFSET, relative=True, weights={"min-velocity": math.nan})


def test_an_unknown_term_name_is_a_goal_error_naming_the_valid_ones(service: ServiceProcess) -> None:
    with service.connect() as c:
        info = c.robot_info()
        with pytest.raises(collisionik.GoalError) as e:
            c.set_goal(OFFSET, relative=True, weights={"ee-positon": 1.0})
        message = str(e.value)
        assert "ee-positon" in message
        for name in info.term_names:
            assert name in message, message
        with pytest.raises(collisionik.GoalError, match="term names to numbers"):
            c.set_goal(OFFSET, relative=True, weights={"ee-position": "high"})  # type: ignore[dict-item]

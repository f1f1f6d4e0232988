"""The native module loads and converts its errors."""

import pytest

import collisionik


def test_topic_names_are_namespaced() -> None:
    assert collisionik.topic("ur5", "goal") == "cik/ur5/goal"
    assert collisionik.SCHEMA_VERSION >= 1


def test_every_service_of_an_instance_has_a_topic() -> None:
    # The README's list of an instance's services; the binding derives its own from the
    # schema, so a kind missing there fails here.
    kinds = [
        "version",
        "goal",
        "obstacle-transforms",
        "obstacle-shapes",
        "solution",
        "status",
        "wake",
        "shapes-ready",
        "solution-ready",
    ]
    for kind in kinds:
        assert collisionik.topic("ur5", kind) == f"cik/ur5/{kind}"
    with pytest.raises(ValueError) as e:
        collisionik.topic("ur5", "nope")
    for kind in kinds:
        assert kind in str(e.value)


def test_bad_instance_raises_value_error() -> None:
    with pytest.raises(ValueError, match="instance names"):
        collisionik.topic("a/b", "goal")
    with pytest.raises(ValueError, match="unknown topic kind"):
        collisionik.topic("ur5", "nope")


def test_pacer_ticks_on_its_grid_and_counts_skipped_slots() -> None:
    import time

    pacer = collisionik.Pacer(2000.0, offset_s=0.0001)
    assert pacer.period_s == pytest.approx(0.0005)
    assert pacer.offset_s == pytest.approx(0.0001)
    prev = None
    for k in range(40):
        tick = pacer.sleep() if k % 2 == 0 else pacer.spin()
        assert time.monotonic_ns() >= tick.slot_ns, "returned before its slot"
        assert tick.slot_ns % 500_000 == 100_000, "slot off the grid"
        if prev is not None:
            assert tick.slot_ns - prev.slot_ns == 500_000 * (1 + tick.skipped)
        prev = tick
    before = pacer.skipped_total
    time.sleep(0.005)  # the loop's work overruns by ten periods
    tick = pacer.spin()
    assert tick.skipped >= 9
    assert pacer.skipped_total == before + tick.skipped


def test_pacer_refuses_bad_rates_and_offsets() -> None:
    for rate in (0.0, -1.0, float("nan"), 1e6):
        with pytest.raises(ValueError, match="rate must be between"):
            collisionik.Pacer(rate)
    with pytest.raises(ValueError, match="shorter than the period"):
        collisionik.Pacer(1000.0, offset_s=0.001)
    with pytest.raises(ValueError, match="offset_s must be"):
        collisionik.Pacer(1000.0, offset_s=-0.1)

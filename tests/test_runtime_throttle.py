"""The log throttle the loop nodes use before calling rclpy's (slow) logger."""

from __future__ import annotations

from puma_msgs_py.runtime import Throttle


def test_a_key_passes_once_per_period_and_keys_are_independent() -> None:
    throttle = Throttle(period_s=3600.0)  # an hour: nothing passes twice within this test
    assert throttle.ready("overrun")
    assert not throttle.ready("overrun")
    assert throttle.ready("fault")  # another key has its own period


def test_a_zero_period_lets_every_call_through() -> None:
    throttle = Throttle(period_s=0.0)
    assert all(throttle.ready("overrun") for _ in range(3))

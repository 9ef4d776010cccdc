"""Node-support helpers of the loop nodes: the log throttle and the readiness latch."""

from __future__ import annotations

from puma_msgs_py.runtime import Matched, Throttle


def test_a_key_passes_once_per_period_and_keys_are_independent() -> None:
    throttle = Throttle(period_s=3600.0)  # an hour: nothing passes twice within this test
    assert throttle.ready("overrun")
    assert not throttle.ready("overrun")
    assert throttle.ready("fault")  # another key has its own period


def test_a_zero_period_lets_every_call_through() -> None:
    throttle = Throttle(period_s=0.0)
    assert all(throttle.ready("overrun") for _ in range(3))


class _FakePublisher:
    def __init__(self) -> None:
        self.subscriptions = 0
        self.asked = 0

    def get_subscription_count(self) -> int:
        self.asked += 1
        return self.subscriptions


def test_matched_waits_for_every_expected_subscriber_then_stays_true() -> None:
    # /joint_states: board and recorder subscribe; with both roles present 2 are expected.
    pub = _FakePublisher()
    matched = Matched([(pub, "/joint_states")], ["plant", "board", "recorder"])
    pub.subscriptions = 1
    assert not matched()
    pub.subscriptions = 2
    assert matched()
    pub.subscriptions = 0  # latched: the publisher is not asked again
    asked = pub.asked
    assert matched() and pub.asked == asked

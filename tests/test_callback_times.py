"""A node's callbacks timed: the longest run of each, and of all, for its diagnostics."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from puma_runtime.callback_times import CallbackTimes


def fake_clock(monkeypatch: pytest.MonkeyPatch, readings_ns: list[int]) -> None:
    """perf_counter_ns returns these readings in turn (a start and an end per call); a
    callback takes the clock when it is wrapped, so fake it first."""
    it: Iterator[int] = iter(readings_ns)
    monkeypatch.setattr("time.perf_counter_ns", lambda: next(it))


def test_each_callback_keeps_its_longest_run(monkeypatch: pytest.MonkeyPatch) -> None:
    fake_clock(monkeypatch, [0, 2_000_000, 10_000_000, 10_500_000, 20_000_000, 27_000_000])
    times = CallbackTimes()
    tick = times.timed("tick", lambda: "ticked")
    sensors = times.timed("/sensors", lambda data: data)
    assert tick() == "ticked"  # 2 ms
    assert sensors(b"x") == b"x"  # 0.5 ms
    tick()  # 7 ms: the new longest
    assert times.longest() == ("tick", 7_000_000)
    assert times.as_values() == {
        "longest_callback": "tick",
        "longest_callback_ms": "7.000",
        "callback_max_ms./sensors": "0.500",
        "callback_max_ms.tick": "7.000",
    }


def test_a_shorter_run_leaves_the_longest_alone(monkeypatch: pytest.MonkeyPatch) -> None:
    fake_clock(monkeypatch, [0, 5_000_000, 6_000_000, 7_000_000])
    times = CallbackTimes()
    tick = times.timed("tick", lambda: None)
    tick()
    tick()
    assert times.longest() == ("tick", 5_000_000)


def test_a_callback_that_raises_is_timed_too(monkeypatch: pytest.MonkeyPatch) -> None:
    fake_clock(monkeypatch, [0, 3_000_000])
    times = CallbackTimes()

    def broken() -> None:
        raise RuntimeError("bad")

    with pytest.raises(RuntimeError):
        times.timed("broken", broken)()
    assert times.longest() == ("broken", 3_000_000)


def test_before_any_callback_there_is_no_longest() -> None:
    times = CallbackTimes()
    assert times.longest() == ("", 0)
    times.timed("tick", lambda: None)
    assert times.as_values() == {
        "longest_callback": "tick", "longest_callback_ms": "0.000", "callback_max_ms.tick": "0.000",
    }

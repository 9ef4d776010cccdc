"""Header stamp ↔ nanoseconds ↔ step index (pure; no ROS import).

Every message of the control loop carries the step it belongs to: ``header.stamp`` = t_k = k·h,
h = 5 ms (thesis §2.3's sampling period, 200 Hz). All arithmetic is in integer nanoseconds, so
in lockstep (simulated time) the stamps are exact and a run is bit-reproducible; in wall-clock
mode :func:`ns_to_step` rounds to the nearest step, k = round(t/h), ties up.

A stamp is anything with ``sec`` and ``nanosec`` attributes (``builtin_interfaces/msg/Time``);
:mod:`puma_msgs_py.codecs.messages` builds the message objects.
"""

from __future__ import annotations

import math
from typing import Final, Protocol

from puma_msgs_py.errors import NonFiniteError, StampError

NS_PER_S: Final = 1_000_000_000
#: ``builtin_interfaces/Time.sec`` is an int32.
MAX_STAMP_NS: Final = (2**31 - 1) * NS_PER_S + NS_PER_S - 1


class StampLike(Protocol):
    """``builtin_interfaces/msg/Time`` or ``Duration`` as far as these functions need it."""

    sec: int
    nanosec: int


def seconds_to_ns(seconds: float) -> int:
    """Nanoseconds nearest ``seconds`` (e.g. a period parameter 0.005 → 5 000 000)."""
    if not math.isfinite(seconds):
        raise NonFiniteError(f"time {seconds!r} s is not finite")
    return round(seconds * NS_PER_S)


def ns_to_exact_seconds(ns: int) -> str:
    """``ns`` as a decimal text of seconds with all nine digits (``-1.000000005``): what a
    status value holds when a time must survive the text exactly."""
    sign = "-" if ns < 0 else ""
    return f"{sign}{abs(ns) // NS_PER_S}.{abs(ns) % NS_PER_S:09d}"


def exact_seconds_to_ns(text: str) -> int:
    """The ns of :func:`ns_to_exact_seconds`'s text (any decimal seconds, to the ns);
    :class:`StampError` naming the text if it is not one."""
    negative = text.startswith("-")
    whole, _, fraction = text.removeprefix("-").partition(".")
    if not (whole.isdigit() and (fraction.isdigit() or not fraction)) or len(fraction) > 9:
        raise StampError(f"time {text!r} is not a decimal number of seconds to the ns")
    ns = int(whole) * NS_PER_S + int(fraction.ljust(9, "0"))
    return -ns if negative else ns


def check_period_ns(period_ns: int) -> int:
    """Return ``period_ns`` if it is a positive integer; :class:`StampError` otherwise."""
    if isinstance(period_ns, bool) or not isinstance(period_ns, int) or period_ns <= 0:
        raise StampError(f"step period {period_ns!r} ns is not a positive integer")
    return period_ns


def step_to_ns(step: int, period_ns: int) -> int:
    """Stamp (ns) of step ``step``: k·h. Negative steps raise :class:`StampError`."""
    check_period_ns(period_ns)
    if step < 0:
        raise StampError(f"step {step!r} is negative")
    return step * period_ns


def ns_to_step(ns: int, period_ns: int, max_offset_ns: int | None = None) -> int:
    """Step index of a stamp: k = round(t/h), ties rounded up.

    With ``max_offset_ns`` given, a stamp further than that from k·h raises
    :class:`StampError` (lockstep runs use 0: the stamp must be on the grid).
    """
    check_period_ns(period_ns)
    if ns < 0:
        raise StampError(f"stamp {ns!r} ns is negative")
    step = (ns + period_ns // 2) // period_ns
    if max_offset_ns is not None and abs(ns - step * period_ns) > max_offset_ns:
        raise StampError(
            f"stamp {ns} ns is {ns - step * period_ns:+d} ns from step {step} "
            f"(period {period_ns} ns), more than {max_offset_ns} ns"
        )
    return step


def steps_between(rate_hz: float, period_ns: int, name: str = "rate") -> int:
    """Steps of ``period_ns`` from one event to the next of an event every 1/``rate_hz`` s.

    n = 1/(rate·h) must be a whole number ≥ 1 (to 1e-6 of a step), so that the events fall
    on the step grid: at h = 5 ms, 200 Hz → 1, 50 Hz → 4, 10 Hz → 20. Any other rate
    raises :class:`StampError` naming it, as ``name`` (e.g. ``"parameter clock_hz: rate"``).
    """
    check_period_ns(period_ns)
    if not (math.isfinite(rate_hz) and rate_hz > 0.0):
        raise StampError(f"{name} {rate_hz!r} Hz is not a finite rate > 0")
    steps = NS_PER_S / (rate_hz * period_ns)
    whole = round(steps)
    if whole < 1 or abs(steps - whole) > 1e-6:
        raise StampError(
            f"{name} {rate_hz!r} Hz is not the step rate {NS_PER_S / period_ns:g} Hz divided by "
            f"a whole number (it is every {steps:.6g} steps of {period_ns} ns)"
        )
    return whole


def stamp_to_ns(stamp: StampLike) -> int:
    """Nanoseconds of a ``builtin_interfaces`` Time/Duration: sec·10⁹ + nanosec."""
    return int(stamp.sec) * NS_PER_S + int(stamp.nanosec)


def ns_to_sec_nanosec(ns: int) -> tuple[int, int]:
    """(sec, nanosec) of a non-negative time in ns, as ``builtin_interfaces/Time`` holds it."""
    if isinstance(ns, bool) or not isinstance(ns, int):
        raise StampError(f"stamp {ns!r} is not an integer number of nanoseconds")
    if not 0 <= ns <= MAX_STAMP_NS:
        raise StampError(f"stamp {ns} ns is outside 0..{MAX_STAMP_NS} (int32 seconds)")
    return divmod(ns, NS_PER_S)


__all__ = [
    "MAX_STAMP_NS",
    "NS_PER_S",
    "StampLike",
    "check_period_ns",
    "exact_seconds_to_ns",
    "ns_to_exact_seconds",
    "ns_to_sec_nanosec",
    "ns_to_step",
    "seconds_to_ns",
    "step_to_ns",
    "steps_between",
]

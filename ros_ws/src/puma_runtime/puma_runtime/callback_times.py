"""The longest run of each of a node's callbacks: what holds its executor thread, and for how long.

Plain Python (no rclpy): :meth:`CallbackTimes.timed` wraps a callback so that each call's
duration (``time.perf_counter_ns``, wall) is compared with that callback's longest so far. A
loop node's 200 Hz path shares its executor thread with every other callback of the node, so
the longest of them bounds how late a period can start; the node reports it in its
diagnostics (:meth:`CallbackTimes.as_values`).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any


class CallbackTimes:
    """The longest duration (ns) of each named callback since the node started."""

    __slots__ = ("_longest",)

    def __init__(self) -> None:
        self._longest: dict[str, int] = {}

    def timed(self, name: str, callback: Callable[..., Any]) -> Callable[..., Any]:
        """``callback``, timed under ``name`` (callbacks of one name share their maximum)."""
        longest = self._longest
        longest.setdefault(name, 0)
        clock = time.perf_counter_ns

        def run(*args: Any) -> Any:
            start = clock()
            try:
                return callback(*args)
            finally:
                took = clock() - start
                longest[name] = max(longest[name], took)

        return run

    def longest(self) -> tuple[str, int]:
        """(name, ns) of the longest callback so far; ``("", 0)`` before any."""
        if not self._longest:
            return "", 0
        return max(self._longest.items(), key=lambda item: item[1])

    def as_values(self) -> dict[str, str]:
        """Diagnostic key-values: ``longest_callback`` (its name), ``longest_callback_ms``, and
        ``callback_max_ms.<name>`` for every callback."""
        name, ns = self.longest()
        return {
            "longest_callback": name,
            "longest_callback_ms": f"{ns / 1e6:.3f}",
            **{f"callback_max_ms.{n}": f"{t / 1e6:.3f}" for n, t in sorted(self._longest.items())},
        }


__all__ = ["CallbackTimes"]

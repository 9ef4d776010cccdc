"""The garbage collector's pauses in a node process: how many, and the longest, per generation.

Plain Python (no rclpy). A collection runs on whichever thread allocates when a generation's
threshold is crossed, a loop callback included, and holds the GIL throughout; this shows how
long the longest took (``time.perf_counter_ns``, wall), for the node's diagnostics.
"""

from __future__ import annotations

import gc
import time
from typing import Any

_untimed = False  # True during untimed_collect


def untimed_collect() -> None:
    """A full collection that no :class:`GcPauses` counts: the one at start-up, before
    ``gc.freeze``, which is no pause of a running loop."""
    global _untimed  # noqa: PLW0603 - the flag gc's callbacks read
    _untimed = True
    try:
        gc.collect()
    finally:
        _untimed = False


class GcPauses:
    """Times every collection from :meth:`start` on (a ``gc.callbacks`` entry) until
    :meth:`stop`."""

    def __init__(self) -> None:
        self.collections = [0, 0, 0]  #: collections per generation 0, 1, 2
        self.longest_ns = [0, 0, 0]  #: the longest of each generation (ns)
        self._started = 0

    def start(self) -> None:
        """Begin timing collections (once; a second call changes nothing)."""
        if self._on_gc not in gc.callbacks:
            gc.callbacks.append(self._on_gc)

    def stop(self) -> None:
        """Stop timing collections."""
        if self._on_gc in gc.callbacks:
            gc.callbacks.remove(self._on_gc)

    def _on_gc(self, phase: str, info: dict[str, Any]) -> None:
        if _untimed:
            return
        now = time.perf_counter_ns()
        if phase == "start":
            self._started = now
            return
        generation = int(info["generation"])
        self.collections[generation] += 1
        took = now - self._started
        self.longest_ns[generation] = max(self.longest_ns[generation], took)

    def as_values(self) -> dict[str, str]:
        """Diagnostic key-values: ``gc_collections`` and ``gc_longest_ms`` (generations 0 1 2,
        space-separated)."""
        return {
            "gc_collections": " ".join(map(str, self.collections)),
            "gc_longest_ms": " ".join(f"{ns / 1e6:.3f}" for ns in self.longest_ns),
        }


_PROCESS = GcPauses()


def process_pauses() -> GcPauses:
    """The process's one :class:`GcPauses`, started on first use: collections are the
    process's, so every node of a composed process reports the same figures."""
    _PROCESS.start()
    return _PROCESS


__all__ = ["GcPauses", "process_pauses", "untimed_collect"]

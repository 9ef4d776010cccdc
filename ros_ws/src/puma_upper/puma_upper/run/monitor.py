"""The run monitor: a node in ``puma run``'s own process that watches ``/diagnostics``.

It keeps the latest status of every node, says when the plant has finished the run, and
collects the DSPs' loop statistics and any node's ERROR for the run's summary.
"""

from __future__ import annotations

from typing import Any

from rclpy.node import Node

from puma_msgs_py import topics
from puma_msgs_py.codecs.diagnostics import ERROR, Status, diagnostics_from_msg
from puma_msgs_py.runtime import subscription

DSP_NAMES = tuple(f"dsp{j}" for j in topics.JOINTS)


class RunMonitor(Node):
    """Latest ``/diagnostics`` status per node name, and how many came after the finish."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("run_monitor", **kwargs)
        self.latest: dict[str, Status] = {}
        self.errors: dict[str, str] = {}  #: first ERROR message per node
        self.after_finish: dict[str, int] = {}
        self.finished = False
        subscription(self, topics.DIAGNOSTICS, self._on_diagnostics)

    def _on_diagnostics(self, msg: Any) -> None:
        _, statuses = diagnostics_from_msg(msg)
        for status in statuses:
            self.latest[status.name] = status
            if status.level >= ERROR:
                self.errors.setdefault(status.name, status.message)
            if self.finished:
                self.after_finish[status.name] = self.after_finish.get(status.name, 0) + 1
            elif status.name == "plant" and status.values.get("state") == "finished":
                self.finished = True

    def dsp_reports_in(self) -> bool:
        """True once every DSP has reported after the plant finished (final loop figures)."""
        return all(self.after_finish.get(name, 0) > 0 for name in DSP_NAMES)

    def loop_figures(self) -> dict[str, Any]:
        """The run's loop summary: total ticks and missed periods, worst jitter p99 (ms)."""
        reports = [self.latest[name].values for name in DSP_NAMES if name in self.latest]
        if not reports:
            return {"ticks": 0, "missed": 0, "jitter_p99_ms": None, "jitter_max_ms": None}
        return {
            "ticks": sum(int(r.get("ticks", "0")) for r in reports),
            "missed": sum(int(r.get("missed", "0")) for r in reports),
            "jitter_p99_ms": max(float(r.get("jitter_p99_ms", "0")) for r in reports),
            "jitter_max_ms": max(float(r.get("jitter_max_ms", "0")) for r in reports),
        }


__all__ = ["DSP_NAMES", "RunMonitor"]

"""The run monitor: a node in ``puma run``'s own process that watches ``/diagnostics``.

It keeps the latest status of every node, says when the plant has finished the run, and
collects the DSPs' loop statistics, every fault event (:mod:`puma_msgs_py.faults`) and any
node's ERROR for the run's summary.
"""

from __future__ import annotations

import contextlib
import os
from collections import Counter
from collections.abc import Sequence
from typing import Any

from rclpy.node import Node
from rclpy.task import Future

from puma_analysis.loop import dsp_report_totals
from puma_msgs_py import topics
from puma_msgs_py.codecs.diagnostics import (
    ERROR,
    WARN,
    Status,
    diagnostics_from_msg,
    diagnostics_to_msg,
    process_id,
    status_from_msg,
)
from puma_msgs_py.codecs.stamps import exact_seconds_to_ns
from puma_msgs_py.errors import StampError
from puma_msgs_py.faults import Fault, fault_from_status
from puma_runtime.node import publisher, subscription

DSP_NAMES = tuple(f"dsp{j}" for j in topics.JOINTS)


class RunMonitor(Node):
    """Latest ``/diagnostics`` status per node name, and how many came after the finish.

    A status under the name of a node this run started but from another process (its
    ``process`` value) is not this run's: it is kept in :attr:`foreign` and settles the run.
    The monitor then says so on ``/diagnostics`` under its own name, so the other graph's
    monitor hears this run's operator and stops too, even when this run's nodes were not yet
    discovered there before this run stops them.
    """

    def __init__(self, *, follow_clock: bool = False, **kwargs: Any) -> None:
        super().__init__("operator", **kwargs)  # the run's operator role
        self.latest: dict[str, Status] = {}
        self.errors: dict[str, str] = {}  #: first ERROR message per node
        #: every fault event of the run, in arrival order; those arriving after the plant has
        #: finished are left out (a wall-clock DSP then rightly misses its counts: the end of
        #: the run, not a fault of it)
        self.faults: list[Fault] = []
        self.after_finish: dict[str, int] = {}
        self.finished = False
        self.settled = Future()  #: done once the plant has finished or a node reported ERROR
        subscription(self, topics.DIAGNOSTICS, self._on_diagnostics)
        self._diagnostics = publisher(self, topics.DIAGNOSTICS)
        #: the upper level's latest state on ``/upper/status`` (latched: a late monitor still
        #: has it), ``""`` before any
        self.upper_state = ""
        #: ns on the run's clock at which the first move starts (the upper level's ``start``),
        #: None until it has downloaded one: the origin of injected times and of fault times
        self.move_start_ns: int | None = None
        subscription(self, topics.STATUS, self._on_status)
        #: ``host:pid`` of the process of each node this run started (:meth:`expect`)
        self._processes: dict[str, str] = {self.get_name(): process_id()}
        #: node name → the other process heard under it: another graph on the domain
        self.foreign: dict[str, str] = {}
        #: ns on the run's clock of the latest step (``follow_clock`` only): the stamp of
        #: ``/joint_states``, which the plant publishes every step
        self.clock_ns: int | None = None
        if follow_clock:
            subscription(self, topics.JOINT_STATES, self._on_state)

    def expect(self, name: str, process: str) -> None:
        """Node ``name`` of this run runs in ``process`` (``host:pid``): a status under that
        name from another process belongs to another graph (:attr:`foreign`)."""
        self._processes[name] = process

    def _is_foreign(self, status: Status) -> bool:
        expected = self._processes.get(status.name)
        if expected is None or not status.process or status.process == expected:
            return False
        if status.name not in self.foreign:
            first = not self.foreign
            self.foreign[status.name] = status.process
            if first:
                self._announce_cross_talk()
            self._settle()
        return True

    def _announce_cross_talk(self) -> None:
        status = Status(self.get_name(), WARN, self.cross_talk(), {"state": "stopping"})
        stamp_ns = self.get_clock().now().nanoseconds
        self._diagnostics.publish(diagnostics_to_msg(stamp_ns, [status]))

    def cross_talk(self) -> str:
        """``""``, or the sentence naming a node of another graph heard under this run's name."""
        if not self.foreign:
            return ""
        name, process = next(iter(self.foreign.items()))
        domain = os.environ.get("ROS_DOMAIN_ID", "0")
        return (
            f"another graph runs on ROS_DOMAIN_ID {domain}: {self.get_namespace().rstrip('/')}/"
            f"{name} is heard from process {process}, not from this run's "
            f"{self._processes[name]}; give each run its own domain (unset ROS_DOMAIN_ID and "
            "puma run claims a free one) or a namespace"
        )

    def _on_status(self, msg: Any) -> None:
        status = status_from_msg(msg)
        if self._is_foreign(status):
            return
        values = status.values
        self.upper_state = values.get("state", "")
        start = values.get("start", "")
        if start and self.move_start_ns is None:
            with contextlib.suppress(StampError):  # not a time: no origin from it
                self.move_start_ns = exact_seconds_to_ns(start)

    def _on_state(self, msg: Any) -> None:
        self.clock_ns = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec

    @property
    def move_time_s(self) -> float | None:
        """s since the first move's start on the run's clock (negative before it; None until
        the move is downloaded and a step heard; ``follow_clock`` only)."""
        if self.clock_ns is None or self.move_start_ns is None:
            return None
        return (self.clock_ns - self.move_start_ns) / 1e9

    def _on_diagnostics(self, msg: Any) -> None:
        _, statuses = diagnostics_from_msg(msg)
        for status in statuses:
            if self._is_foreign(status):
                continue  # none of this run's: not its state, not its fault
            fault = fault_from_status(status)
            if fault is not None:  # an event, not a node's state
                if not self.finished:
                    self.faults.append(fault)
                continue
            self.latest[status.name] = status
            if status.level >= ERROR:
                self.errors.setdefault(status.name, status.message)
                self._settle()
            if self.finished:
                self.after_finish[status.name] = self.after_finish.get(status.name, 0) + 1
            elif status.name == "plant" and status.values.get("state") == "finished":
                self.finished = True
                self._settle()

    def _settle(self) -> None:
        if not self.settled.done():
            self.settled.set_result(True)

    def serious_faults(self) -> list[Fault]:
        """The faults that spoil the run (ERROR level: all kinds but the warnings)."""
        return [f for f in self.faults if f.serious]

    def dsp_reports_in(self) -> bool:
        """True once every DSP has reported after the plant finished (final loop figures)."""
        return all(self.after_finish.get(name, 0) > 0 for name in DSP_NAMES)

    def twins(self, names: Sequence[str]) -> str:
        """``""``, or the sentence naming a node of ``names`` that two nodes on the domain
        share (name and namespace): another graph probably runs on this ``ROS_DOMAIN_ID``, and
        the two answer each other's messages."""
        counts = Counter(self.get_node_names_and_namespaces())
        for (name, namespace), count in sorted(counts.items()):
            if name in names and count > 1:
                domain = os.environ.get("ROS_DOMAIN_ID", "0")
                return (
                    f"{count} nodes named {namespace.rstrip('/')}/{name} on ROS_DOMAIN_ID "
                    f"{domain}: another graph may run on this domain; give each its own "
                    "(unset ROS_DOMAIN_ID and puma run claims a free one) or a namespace"
                )
        return ""

    def waiting(self, names: Sequence[str]) -> str:
        """Why a run has not started, from the latest statuses: each of ``names`` (the graph's
        nodes) that reports ``ready`` False with its message, then those never heard from;
        ``""`` if none. E.g. ``"plant: waiting for the brake release; recorder: waiting for
        discovery: /joint_states 0 of 1 publishers"``."""
        clauses = [
            f"{name}: {self.latest[name].message}" for name in names
            if name in self.latest and self.latest[name].values.get("ready") == "False"
        ]
        silent = [name for name in names if name not in self.latest]
        if silent:
            clauses.append(f"no status heard from {', '.join(silent)}")
        return "; ".join(clauses)

    def real_time_factor(self) -> float | None:
        """Simulated seconds per wall second from step 0 to the end (None before the end)."""
        plant = self.latest.get("plant")
        if plant is None or "wall_s" not in plant.values:
            return None
        wall = float(plant.values["wall_s"])
        return float(plant.values["sim_s"]) / wall if wall > 0.0 else None

    def loop_figures(self, sim: bool) -> dict[str, Any]:
        """The run's loop summary: ticks and missed periods of the DSPs, worst jitter (ms), and
        each node's longest callback (:meth:`longest_callbacks`).

        ``sim``: a lockstep run, whose jitter and callback times are no wall-clock figures
        (None).
        """
        totals = dsp_report_totals(
            {name: self.latest[name].values for name in DSP_NAMES if name in self.latest}
        ) or {"ticks": 0, "missed": 0}
        return {
            "ticks": totals["ticks"],
            "missed": totals["missed"],
            "jitter_p99_ms": None if sim else totals.get("jitter_p99_ms"),
            "jitter_max_ms": None if sim else totals.get("jitter_max_ms"),
            "real_time_factor": self.real_time_factor(),
            "longest_callback_ms": None if sim else self.longest_callbacks(),
        }

    def longest_callbacks(self) -> dict[str, dict[str, Any]]:
        """Each node's longest callback so far, from its latest status: ``{node: {"callback":
        name, "ms": duration}}`` (the loop nodes and the recorder report it; a status whose
        figure is not a number is left out)."""
        longest = {}
        for name, status in sorted(self.latest.items()):
            try:
                ms = float(status.values["longest_callback_ms"])
            except (KeyError, ValueError):
                continue  # not reported, or not a number (a foreign node's status)
            longest[name] = {"callback": status.values.get("longest_callback", ""), "ms": ms}
        return longest


__all__ = ["DSP_NAMES", "RunMonitor"]

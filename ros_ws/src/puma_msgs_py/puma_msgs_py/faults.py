"""Faults: one event each, the same record in every node, in the recording and in ``puma run``.

A fault is published the moment it happens as a ``/diagnostics`` status of its node whose
values carry ``fault`` (the :class:`FaultKind`) and ``fault_t`` (s on the run's clock); the
message is the one-sentence detail. The 1 Hz status reports carry no ``fault`` key, so a
reader (the run monitor, ``puma report``) tells events from reports by that key alone.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Any

from puma_msgs_py.codecs.diagnostics import ERROR, WARN, Status


class FaultKind(enum.StrEnum):
    """What a fault is about."""

    TOLERANCE = "tolerance"  #: a joint left its path tolerance; the move is aborted
    SATURATION = "saturation"  #: a command sat on the amplifier's rail for saturation_s
    LAW = "law"  #: the law gave a non-finite output; the last good word is held
    ADAPTATION = "adaptation"  #: an adaptive law fell back to its last good design
    HOMING = "homing"  #: no index pulse within the homing budget
    SENSOR_TIMEOUT = "sensor_timeout"  #: a DSP got no fresh counts; it outputs 0 V
    WATCHDOG = "watchdog"  #: the board braked a joint whose DSP went silent
    LIMIT = "limit"  #: a joint hit its hard stop
    KILLED = "killed"  #: a node process was killed (an injected fault)
    STALLED = "stalled"  #: a node process was stopped for a while (an injected fault)


WARNING_KINDS = frozenset({FaultKind.SATURATION, FaultKind.LIMIT, FaultKind.ADAPTATION})
"""Kinds published at WARN level (the run goes on); every other kind is an ERROR."""

BRAKING_KINDS = frozenset({
    FaultKind.LAW, FaultKind.SENSOR_TIMEOUT, FaultKind.WATCHDOG, FaultKind.KILLED,
    FaultKind.STALLED,
})
"""Serious kinds after which a joint cannot hold position (its law, its counts or its DSP are
gone): the upper level applies the brakes whatever its ``abort_action``."""


_KINDS = frozenset(FaultKind)


@dataclass(frozen=True, slots=True)
class Fault:
    """One fault: when (ns on the run's clock), where (node name), what kind, one sentence."""

    t_ns: int
    kind: FaultKind
    detail: str
    node: str = ""

    @property
    def serious(self) -> bool:
        """True at ERROR level (every kind but :data:`WARNING_KINDS`): it spoils the run."""
        return self.kind not in WARNING_KINDS

    @property
    def summary(self) -> str:
        """``node: kind: detail``, the run's outcome when this fault ends it."""
        return f"{self.node}: {self.kind}: {self.detail}"

    def reaction(self, abort_action: str) -> str:
        """What the upper level does to the arm after this serious fault: ``abort_action``
        (``hold`` or ``brake``), but ``brake`` if the fault leaves a joint unable to hold."""
        return "brake" if self.kind in BRAKING_KINDS else abort_action

    def as_dict(self, origin_ns: int = 0) -> dict[str, Any]:
        """The JSON form of ``puma run``'s ``"faults"`` list; ``time`` in s from ``origin_ns``
        on the run's clock (``puma run``: the first move's start)."""
        return {"time": (self.t_ns - origin_ns) / 1e9, "node": self.node, "kind": str(self.kind),
                "detail": self.detail}


def fault_status(fault: Fault, hardware_id: str = "") -> Status:
    """The ``/diagnostics`` status that publishes ``fault`` (see the module notes)."""
    level = ERROR if fault.serious else WARN
    values = {"fault": str(fault.kind), "fault_t": repr(fault.t_ns / 1e9)}
    return Status(fault.node, level, fault.detail, values, hardware_id)


def fault_from_status(status: Status) -> Fault | None:
    """The fault a status publishes, or None for a periodic report (or an unknown kind)."""
    kind = status.values.get("fault")
    if kind is None or kind not in _KINDS:
        return None
    try:
        t_ns = round(float(status.values.get("fault_t", "nan")) * 1e9)
    except (ValueError, OverflowError):
        t_ns = 0
    return Fault(t_ns, FaultKind(kind), status.message, status.name)


__all__ = [
    "BRAKING_KINDS", "WARNING_KINDS", "Fault", "FaultKind", "fault_from_status", "fault_status",
]

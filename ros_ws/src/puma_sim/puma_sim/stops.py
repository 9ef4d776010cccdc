"""Hard-stop arrivals as faults: the plant's per-step limit hits → one event per arrival.

:meth:`puma_sim.plant.Plant.step` reports, per joint, whether the joint was held at its
hard stop during the step. A joint *arriving* there is one :class:`~puma_msgs_py.faults.Fault`
(WARN: the plant holds it and the run goes on); staying there is not a new one. The plant node
and the offline loop both use this, so they report the same events.
"""

from __future__ import annotations

from collections.abc import Sequence

from puma_msgs_py.faults import Fault, FaultKind


class StopArrivals:
    """Turns each step's limit hits into arrival faults."""

    def __init__(self) -> None:
        self._at_stop = [False, False, False]

    def update(self, hits: Sequence[bool], t_ns: int, step: int) -> list[Fault]:
        """Faults for the joints that arrived at a stop in this step (``t_ns`` its end)."""
        if not (any(hits) or any(self._at_stop)):
            return []  # the usual step: nothing at a stop, before or now
        faults = [
            Fault(t_ns, FaultKind.LIMIT, f"joint {j} hit its hard stop at step {step}")
            for j, (hit, was) in enumerate(zip(hits, self._at_stop, strict=True), start=1)
            if hit and not was
        ]
        self._at_stop = [bool(hit) for hit in hits]
        return faults


__all__ = ["StopArrivals"]

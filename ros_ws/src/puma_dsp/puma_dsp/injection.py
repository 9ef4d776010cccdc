"""Injected faults, applied around a DSP's control law (``--inject nan:lawJ@T``).

:class:`NanFrom` wraps a law so that its output is NaN from a given time on: it exercises the
controller's handling of a non-finite output end to end (the DAC word held, one law fault
reported) while the controller itself carries no injection. :func:`inject_nan` wraps the law a
controller holds; the DSP node and the offline loop call it where they build the controller.
"""

from __future__ import annotations

import math
from collections.abc import Callable

from puma_dsp.controller import JointController
from puma_dsp.identification.rls import Rls
from puma_dsp.laws import ControlLaw, Reference, Supervised


class NanFrom:
    """``law`` with its output replaced by NaN from ``from_ns`` on.

    The wrapped law is stepped every sample as before, so its state and its ``fault`` stay
    those of the unwrapped law; only the volts returned change. A law has no clock, so the time
    of a step is read from ``now_ns``: the controller's time of the sample being controlled
    (:attr:`~puma_dsp.controller.JointController.t_ns`).

    Parameters
    ----------
    law : ControlLaw
        The law to wrap; its name, h, fault and estimator show through.
    from_ns : int
        The first time (ns, the controller's clock) at which the output is NaN.
    now_ns : callable
        Returns the time (ns) of the step being taken, or None while there is none to count
        (the output is then the law's).
    """

    __slots__ = ("_from_ns", "_law", "_now_ns")

    def __init__(
        self, law: ControlLaw, from_ns: int, now_ns: Callable[[], int | None]
    ) -> None:
        self._law = law
        self._from_ns = from_ns
        self._now_ns = now_ns

    @property
    def law(self) -> ControlLaw:
        """The wrapped law."""
        return self._law

    @property
    def from_ns(self) -> int:
        """The first time (ns) at which the output is NaN."""
        return self._from_ns

    @property
    def name(self) -> str:
        """The wrapped law's registry name."""
        return self._law.name

    @property
    def h(self) -> float:
        """The wrapped law's sampling interval (s)."""
        return self._law.h

    @property
    def fault(self) -> str:
        """The wrapped law's fallback sentence ("" if it has none or cannot fall back)."""
        return self._law.fault if isinstance(self._law, Supervised) else ""

    @property
    def estimator(self) -> Rls | None:
        """The wrapped law's estimator, if it has one (for the DSP's diagnostics)."""
        estimator = getattr(self._law, "estimator", None)
        return estimator if isinstance(estimator, Rls) else None

    def reset(self) -> None:
        """Reset the wrapped law."""
        self._law.reset()

    def step(self, measurement: float, reference: Reference) -> float:
        """The wrapped law's step; its volts (V) before ``from_ns``, NaN from then on."""
        volts = self._law.step(measurement, reference)
        now = self._now_ns()
        return math.nan if now is not None and now >= self._from_ns else volts

    def __repr__(self) -> str:
        return f"NanFrom({self._law!r}, from_ns={self._from_ns!r})"


def inject_nan(controller: JointController, from_ns: int) -> None:
    """Make ``controller``'s law give NaN from ``from_ns`` (ns) after the start of the first
    move it was given (``--inject nan:lawJ@T``: T s after the move's start, in either clock).

    Wraps the law the controller holds in :class:`NanFrom`, timed by the controller's sample
    time; a law assigned to the controller later is not wrapped.
    """
    def since_move_start() -> int | None:
        start = controller.first_move_start_ns
        return None if start is None else controller.t_ns - start

    controller.law = NanFrom(controller.law, from_ns, since_move_start)


__all__ = ["NanFrom", "inject_nan"]

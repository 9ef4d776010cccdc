"""A DSP's safety checks, sample by sample: path tolerance, lasting saturation, fault events.

What a controller cabinet does besides control (and what ros2_control's
joint_trajectory_controller does with its path tolerance): while a move executes, a joint whose
error |q* − q| leaves ``path_tolerance_rad`` aborts the move and holds where it is; a command
that stays on the amplifier's rail for ``saturation_s`` is flagged. Each such fact is one
:class:`~puma_msgs_py.faults.Fault` (time, kind, one sentence), raised once per episode and
never as an exception: the DSP node publishes it at once on ``/diagnostics`` and the run
collects it.

No ROS and no clock here: time comes in as ``now_ns``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from puma_msgs_py.faults import Fault, FaultKind


class SafetyError(ValueError):
    """A safety setting with a bad value; the message names it."""


@dataclass(frozen=True, slots=True)
class SafetySettings:
    """A DSP's safety limits.

    Attributes
    ----------
    path_tolerance_rad : float
        Largest |q* − q| (rad) allowed while a move executes; 0 switches the check off.
    saturation_s : float
        A command on the rail (|u| at the law's limit) for this long (s) is reported; > 0.
    """

    path_tolerance_rad: float = 0.0
    saturation_s: float = 0.5

    def __post_init__(self) -> None:
        tolerance = self.path_tolerance_rad
        if not (math.isfinite(tolerance) and tolerance >= 0.0):
            raise SafetyError(
                f"path tolerance {tolerance!r} rad must be a finite number >= 0 (0 = off)"
            )
        if not (math.isfinite(self.saturation_s) and self.saturation_s > 0.0):
            raise SafetyError(f"saturation time {self.saturation_s!r} s must be finite and > 0")


class Supervisor:
    """The per-sample checks of one joint; each returns an event once per episode.

    Parameters
    ----------
    settings
        The limits.
    h_ns
        The sampling period (ns): saturation is timed in samples.
    u_limit
        The rail (V) the law clamps its output to.
    """

    def __init__(self, settings: SafetySettings, h_ns: int, u_limit: float) -> None:
        self.settings = settings
        self._rail = u_limit
        self._saturation_samples = max(1, math.ceil(settings.saturation_s * 1e9 / h_ns))
        self._on_rail = 0
        self._nan_episode = False

    def tolerance(self, now_ns: int, error: float) -> Fault | None:
        """An event if |error| (rad) exceeds the path tolerance (the caller aborts the move)."""
        tolerance = self.settings.path_tolerance_rad
        if tolerance > 0.0 and not abs(error) <= tolerance:
            return Fault(
                now_ns, FaultKind.TOLERANCE,
                f"error {error:+.4g} rad outside the path tolerance {tolerance:g} rad at "
                f"t = {now_ns / 1e9:.3f} s; move aborted, holding position",
            )
        return None

    def saturation(self, now_ns: int, volts: float) -> Fault | None:
        """An event when the command has been on the rail for ``saturation_s``."""
        if abs(volts) >= self._rail:
            self._on_rail += 1
            if self._on_rail == self._saturation_samples:
                return Fault(
                    now_ns, FaultKind.SATURATION,
                    f"command on the {math.copysign(self._rail, volts):+g} V rail for "
                    f"{self.settings.saturation_s:g} s (t = {now_ns / 1e9:.3f} s)",
                )
        else:
            self._on_rail = 0
        return None

    def non_finite(self, now_ns: int, detail: str) -> Fault | None:
        """An event for the first non-finite law output of an episode (re-armed by
        :meth:`finite`)."""
        if self._nan_episode:
            return None
        self._nan_episode = True
        return Fault(now_ns, FaultKind.LAW, detail)

    def finite(self) -> None:
        """A finite output: the next non-finite one starts a new episode."""
        self._nan_episode = False


__all__ = ["SafetyError", "SafetySettings", "Supervisor"]

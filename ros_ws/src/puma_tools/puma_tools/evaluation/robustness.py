"""The robustness sweep (thesis §7.1: "the amount of variation permitted in the tuning
parameters or control gains before the closed-loop system becomes unstable").

Every tuning parameter of the law's gains class is scaled at once by a factor s, each joint from
its preset, by one rule per parameter found by asking the law itself (:func:`parameter_rules`):
``fixed`` (declared ``tuning=False``: a safeguard such as the pole radius a redesign must
respect, or a fact of the run such as the trajectory time a schedule is laid over; held; a
limit on a swept gain, such as MRAC's Kp and Kd bounds, scales with it instead),
``held`` (a whole
number the law refuses a millionth off: horizons, windows, switches), ``time_constant`` (a
preset in (0, 1) the law refuses at 1 + 1e-6: a pole or forgetting factor p, scaled in its
time constant, p → p^(1/s), so it stays inside (0, 1)) or ``scale`` (p → s·p). A factor at
which a law cannot be built counts as a failure.

An arm fails (:func:`arm_verdict`) when its closed loop is unstable, the thesis's criterion:
a loop fault (a non-finite law output held, a board fault); a command on the amplifier's rail
for the DSP's ``saturation_s`` (0.5 s) or a joint on its hard stop (the loop has lost
control); a non-finite angle; or an oscillation still growing at the end of the final hold
(the error's span about its straight-line trend in the last :data:`HOLD_WINDOW_S` more than
:data:`GROWTH` × that in the window before it, and over :data:`OSCILLATION_FLOOR_RAD`). A
larger error that decays, or a static error still converging, is not a failure: those are
graded by the other criteria.
The robustness factor is the largest s with every factor up to s passing × s and ÷ s (1 if the
smallest fails; inf for a law with nothing to vary). It is graded. Beside it, each swept
parameter alone, the others at their presets, at the grade edges :data:`PARAMETER_FACTORS`:
which parameter limits the law.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from puma_dsp.laws import LawError, law_info, make_law, preset_gains
from puma_msgs_py.faults import FaultKind
from puma_tools.evaluation.grading import ROBUSTNESS_BANDS

DEFAULT_FACTORS = (1.5, 2.0, 3.0, 5.0, 10.0)
"""The sweep's factors s (each run × s and ÷ s)."""

PARAMETER_FACTORS = tuple(sorted(ROBUSTNESS_BANDS))
"""The factors s of the one-parameter-at-a-time sweeps (each × s and ÷ s): the robustness
grade's edges, so each parameter's factor says the grade it alone would earn."""

HOLD_WINDOW_S = 0.5
"""s: the last window of the run (the final hold), compared with the window before it."""
OSCILLATION_FLOOR_RAD = 1e-3
"""rad: an oscillation growing below this span (peak to peak about the trend) is not counted
as instability: a tenth of the transient grade-1 edge, far above the sensors' resolution
(≈ 1e-5 rad)."""
GROWTH = 1.05
"""An oscillation is growing if its span in the last window is more than this many times the
span in the window before (5 %: above rounding and a steady wobble's window-to-window
difference; an unstable pair of poles e-folding in 2 s gives 1.28)."""
UNSTABLE_FAULTS = frozenset({FaultKind.SATURATION, FaultKind.LIMIT})
"""The warnings that mean an arm lost control: a command on its rail for ``saturation_s``, a
joint on its hard stop."""

KINDS = ("scale", "time_constant", "held", "fixed")
HELD_KINDS = ("held", "fixed")
"""The kinds kept at their preset."""

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True, slots=True)
class ParameterRule:
    """How one parameter of one joint scales: its name, kind (:data:`KINDS`) and preset."""

    name: str
    kind: str
    preset: float

    def scaled(self, factor: float) -> float:
        """The parameter at sweep factor ``factor`` (> 0)."""
        if self.kind == "scale":
            return self.preset * factor
        if self.kind == "time_constant":
            return float(self.preset ** (1.0 / factor))
        return self.preset  # held, fixed


def _refused(law: str, joint: int, name: str, value: float) -> bool:
    """True if ``law`` on ``joint`` cannot be built with ``name`` = ``value`` ("": presets)."""
    try:
        make_law(law, joint, gains={name: value} if name else None)
    except (LawError, ArithmeticError):
        return True
    return False


@functools.cache
def parameter_rules(law: str, joint: int) -> tuple[ParameterRule, ...]:
    """The rule of every parameter of ``law`` on ``joint`` (1-3), in the gains class's order.

    A law that its presets cannot build has nothing to probe: every parameter is ``scale``d
    (the campaign reports the law's failure itself).
    """
    rules = []
    presets = preset_gains(law, joint)
    probe = not _refused(law, joint, "", 0.0)
    for spec in law_info(law).gains.SPECS:
        value = presets[spec.name]
        nudge = 1e-6 * max(1.0, abs(value))
        if not spec.tuning:
            kind = "fixed"
        elif not probe:
            kind = "scale"
        elif value.is_integer() and all(
            _refused(law, joint, spec.name, value + d) for d in (nudge, -nudge)
        ):
            kind = "held"
        elif 0.0 < value < 1.0 and _refused(law, joint, spec.name, 1.0 + 1e-6):
            kind = "time_constant"
        else:
            kind = "scale"
        rules.append(ParameterRule(spec.name, kind, value))
    return tuple(rules)


def sweep_parameters(law: str) -> dict[str, str]:
    """``{parameter: kind}`` of ``law`` (joint 1's; the kinds agree across joints)."""
    return {rule.name: rule.kind for rule in parameter_rules(law, 1)}


def swept_parameters(law: str) -> tuple[str, ...]:
    """The parameters of ``law`` a sweep varies (not :data:`HELD_KINDS`), in the gains' order."""
    return tuple(name for name, kind in sweep_parameters(law).items() if kind not in HELD_KINDS)


def scaled_gains(law: str, joint: int, factor: float, only: str | None = None) -> dict[str, float]:
    """The gains of ``law`` on ``joint`` with every parameter at sweep factor ``factor``, or
    with parameter ``only`` at it and the others at their presets."""
    return {
        rule.name: rule.scaled(factor) if only is None or rule.name == only else rule.preset
        for rule in parameter_rules(law, joint)
    }


def buildable(law: str, gains: Sequence[dict[str, float]]) -> str:
    """"" if ``law`` builds on joints 1-3 with ``gains``, else the refusal's sentence."""
    for joint, joint_gains in enumerate(gains, start=1):
        try:
            make_law(law, joint, gains=joint_gains)
        except (LawError, ArithmeticError) as error:
            return f"not buildable: {error}"
    return ""


@dataclass(frozen=True, slots=True)
class ArmFigures:
    """What the verdict needs of one arm's error e (K, 3) rad: per joint, the peak |e| (for the
    report) and the span (max − min) of e about its straight-line trend in the last window of
    the final hold and in the window before it."""

    peak: tuple[float, ...]
    hold_span: tuple[float, ...]
    earlier_span: tuple[float, ...]

    @classmethod
    def of(cls, error: FloatArray, h: float) -> ArmFigures:
        """From the error of the whole measured move, sampled every ``h`` s."""
        n = max(3, round(HOLD_WINDOW_S / h))
        with np.errstate(all="ignore"):
            peak = np.max(np.abs(error), axis=0)
        last = _wobble_span(error[-n:], error.shape[1])
        earlier = _wobble_span(error[-2 * n:-n], error.shape[1]) if len(error) >= 2 * n \
            else np.full(error.shape[1], np.inf)
        return cls(tuple(float(p) for p in peak), tuple(float(s) for s in last),
                   tuple(float(s) for s in earlier))


def _wobble_span(window: FloatArray, joints: int) -> FloatArray:
    """Per joint, max − min of ``window`` (n, joints) about its least-squares line; NaN if not
    finite."""
    if not np.all(np.isfinite(window)):
        return np.full(joints, np.nan)
    t = np.arange(len(window), dtype=np.float64)
    with np.errstate(all="ignore"):
        slope, offset = np.polyfit(t, window, 1)
        wobble = window - (np.outer(t, slope) + offset)
    span: FloatArray = np.max(wobble, axis=0) - np.min(wobble, axis=0)
    return span


def arm_verdict(arm: ArmFigures, faults: Sequence[str], lost: Sequence[str] = ()) -> str:
    """"" if the arm's closed loop is stable, else why not (one sentence).

    ``faults``: the run's loop faults; ``lost``: its warnings of lost control
    (:data:`UNSTABLE_FAULTS`).
    """
    if faults:
        return f"fault: {faults[0]}"
    if lost:
        return f"lost control: {lost[0]}"
    for j, (peak, span, earlier) in enumerate(
        zip(arm.peak, arm.hold_span, arm.earlier_span, strict=True)
    ):
        if not (math.isfinite(peak) and math.isfinite(span)):
            return f"joint {j + 1}: non-finite error"
        if span > OSCILLATION_FLOOR_RAD and span > GROWTH * earlier:
            return (f"joint {j + 1}: a growing oscillation, {span:.3g} rad peak to peak about "
                    f"its trend in the last {HOLD_WINDOW_S:g} s against {earlier:.3g} rad in "
                    f"the {HOLD_WINDOW_S:g} s before")
    return ""


def robustness_factor(factors: Sequence[float], passed: dict[float, bool]) -> float:
    """The largest of ``factors`` (ascending) up to which every factor passed (1.0 if the
    first failed; inf if there are none, i.e. nothing to vary)."""
    if not factors:
        return math.inf
    best = 1.0
    for factor in sorted(factors):
        if not passed[factor]:
            break
        best = factor
    return best


__all__ = [
    "DEFAULT_FACTORS",
    "GROWTH",
    "HELD_KINDS",
    "HOLD_WINDOW_S",
    "KINDS",
    "OSCILLATION_FLOOR_RAD",
    "PARAMETER_FACTORS",
    "UNSTABLE_FAULTS",
    "ArmFigures",
    "ParameterRule",
    "arm_verdict",
    "buildable",
    "parameter_rules",
    "robustness_factor",
    "scaled_gains",
    "sweep_parameters",
    "swept_parameters",
]

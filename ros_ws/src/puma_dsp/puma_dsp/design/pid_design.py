"""PD by pole cancellation and Ziegler-Nichols PID tuning (thesis §4.1, eq. 4.6-4.15).

The gains both produce, :class:`PdGains` and :class:`PidGains`, are declared here, below the
laws that step them (:mod:`puma_dsp.laws.pid`).

The plant is a joint's ZOH model G(z) (:meth:`puma_description.linear.LinearJointModel.zoh`).

PD (§4.1.1.2). The PD of eq. (4.7) is, eq. (4.10),

    Gc(z) = (Kp·h + Kd)·(z − c)/(h·z),   c = Kd/(Kp·h + Kd),

so its zero c fixes the ratio Kp/Kd = (1 − c)/(c·h). Placing c on the slow open-loop pole
cancels it; the velocity-error constant of the compensated loop G0 = Gc·G,

    Kv = (1/h)·lim_{z→1} (z − 1)·G0(z) = Kp·Kv_plant    (Gc(1) = Kp; 1/s),

with Kv_plant = (1/h)·lim (z − 1)·G(z) = b/a2 for eq. (2.33), then fixes Kp. After the
cancellation this is the thesis's form Kv = (Kp·h + Kd)·(1 − c)·Kv_plant/h, which for joint 1
is 2.1178·(Kp·h + Kd).

PID (§4.1.2.2, after Ziegler and Nichols). The ultimate-sensitivity method (Table 4.2) closes a
P loop u = K·e on the model and raises K to Kmax, where the loop oscillates steadily, with period
Tp; then Kg = 0.6·Kmax, Ti = Tp/2, Td = Tp/8. The transient-response method (Table 4.1) reads the
steepest slope R (rad/(V·s)) of the open-loop unit-step response and the delay L (s) where the
tangent there crosses zero; then Kg = 1.2/(R·L), Ti = 2·L, Td = L/2. For these type-1 joints the
step response tends to the ramp R·(t − L) with R = b/a2 and L = a1/a2 (eq. 2.33: the sum of the
two motor time constants).

Both are run on the ZOH *linear* model, the model every design of chapter 4 is made on: it is
linear, so "oscillates" does not depend on amplitude, pose, gravity or the ±40 V rails as it
would on the nonlinear plant. On this model the method gives Kmax ≈ 3028, 5193, 2610 V/rad and
Tp ≈ 0.081, 0.107, 0.075 s, not the thesis's printed 2000, 2500, 2000 V/rad and 0.45, 0.55,
0.3 s (whose Ti = Tp/2 and Td = Tp/8 are nevertheless those of its tuned PID preset).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from numbers import Real
from types import MappingProxyType
from typing import ClassVar

import numpy as np
import scipy  # submodules load on first use: no scipy.signal in a PID DSP
from numpy.typing import NDArray

from puma_description.linear import DiscreteModel, linear_models
from puma_description.parameters import PlantParameters, load_parameters
from puma_dsp.design.frequency import DesignError, velocity_constant
from puma_dsp.gains import DEFAULT_H, GainError, Gains, check_value, gain

FloatArray = NDArray[np.float64]


class PdGains(Gains):
    """Gains of the PD law, eq. (4.6): G_c(s) = Kp + Kd·s (:class:`puma_dsp.laws.pid.PdLaw`)."""

    LAW: ClassVar[str] = "pd"

    kp: float = gain("V/rad", source="eq. 4.6")
    """Proportional gain Kp."""
    kd: float = gain("V·s/rad", source="eq. 4.6")
    """Derivative gain Kd."""


class PidGains(Gains):
    """Gains of the PID law, eq. (4.11): Kg·[e + (h/Ti)·Σe + (Td/h)·Δe]
    (:class:`puma_dsp.laws.pid.PidLaw`)."""

    LAW: ClassVar[str] = "pid"

    kg: float = gain("V/rad", source="eq. 4.11")
    """Loop gain Kg."""
    ti: float = gain("s", positive=True, source="eq. 4.11")
    """Integral time Ti."""
    td: float = gain("s", source="eq. 4.11")
    """Derivative time Td."""


PdSet = tuple[PdGains, PdGains, PdGains]

THESIS_PD_GAINS: Mapping[str, PdSet] = MappingProxyType(
    {
        "slow": (PdGains(24.0, 0.57), PdGains(24.0, 0.679), PdGains(24.0, 0.48)),
        "overdamped": (PdGains(48.0, 1.14), PdGains(60.0, 1.7), PdGains(48.0, 0.96)),
        "tracking": (PdGains(84.0, 1.995), PdGains(84.0, 2.38), PdGains(84.0, 1.68)),
    }
)
"""The three PD gain sets of thesis §4.1.1.2, joints 1-3 (Kp V/rad, Kd V·s/rad).

``slow``: the first design, Fig 4.3a-b ("the settling time is long"); ``overdamped``: Kv raised,
Fig 4.4a-b ("a fast, overdamped response, with a low static error"); ``tracking``: retuned for
the cubic-spline trajectory, Fig 4.5a-c (peak errors 0.12, 0.19, 0.12 rad), the shipped ``pd``
preset. Every set keeps Kp/Kd ≈ 42.1, 35.3, 50, i.e. PD zeros 0.826, 0.850, 0.800: on the ZOH
poles 0.827 and 0.801 of joints 1 and 3, but not on joint 2's 0.903 (that needs Kp/Kd ≈ 21.46).
"""

DEFAULT_ULTIMATE_DURATION = 20.0
"""How long (s) each trial P loop is simulated in :func:`ultimate_sensitivity`."""

DEFAULT_STEP_DURATION = 2.0
"""How long (s) the open-loop step response is simulated in :func:`transient_response`."""


@dataclass(frozen=True)
class UltimateSensitivity:
    """The stability boundary of the P loop (Table 4.2).

    Attributes
    ----------
    kmax : float
        The ultimate gain Kmax (V/rad): the P loop oscillates steadily.
    tp : float
        The period of that oscillation Tp (s).
    """

    kmax: float
    tp: float


@dataclass(frozen=True)
class TransientResponse:
    """The reaction curve of the open-loop unit-step response (Table 4.1).

    Attributes
    ----------
    slope : float
        The steepest slope R (rad/(V·s)) of the response q(t) to a 1 V step.
    delay : float
        The delay L (s): where the tangent of slope R crosses q = 0.
    """

    slope: float
    delay: float


def _checked(label: str, value: object, unit: str, *, positive: bool = True) -> float:
    """:func:`check_value` raising :class:`DesignError`."""
    try:
        return check_value(label, value, unit, positive=positive)
    except GainError as error:
        raise DesignError(str(error)) from None


def _sampling(model: DiscreteModel, h: float | None) -> float:
    """``h`` (s) checked against the model's own interval; None means the model's."""
    if h is None:
        return model.h
    h = _checked("sampling interval h", h, "s")
    if not math.isclose(h, model.h, rel_tol=1e-12):
        raise DesignError(
            f"sampling interval h is {h!r} s but the model was sampled at {model.h!r} s"
        )
    return h


def _padded(model: DiscreteModel) -> FloatArray:
    """G(z)'s numerator as long as its denominator: coefficients of z⁻¹ for lfilter."""
    num = np.zeros(len(model.den))
    num[len(model.den) - len(model.num) :] = model.num
    return num


def joint_model(
    joint: int, h: float = DEFAULT_H, params: PlantParameters | None = None
) -> DiscreteModel:
    """The ZOH model of ``joint`` (1-3) at interval ``h`` (s); ``params`` default to the shipped."""
    if isinstance(joint, bool) or not isinstance(joint, int) or joint not in (1, 2, 3):
        raise DesignError(f"joint is {joint!r}; it must be 1, 2 or 3")
    h = _checked("sampling interval h", h, "s")
    return linear_models(params or load_parameters())[joint - 1].zoh(h)


def slow_pole(model: DiscreteModel) -> float:
    """The largest pole of G(z) strictly inside (0, 1): the one the PD cancels (dimensionless)."""
    inside = [p for p in model.poles if 0.0 < p < 1.0 - 1e-9]
    if not inside:
        raise DesignError(f"the model has no real pole in (0, 1); its poles are {model.poles}")
    return max(inside)


def pd_zero(gains: PdGains, h: float) -> float:
    """The zero c = Kd/(Kp·h + Kd) of the PD of eq. (4.10) (dimensionless); h in s."""
    h = _checked("sampling interval h", h, "s")
    scale = gains.kp * h + gains.kd
    if scale == 0.0:
        raise DesignError("the PD zero Kd/(Kp·h + Kd) is undefined for kp = kd = 0")
    return gains.kd / scale


def velocity_error_constant(model: DiscreteModel, gains: PdGains, h: float | None = None) -> float:
    """Kv = (1/h)·lim_{z→1} (z − 1)·Gc(z)·G(z) (1/s) of the PD loop, §4.1.1.2.

    Gc(z) = ((Kp·h + Kd)·z − Kd)/(h·z) (eq. 4.8); h (s) defaults to the model's.
    """
    h = _sampling(model, h)
    pd_num = [gains.kp * h + gains.kd, -gains.kd]
    pd_den = [h, 0.0]
    return velocity_constant(np.polymul(pd_num, model.num), np.polymul(pd_den, model.den), h)


def pd_by_pole_cancellation(
    model: DiscreteModel, pole: float, kv: float, h: float | None = None
) -> PdGains:
    """The PD whose zero cancels ``pole`` and whose loop has velocity-error constant ``kv``.

    Kp = kv/Kv_plant with Kv_plant = (1/h)·lim (z − 1)·G(z), since Gc(1) = Kp; and
    Kd = c·Kp·h/(1 − c) with c = ``pole``, from c = Kd/(Kp·h + Kd) (eq. 4.10).

    Parameters
    ----------
    model : DiscreteModel
        The joint's ZOH model G(z), type 1 (one pole at z = 1).
    pole : float
        The open-loop pole to cancel, in (0, 1) (:func:`slow_pole`).
    kv : float
        The velocity-error constant (1/s), > 0.
    h : float or None
        The PD's sampling interval (s): the model's (None) or equal to it.

    Raises
    ------
    DesignError
        ``pole`` outside (0, 1), ``kv`` not a finite positive number, ``h`` not the model's,
        or a model that is not type 1; the message names the parameter.
    """
    h = _sampling(model, h)
    if isinstance(pole, bool) or not isinstance(pole, Real) or not 0.0 < float(pole) < 1.0:
        raise DesignError(f"pd design pole is {pole!r}; it must lie strictly between 0 and 1")
    kv = _checked("pd design kv", kv, "1/s")
    c = float(pole)
    kp = kv / velocity_constant(model.num, model.den, h)
    return PdGains(kp=kp, kd=c * kp * h / (1.0 - c))


def proportional_loop_error(model: DiscreteModel, kp: float, samples: int) -> FloatArray:
    """The error e(k) (rad) of the loop u(k) = kp·e(k) on G(z) after a 1 rad reference pulse.

    E(z)/R(z) = 1/(1 + kp·G(z)) = den/(den + kp·num): the law reads q(k) and its u(k) is held
    over the next interval, as in the DSP loop; r(0) = 1 rad, r(k) = 0 after. k = 0 … samples − 1;
    kp in V/rad. After the pulse the loop runs free, so e(k) is the sum of its modes alone: a
    reference *step* would do as well in exact arithmetic (the type-1 loop's error tends to
    0), but in floating point it leaves a ~1e-15 rad floor that hides a slow growth or decay.
    """
    kp = _checked("proportional gain kp", kp, "V/rad", positive=False)
    if isinstance(samples, bool) or not isinstance(samples, int) or samples < 1:
        raise DesignError(f"samples is {samples!r}; it must be a positive integer")
    closed = np.asarray(model.den) + kp * _padded(model)
    pulse = np.zeros(samples)
    pulse[0] = 1.0
    return np.asarray(scipy.signal.lfilter(model.den, closed, pulse), dtype=np.float64)


def _log_growth(e: FloatArray) -> float:
    """ln of the RMS of the last quarter of ``e`` over that of the quarter before (> 0: growing)."""
    if not np.all(np.isfinite(e)):
        return math.inf  # overflowed: it grew
    quarter = e.size // 4
    early, late = e[-2 * quarter : -quarter], e[-quarter:]
    a, b = float(np.max(np.abs(early))), float(np.max(np.abs(late)))
    if b == 0.0:
        return -math.inf
    if a == 0.0:
        return math.inf
    # Normalise before squaring so that neither a decayed nor a grown response under/overflows.
    rms_ratio = float(np.linalg.norm(late / b) / np.linalg.norm(early / a))
    return math.log(b) - math.log(a) + math.log(rms_ratio)


def _period(e: FloatArray, h: float) -> float:
    """The mean interval (s) between upward zero crossings of the second half of ``e``."""
    tail = e[e.size // 2 :]
    index = np.flatnonzero((tail[:-1] < 0.0) & (tail[1:] >= 0.0))
    if index.size < 2:
        raise DesignError("the P loop at the ultimate gain does not oscillate about zero")
    crossings = index + tail[index] / (tail[index] - tail[index + 1])  # linear interpolation
    return float((crossings[-1] - crossings[0]) / (index.size - 1) * h)


def ultimate_sensitivity(
    model: DiscreteModel,
    *,
    duration: float = DEFAULT_ULTIMATE_DURATION,
    rtol: float = 1e-4,
) -> UltimateSensitivity:
    """Kmax and Tp of the P loop on ``model`` by simulation (ultimate-sensitivity method).

    Each trial gain K runs :func:`proportional_loop_error` for ``duration`` s and counts as
    unstable when the RMS error of the last quarter exceeds that of the quarter before. K is
    doubled (or halved) from 1 V/rad to bracket the boundary, then bisected until the bracket
    is narrower than ``rtol``·K; Kmax is its midpoint. Tp is the mean spacing of the upward
    zero crossings of the error at Kmax, over the second half of the run.

    Raises
    ------
    DesignError
        ``duration`` shorter than 40 samples or ``rtol`` outside (0, 1) (naming it); a loop
        that stays stable up to 1e12 V/rad or does not oscillate at Kmax.
    """
    duration = _checked("ultimate-sensitivity duration", duration, "s")
    samples = round(duration / model.h)
    if samples < 40:
        raise DesignError(f"ultimate-sensitivity duration is {duration!r} s; it must be ≥ 40·h")
    rtol = _checked("ultimate-sensitivity rtol", rtol, "")
    if rtol >= 1.0:
        raise DesignError(f"ultimate-sensitivity rtol is {rtol!r}; it must be < 1")

    def grows(k: float) -> bool:
        return _log_growth(proportional_loop_error(model, k, samples)) > 0.0

    high = 1.0
    while not grows(high):
        if high > 1e12:
            raise DesignError(f"the P loop stays stable up to {high:g} V/rad")
        high *= 2.0
    low = high / 2.0
    while grows(low):  # only if 1 V/rad is beyond the boundary already
        if low < 1e-12:
            raise DesignError(f"the P loop is unstable down to {low:g} V/rad")
        low, high = low / 2.0, low
    while high - low > rtol * high:
        middle = 0.5 * (low + high)
        low, high = (low, middle) if grows(middle) else (middle, high)
    kmax = 0.5 * (low + high)
    at_kmax = proportional_loop_error(model, kmax, samples)
    return UltimateSensitivity(kmax, _period(at_kmax, model.h))


def ultimate_gain_and_period(
    joint: int,
    h: float = DEFAULT_H,
    params: PlantParameters | None = None,
    *,
    duration: float = DEFAULT_ULTIMATE_DURATION,
    rtol: float = 1e-4,
) -> UltimateSensitivity:
    """:func:`ultimate_sensitivity` on the ZOH model of ``joint`` (1-3) at ``h`` (s)."""
    return ultimate_sensitivity(joint_model(joint, h, params), duration=duration, rtol=rtol)


def ziegler_nichols_pid(kmax: float, tp: float) -> PidGains:
    """Table 4.2's PID row: Kg = 0.6·Kmax (V/rad), Ti = Tp/2, Td = Tp/8 (s)."""
    kmax = _checked("ziegler-nichols kmax", kmax, "V/rad")
    tp = _checked("ziegler-nichols tp", tp, "s")
    return PidGains(kg=0.6 * kmax, ti=tp / 2.0, td=tp / 8.0)


def transient_response(
    model: DiscreteModel, duration: float = DEFAULT_STEP_DURATION
) -> TransientResponse:
    """R and L of the open-loop unit-step response of ``model``, simulated for ``duration`` s.

    The slope is the steepest sample-to-sample difference (q(k+1) − q(k))/h; the tangent goes
    through the midpoint of that pair. The ZOH samples are exact samples of the continuous
    response, so once the transients have died the secant *is* the asymptote R·(t − L).

    Raises
    ------
    DesignError
        ``duration`` not positive or shorter than 2 samples, or a response that never rises.
    """
    duration = _checked("transient-response duration", duration, "s")
    samples = round(duration / model.h) + 1
    if samples < 3:
        raise DesignError(f"transient-response duration is {duration!r} s; it must be ≥ 2·h")
    q = np.asarray(scipy.signal.lfilter(_padded(model), model.den, np.ones(samples)), np.float64)
    slopes = np.diff(q) / model.h
    k = int(np.argmax(slopes))
    slope = float(slopes[k])
    if not slope > 0.0:
        raise DesignError("the open-loop step response never rises: no reaction curve")
    return TransientResponse(slope, (k + 0.5) * model.h - 0.5 * float(q[k] + q[k + 1]) / slope)


def ziegler_nichols_transient_pid(slope: float, delay: float) -> PidGains:
    """Table 4.1's PID row: Kg = 1.2/(R·L) (V/rad), Ti = 2·L, Td = L/2 (s).

    ``slope`` R in rad/(V·s), ``delay`` L in s.
    """
    slope = _checked("ziegler-nichols slope", slope, "rad/(V·s)")
    delay = _checked("ziegler-nichols delay", delay, "s")
    return PidGains(kg=1.2 / (slope * delay), ti=2.0 * delay, td=delay / 2.0)


__all__ = [
    "DEFAULT_STEP_DURATION",
    "DEFAULT_ULTIMATE_DURATION",
    "THESIS_PD_GAINS",
    "PdGains",
    "PidGains",
    "TransientResponse",
    "UltimateSensitivity",
    "joint_model",
    "pd_by_pole_cancellation",
    "pd_zero",
    "proportional_loop_error",
    "slow_pole",
    "transient_response",
    "ultimate_gain_and_period",
    "ultimate_sensitivity",
    "velocity_error_constant",
    "ziegler_nichols_pid",
    "ziegler_nichols_transient_pid",
]

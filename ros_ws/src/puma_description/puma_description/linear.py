"""The decoupled linear joint models (thesis §2.4, eq. 2.33) and the holding voltages (§2.5).

Ignoring coupling and gravity, each joint is Q(s)/V(s) = b / (s³ + a1 s² + a2 s) with

    b = kt/(L·Ia),   a1 = R/L + H/Ia,   a2 = (R·H + ke·N·kt)/(L·Ia).

Their zero-order-hold discretisations at the sampling interval h are what the thesis's fixed
controllers are designed on (chapter 4).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy  # submodules load on first use: no scipy.signal in a PID DSP
from numpy.typing import ArrayLike, NDArray

from puma_description.dynamics import Dynamics, Payload
from puma_description.parameters import JOINTS, ParameterError, PlantParameters


@dataclass(frozen=True)
class DiscreteModel:
    """A ZOH-sampled joint model G(z) = gain·Π(z − zeros)/Π(z − poles) at interval ``h`` (s)."""

    h: float
    num: tuple[float, ...]
    den: tuple[float, ...]
    gain: float
    zeros: tuple[float, ...]
    poles: tuple[float, ...]


@dataclass(frozen=True)
class LinearJointModel:
    """Q(s)/V(s) = b/(s³ + a1 s² + a2 s) of one joint (rad per V); b in rad/(V·s³)."""

    joint: int
    b: float
    a1: float
    a2: float

    def continuous(self) -> scipy.signal.TransferFunction:
        """The continuous-time transfer function (scipy.signal)."""
        return scipy.signal.TransferFunction([self.b], [1.0, self.a1, self.a2, 0.0])

    def zoh(self, h: float) -> DiscreteModel:
        """The zero-order-hold discretisation at interval ``h`` (s)."""
        if not (math.isfinite(h) and h > 0.0):
            raise ParameterError(f"sampling interval h must be finite and > 0 s, got {h!r}")
        num, den, _ = scipy.signal.cont2discrete(([self.b], [1.0, self.a1, self.a2, 0.0]), h, "zoh")
        num = np.trim_zeros(np.atleast_1d(np.squeeze(num)), "f")
        zeros, poles, gain = scipy.signal.tf2zpk(num, den)
        return DiscreteModel(
            h=h,
            num=tuple(float(c) for c in num),
            den=tuple(float(c) for c in den),
            gain=float(gain),
            zeros=_real_sorted(zeros),
            poles=_real_sorted(poles),
        )


def _real_sorted(roots: NDArray[np.complex128]) -> tuple[float, ...]:
    """Roots that are real (as these models' are), largest first."""
    if np.any(np.abs(np.imag(roots)) > 1e-9 * np.maximum(1.0, np.abs(roots))):
        raise ParameterError(f"expected real roots, got {roots}")
    return tuple(sorted((float(r) for r in np.real(roots)), reverse=True))


def linear_models(params: PlantParameters) -> tuple[LinearJointModel, ...]:
    """The three joints' models from the motor parameters (eq. 2.33)."""
    m = params.motors
    models = []
    for j in range(JOINTS):
        r, ind, ia, h = m.resistance[j], m.inductance[j], m.actuator_inertia[j], m.friction[j]
        kt, emf = m.torque_constant[j], m.emf_constant[j] * m.gear_ratio[j]
        models.append(
            LinearJointModel(
                joint=j + 1,
                b=kt / (ind * ia),
                a1=r / ind + h / ia,
                a2=(r * h + emf * kt) / (ind * ia),
            )
        )
    return tuple(models)


def holding_voltages(
    params: PlantParameters, q: ArrayLike, payload: Payload | None = None
) -> NDArray[np.float64]:
    """Motor voltages (V) that hold the arm still at ``q`` (rad): V = R·G(q)/kt (test 2b).

    At rest the back-EMF is zero and the current must supply the gravity torque G(q).
    """
    gravity = Dynamics(params, payload=payload).gravity(q)
    m = params.motors
    volts: NDArray[np.float64] = gravity * np.asarray(m.resistance) / np.asarray(m.torque_constant)
    return volts

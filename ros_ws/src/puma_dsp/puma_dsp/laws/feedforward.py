"""The computed-torque feedforward (thesis §6.2.1, eq. 6.1-6.6): the inverse of the arm + motor
model along the desired trajectory.

The plant (:mod:`puma_sim.plant`, the thesis's nine-state model of §2.2) is, per joint j,

    L_j di_j/dt = V_j − R_j i_j − e_j q̇_j            (e_j = ke_j·N_j, V·s/rad at the joint)
    F = kt∘i = M(q) q̈ + c(q, q̇) + G(q) + H q̇       (M = D + diag Ia)

so the voltage that makes the arm follow q*(t) exactly is

    V_j = (L_j/kt_j)·dF_j/dt + (R_j/kt_j)·F_j + e_j·q̇*_j                             (6.6)

with F = F(q*, q̇*, q̈*) the inverse-dynamics torque and, by the chain rule along the desired
trajectory, dF/dt = ∂F/∂q·q̇* + ∂F/∂q̇·q̈* + ∂F/∂q̈·q⃛* = M q⃛* + Ṁ q̈* + ċ + Ġ + H q̈*: the
directional derivative of F at (q*, q̇*, q̈*) along (q̇*, q̈*, q⃛*). Eq. 6.6 thus needs the
desired jerk q⃛* (the thesis's "desired rate of change of the joint accelerations"). The
thesis estimates q̇*, q̈*, q⃛* with forward differences of the downloaded positions
(eq. 6.3-6.5, :func:`forward_differences`).

Printed-equation errors (OCR'd text, derived here instead): eq. 6.1-6.2 and 6.6 print D⁻¹
where D must stand (V = P(y) + D ẏ_{7..9} with D = diag(L/kt)·M), and their y7…y9 are the
accelerations whose *rates* ẏ7…ẏ9 enter (the voltage sets di/dt, hence dF/dt and the jerk);
eq. 6.5 prints y7* = (y7(k+1)* − y7(k)*)/h, which is ẏ7*.

Each DSP computes only its own joint's row, but from all three joints' desired states: the
:class:`~puma_dsp.laws.base.Reference` field ``ahead`` (rows k … k+3 of the setpoint table).

The directional derivative is taken by complex-step differentiation: the very term functions
the plant integrates (:func:`~puma_description.dynamics.inertia_terms`, ``coriolis_terms``,
``gravity_terms``) are evaluated once at (q* + iε q̇*, q̇* + iε q̈*, q̈* + iε q⃛*), whose real part
is F and imaginary part ε·dF/dt, both exact to rounding for ε = 1e-20 (the terms are
polynomials in sines and cosines, analytic in their arguments). One evaluation in complex
arithmetic needs no hand-derived Ḋ, ċ, Ġ to get wrong.
"""

from __future__ import annotations

import cmath
import functools
from collections.abc import Sequence
from math import isfinite, nan
from typing import NamedTuple

from puma_description.dynamics import (
    NOMINAL,
    DynamicsConstants,
    ModelVariant,
    Payload,
    coriolis_terms,
    gravity_terms,
    inertia_terms,
    trig,
)
from puma_description.parameters import PlantParameters, load_parameters
from puma_dsp.gains import GainError
from puma_dsp.laws.base import Reference, finite_inputs
from puma_dsp.laws.model_gains import MODEL_JOINTS

Vector = tuple[float, float, float]

_EPS = 1e-20
"""The complex step ε: far below rounding of every term, far above underflow."""

_ROW = ((0, 1, 2), (1, 3, 4), (2, 4, 5))
"""Indices into :class:`~puma_description.dynamics.Inertia` of row j of the symmetric D."""

AHEAD_ROWS = 4
"""Table rows the forward differences need: samples k, k+1, k+2, k+3."""


class Desired(NamedTuple):
    """The desired state of all three joints at sample k: rad, rad/s, rad/s², rad/s³."""

    q: Vector
    qd: Vector
    qdd: Vector
    qddd: Vector


def forward_differences(ahead: Sequence[Sequence[float]], h: float) -> Desired:
    """q*, q̇*, q̈*, q⃛* at sample k from the positions at k … k+3, eq. 6.3-6.5 chained.

    q̇*(k+i) = (q(k+i+1) − q(k+i))/h (6.3), q̈*(k+i) = (q̇*(k+i+1) − q̇*(k+i))/h (6.4),
    q⃛*(k) = (q̈*(k+1) − q̈*(k))/h (6.5, printed with y7 for ẏ7). These are centred on
    k + ½, k + 1 and k + 3/2, ahead of sample k: the lead cancels most of the zero-order
    hold's delay (u(k) acts over [k, k+1]), which is why they track better than the exact
    derivatives at sample k, by about q̇·h/2 in position (standard move, ideal sensors: peak
    error on joint 1 1.4e-4 rad with these, 1.1e-3 rad with the exact derivatives).

    Parameters
    ----------
    ahead : sequence of 4 (or more) rows of 3 floats
        Desired positions (rad) of joints 1-3 at samples k, k+1, k+2, k+3.
    h : float
        The sampling interval (s).
    """
    p0, p1, p2, p3 = ahead[0], ahead[1], ahead[2], ahead[3]
    inv = 1.0 / h
    v0 = ((p1[0] - p0[0]) * inv, (p1[1] - p0[1]) * inv, (p1[2] - p0[2]) * inv)
    v1 = ((p2[0] - p1[0]) * inv, (p2[1] - p1[1]) * inv, (p2[2] - p1[2]) * inv)
    v2 = ((p3[0] - p2[0]) * inv, (p3[1] - p2[1]) * inv, (p3[2] - p2[2]) * inv)
    a0 = ((v1[0] - v0[0]) * inv, (v1[1] - v0[1]) * inv, (v1[2] - v0[2]) * inv)
    a1 = ((v2[0] - v1[0]) * inv, (v2[1] - v1[1]) * inv, (v2[2] - v1[2]) * inv)
    s0 = ((a1[0] - a0[0]) * inv, (a1[1] - a0[1]) * inv, (a1[2] - a0[2]) * inv)
    return Desired((p0[0], p0[1], p0[2]), v0, a0, s0)


@functools.cache
def _plant_parameters() -> PlantParameters:
    return load_parameters()


class JointInverse:
    """Row j of the inverse of the nine-state arm + motor model: the volts of eq. 6.6.

    Parameters
    ----------
    joint : int
        The joint (1-3) whose row is computed.
    variant : ModelVariant
        Scale factors of the internal model (gravity, link inertia, friction); the motor
        constants R, L, kt, ke·N are always the nominal ones.
    params : PlantParameters or None
        The arm's data; None loads the shipped ``puma560.yaml`` (the plant's own file).
    payload : Payload or None
        A point mass on link 3 the model includes (a known load), or None.
    """

    __slots__ = ("_dyn", "_emf", "_friction", "_ia", "_j", "_lk", "_rk", "_row")

    def __init__(
        self,
        joint: int,
        variant: ModelVariant = NOMINAL,
        params: PlantParameters | None = None,
        payload: Payload | None = None,
    ) -> None:
        if isinstance(joint, bool) or not isinstance(joint, int) or joint not in MODEL_JOINTS:
            raise GainError(
                f"computed-torque model joint {joint!r} is not a primary joint; it must be 1-3"
            )
        p = params if params is not None else _plant_parameters()
        j = joint - 1
        mot = p.motors
        self._dyn = DynamicsConstants.build(p, variant, payload)
        self._j = j
        self._row = _ROW[j]
        self._ia = self._dyn.actuator_inertia[j]
        self._friction = self._dyn.friction[j]  # N·m·s/rad
        self._lk = mot.inductance[j] / mot.torque_constant[j]  # H·A/(N·m): V per N·m/s
        self._rk = mot.resistance[j] / mot.torque_constant[j]  # Ω·A/(N·m): V per N·m
        self._emf = mot.emf_constant[j] * mot.gear_ratio[j]  # V·s/rad at the joint

    @property
    def joint(self) -> int:
        """The joint (1-3) whose row this is."""
        return self._j + 1

    @property
    def constants(self) -> DynamicsConstants:
        """The internal model's parameter groups (variant applied)."""
        return self._dyn

    def torque_and_rate(self, desired: Desired) -> tuple[float, float]:
        """(F_j, dF_j/dt) (N·m, N·m/s) along the desired trajectory, by one complex step."""
        q, w, a, s = desired
        e = _EPS
        t = trig(complex(q[1], e * w[1]), complex(q[2], e * w[2]), cmath.sin, cmath.cos)
        wc1, wc2, wc3 = complex(w[0], e * a[0]), complex(w[1], e * a[1]), complex(w[2], e * a[2])
        ac = (complex(a[0], e * s[0]), complex(a[1], e * s[1]), complex(a[2], e * s[2]))
        d = inertia_terms(self._dyn, t)
        r0, r1, r2 = self._row
        j = self._j
        force = (
            d[r0] * ac[0]
            + d[r1] * ac[1]
            + d[r2] * ac[2]
            + self._ia * ac[j]
            + coriolis_terms(self._dyn, t, wc1, wc2, wc3)[j]
            + gravity_terms(self._dyn, t)[j]
            + self._friction * (wc1, wc2, wc3)[j]
        )
        return force.real, force.imag / e

    def volts(self, desired: Desired) -> float:
        """V_j of eq. 6.6 (V): (L/kt)·dF/dt + (R/kt)·F + ke·N·q̇* for joint j; unclamped."""
        force, rate = self.torque_and_rate(desired)
        return self._lk * rate + self._rk * force + self._emf * desired.qd[self._j]


@functools.lru_cache(maxsize=32)
def joint_inverse(
    joint: int, variant: ModelVariant = NOMINAL, payload_kg: float = 0.0
) -> JointInverse:
    """The :class:`JointInverse` of ``joint`` on the shipped parameters (cached; immutable),
    with ``payload_kg`` (> 0) at the parameter file's payload position (the wrist centre, where
    the plant puts it)."""
    if payload_kg == 0.0:
        return JointInverse(joint, variant)
    params = _plant_parameters()
    return JointInverse(joint, variant, params, Payload(payload_kg, params.payload_position))


def _finite_rows(ahead: Sequence[Sequence[float]]) -> bool:
    for row in ahead:
        for x in row:
            if not isfinite(x):
                return False
    return True


class Feedforward:
    """The computed-torque feedforward of one joint, with its rule for samples with no table.

    With ``reference.ahead`` (≥ 4 rows): eq. 6.6 on the forward differences of rows k … k+3.

    Without it (homing, the approach, no move downloaded — the DSP then knows only its own
    joint's setpoint): eq. 6.6 with the own joint at (reference.q, .qd, .qdd) and zero jerk,
    and the other joints at rest at their *last known desired positions* (those of the last
    table row seen; the calibration pose q = 0 before any). Chosen over "no feedforward" so
    that the law still holds the arm against gravity while the table is absent (0 V would let
    joint 2 fall, 13.7 V of gravity at q = 0); the other joints' positions only shift the
    gravity and coupling terms, which a feedback layer corrects. The zero jerk omits
    (L/kt)·M·q⃛: a few 10 mV for a 0.5 rad approach quintic over 2 s (q⃛ ≤ 60·Δq/T³).

    :meth:`volts` is pure; :meth:`remember` commits a sample's positions once the law has
    accepted its output, so a rejected sample leaves the state exactly as it was.
    """

    __slots__ = ("_h", "_j", "_known", "_model")

    def __init__(self, model: JointInverse, h: float) -> None:
        self._model = model
        self._h = h
        self._j = model.joint - 1
        self._known: Vector = (0.0, 0.0, 0.0)

    @property
    def model(self) -> JointInverse:
        """The internal model."""
        return self._model

    @model.setter
    def model(self, model: JointInverse) -> None:
        """Change the internal model (a known load added or removed) of the same joint; the
        last known desired positions are kept."""
        if model.joint != self._j + 1:
            raise GainError(f"the feedforward of joint {self._j + 1} cannot take joint "
                            f"{model.joint}'s model")
        self._model = model

    @property
    def known(self) -> Vector:
        """The last known desired positions of joints 1-3 (rad), used when no table is in use."""
        return self._known

    def reset(self) -> None:
        """Forget the last known desired positions (back to the calibration pose q = 0)."""
        self._known = (0.0, 0.0, 0.0)

    def usable(self, measurement: float, reference: Reference) -> bool:
        """True if the measurement, the reference and every row of ``ahead`` are finite."""
        return finite_inputs(measurement, reference) and _finite_rows(reference.ahead)

    def desired(self, reference: Reference) -> Desired:
        """The desired state of all joints at this sample (table, or the no-table rule)."""
        if len(reference.ahead) >= AHEAD_ROWS:
            return forward_differences(reference.ahead, self._h)
        j = self._j
        q = list(self._known)
        q[j] = reference.q
        qd, qdd = [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]
        qd[j], qdd[j] = reference.qd, reference.qdd
        return Desired((q[0], q[1], q[2]), (qd[0], qd[1], qd[2]), (qdd[0], qdd[1], qdd[2]),
                       (0.0, 0.0, 0.0))

    def volts(self, reference: Reference) -> float:
        """Eq. 6.6 for this sample (V, unclamped); NaN if it does not evaluate to a number.

        The inputs must be finite (:meth:`usable`); angles near 1e300 rad can still overflow
        the differences or the complex sines, which gives NaN here, never an exception.
        """
        try:
            v = self._model.volts(self.desired(reference))
        except (ValueError, OverflowError):
            return nan
        return v if isfinite(v) else nan

    def remember(self, reference: Reference) -> None:
        """Commit this sample's desired positions (after the law accepted its output)."""
        if len(reference.ahead) >= AHEAD_ROWS:
            row = reference.ahead[0]
            self._known = (row[0], row[1], row[2])
        else:
            known = list(self._known)
            known[self._j] = reference.q
            self._known = (known[0], known[1], known[2])


__all__ = [
    "AHEAD_ROWS",
    "Desired",
    "Feedforward",
    "JointInverse",
    "forward_differences",
    "joint_inverse",
]

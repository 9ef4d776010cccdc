"""Rigid-body dynamics of the PUMA 560's three primary joints (thesis §2.1, eq. 2.1-2.20).

    F = (D(q) + Ia) q̈ + c(q, q̇) + G(q) + H q̇,      c_i = Σ_jk C_ijk q̇_j q̇_k

D, C and G are Bejczy's closed forms with the corrections of the reference file (D22: 2a2·z3·S3
and a3²; D23: a3²; C112 without the spurious 2a3C2S2; C113's x3/z3/tail terms; C122 with
m3·a2(y3 + d3)·C2; G2's m2 sign). They are written here in an equivalent compact form: every
entry is linear in the link's mass-weighted constants (m, m·x, m·y, m·z, m·k²), collected once
per parameter set in :class:`DynamicsConstants`, times products of S2, C2, S3, C3, S23, C23.
C_ijk are Christoffel symbols of the first kind of D (C112 = ½∂D11/∂q2, C113 = ½∂D11/∂q3,
C122 = ∂D12/∂q2, C123 = C133 = ∂D12/∂q3, C223 = C233 = ½∂D22/∂q3, C213 = 0) with eq. 2.20's
relations; the tests pin them against Christoffel symbols of D and G against ∂V/∂q computed
from the link data by an independent Lagrangian.

The term functions (``inertia_terms`` …) take their trigonometric arguments as plain numbers
or as numpy arrays of one shape (one value per arm), so the same code serves one arm in
Python floats and a batch of arms in numpy; ``Num`` marks such a value.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from puma_description.parameters import JOINTS, ParameterError, PlantParameters

Num = Any  # a float, or a numpy array with one element per arm (broadcasting arithmetic)


@dataclass(frozen=True)
class ModelVariant:
    """Scale factors for a law's internal model (thesis §6.2.4's mismatch: gravity 0.5).

    ``gravity`` scales G(q); ``inertia`` scales the link terms D(q) and c(q, q̇) (not the
    actuator inertia Ia); ``friction`` scales the viscous friction H.
    """

    gravity: float = 1.0
    inertia: float = 1.0
    friction: float = 1.0

    def __post_init__(self) -> None:
        for name in ("gravity", "inertia", "friction"):
            factor = getattr(self, name)
            if not (math.isfinite(factor) and factor >= 0.0):
                raise ParameterError(f"{name} scale must be finite and >= 0, got {factor!r}")


NOMINAL = ModelVariant()


@dataclass(frozen=True)
class Payload:
    """A point mass on link 3 at ``position`` (m) in link 3's frame (thesis ch. 7 load test).

    Bejczy's closed forms carry no products of inertia, so the point must lie on link 3's
    z axis (x = y = 0, e.g. the wrist centre (0, 0, d4)); anywhere else it would need
    terms the model does not have, and is refused.
    """

    mass: float
    position: tuple[float, float, float]

    def __post_init__(self) -> None:
        if not (math.isfinite(self.mass) and self.mass >= 0.0):
            raise ParameterError(f"payload mass must be finite and >= 0 kg, got {self.mass!r}")
        if len(self.position) != 3 or not all(math.isfinite(v) for v in self.position):
            raise ParameterError(
                f"payload position must be 3 finite numbers, got {self.position!r}"
            )
        if self.position[0] != 0.0 or self.position[1] != 0.0:
            raise ParameterError(
                f"payload position {self.position!r} is off link 3's z axis; the model "
                "(no products of inertia) takes only (0, 0, z)"
            )


class Trig(NamedTuple):
    """Sines and cosines of q2, q3 and q2 + q3 (thesis shorthand S2, C2, S3, C3, S23, C23)."""

    s2: Num
    c2: Num
    s3: Num
    c3: Num
    s23: Num
    c23: Num


def trig(q2: Num, q3: Num, sin: Any = math.sin, cos: Any = math.cos) -> Trig:
    """The thesis's S/C shorthand; pass ``np.sin, np.cos`` for arrays of arms."""
    q23 = q2 + q3
    return Trig(sin(q2), cos(q2), sin(q3), cos(q3), sin(q23), cos(q23))


@dataclass(frozen=True)
class DynamicsConstants:
    """The parameter groups that D, C and G are linear in, plus the joint-space motor terms.

    D11 = p1 + p2·S2² + p3·C2² + p4·S23² + p5·C23² + 2·p13·C2C23 + p7·C23S23 + 2·p14·C2S23
    D12 = p9·S2 + p10·S23 − p11·C23,   D13 = p10·S23 − p11·C23
    D22 = p12 + 2·p13·C3 + 2·p14·S3,   D23 = p15 + p13·C3 + p14·S3,   D33 = p15
    G2 = −(g1·C2 + g2·C23 + g3·S23),  G3 = −(g2·C23 + g3·S23)
    """

    p1: float
    p2: float
    p3: float
    p4: float
    p5: float
    p7: float
    p9: float
    p10: float
    p11: float
    p12: float
    p13: float
    p14: float
    p15: float
    g1: float
    g2: float
    g3: float
    actuator_inertia: tuple[float, float, float]
    friction: tuple[float, float, float]

    @classmethod
    def build(
        cls,
        params: PlantParameters,
        variant: ModelVariant = NOMINAL,
        payload: Payload | None = None,
    ) -> DynamicsConstants:
        """Collect the groups from Bejczy's data, a model variant and an optional payload."""
        link = params.links
        m1, m2, m3 = link.mass
        (_, _, _), (x2, _, z2), (x3, y3, z3) = link.com
        (_, kyy1, _), (kxx2, kyy2, kzz2), (kxx3, kyy3, kzz3) = link.gyration_sq
        a2, a3, d3 = link.a2, link.a3, link.d3
        # Mass-weighted constants of links 2 and 3 (kg, kg·m, kg·m²).
        M2, X2, Z2 = m2, m2 * x2, m2 * z2
        Kxx2, Kyy2, Kzz2 = m2 * kxx2, m2 * kyy2, m2 * kzz2
        M3, X3, Y3, Z3 = m3, m3 * x3, m3 * y3, m3 * z3
        Kxx3, Kyy3, Kzz3 = m3 * kxx3, m3 * kyy3, m3 * kzz3
        if payload is not None and payload.mass > 0.0:
            # A point mass at (0, 0, zp) on link 3: first moment mp·zp along z; second
            # moments about x and y through the frame origin grow by mp·zp² (about z: 0).
            mp, zp = payload.mass, payload.position[2]
            M3, Z3 = M3 + mp, Z3 + mp * zp
            Kxx3, Kyy3 = Kxx3 + mp * zp * zp, Kyy3 + mp * zp * zp
        s = variant.inertia
        g = params.gravity * variant.gravity
        p13 = a2 * (M3 * a3 + X3)
        p14 = a2 * Z3
        p15 = Kyy3 + M3 * a3 * a3 + 2.0 * a3 * X3
        return cls(
            p1=s * (m1 * kyy1 + M3 * d3 * d3 + 2.0 * d3 * Y3),
            p2=s * Kxx2,
            p3=s * (Kyy2 + M2 * a2 * a2 + 2.0 * a2 * X2 + M3 * a2 * a2),
            p4=s * Kxx3,
            p5=s * (Kzz3 + M3 * a3 * a3 + 2.0 * a3 * X3),
            p7=s * 2.0 * a3 * Z3,
            p9=s * (a2 * Z2 + a2 * (Y3 + M3 * d3)),
            p10=s * (d3 * X3 + a3 * Y3 + a3 * d3 * M3),
            p11=s * d3 * Z3,
            p12=s * (Kzz2 + M2 * a2 * a2 + 2.0 * a2 * X2 + M3 * a2 * a2) + s * p15,
            p13=s * p13,
            p14=s * p14,
            p15=s * p15,
            g1=g * (M2 * a2 + X2 + M3 * a2),
            g2=g * (X3 + M3 * a3),
            g3=g * Z3,
            actuator_inertia=params.motors.actuator_inertia,
            friction=_scaled(params.motors.friction, variant.friction),
        )


def _scaled(values: tuple[float, float, float], factor: float) -> tuple[float, float, float]:
    return (values[0] * factor, values[1] * factor, values[2] * factor)


class Inertia(NamedTuple):
    """The six distinct entries of the symmetric link inertia matrix D(q) (kg·m²)."""

    d11: Num
    d12: Num
    d13: Num
    d22: Num
    d23: Num
    d33: Num


def inertia_terms(k: DynamicsConstants, t: Trig) -> Inertia:
    """D(q), eq. 2.2-2.7 (corrected), without the actuator inertia Ia."""
    c2c23 = t.c2 * t.c23
    d11 = (
        k.p1
        + k.p2 * t.s2 * t.s2
        + k.p3 * t.c2 * t.c2
        + k.p4 * t.s23 * t.s23
        + k.p5 * t.c23 * t.c23
        + 2.0 * k.p13 * c2c23
        + k.p7 * t.c23 * t.s23
        + 2.0 * k.p14 * t.c2 * t.s23
    )
    d13 = k.p10 * t.s23 - k.p11 * t.c23
    d12 = k.p9 * t.s2 + d13
    d23 = k.p15 + k.p13 * t.c3 + k.p14 * t.s3
    d22 = k.p12 + 2.0 * (d23 - k.p15)
    return Inertia(d11, d12, d13, d22, d23, k.p15)


def coriolis_terms(
    k: DynamicsConstants, t: Trig, w1: Num, w2: Num, w3: Num
) -> tuple[Num, Num, Num]:
    """c(q, q̇) = Σ_jk C_ijk q̇_j q̇_k (N·m), eq. 2.8-2.15 with eq. 2.20's symmetries.

    c1 = 2C112 q̇1q̇2 + 2C113 q̇1q̇3 + C122 q̇2² + 2C123 q̇2q̇3 + C133 q̇3²
    c2 = −C112 q̇1² + 2C223 q̇2q̇3 + C233 q̇3²,   c3 = −C113 q̇1² − C223 q̇2²
    """
    s2c2 = t.s2 * t.c2
    s23c23 = t.s23 * t.c23
    cos_2_23 = t.c23 * t.c23 - t.s23 * t.s23  # cos 2(q2+q3)
    sin_2_23_2 = t.s2 * t.c23 + t.c2 * t.s23  # sin(q2 + (q2+q3))
    cos_2_23_2 = t.c2 * t.c23 - t.s2 * t.s23  # cos(q2 + (q2+q3))
    c_common = (k.p4 - k.p5) * s23c23 + 0.5 * k.p7 * cos_2_23
    c112 = (k.p2 - k.p3) * s2c2 + c_common - k.p13 * sin_2_23_2 + k.p14 * cos_2_23_2
    c113 = c_common - k.p13 * t.c2 * t.s23 + k.p14 * t.c2 * t.c23
    c123 = k.p10 * t.c23 + k.p11 * t.s23  # = C133 = ∂D12/∂q3
    c122 = k.p9 * t.c2 + c123
    c223 = k.p14 * t.c3 - k.p13 * t.s3  # = C233 = ½∂D22/∂q3
    c1 = (
        2.0 * w1 * (c112 * w2 + c113 * w3)
        + c122 * w2 * w2
        + c123 * w3 * (2.0 * w2 + w3)
    )
    c2 = -c112 * w1 * w1 + c223 * w3 * (2.0 * w2 + w3)
    c3 = -c113 * w1 * w1 - c223 * w2 * w2
    return c1, c2, c3


def gravity_terms(k: DynamicsConstants, t: Trig) -> tuple[Num, Num, Num]:
    """G(q) (N·m), eq. 2.16-2.18 (G2's m2 sign corrected); G1 = 0 by the PUMA's geometry."""
    g3 = -(k.g2 * t.c23 + k.g3 * t.s23)
    g2 = g3 - k.g1 * t.c2
    return 0.0, g2, g3


def solve_symmetric(m: Inertia, r1: Num, r2: Num, r3: Num) -> tuple[Num, Num, Num]:
    """x with M x = r for a symmetric 3×3 M given by its six entries (cofactors, Cramer)."""
    a = m.d22 * m.d33 - m.d23 * m.d23
    b = m.d13 * m.d23 - m.d12 * m.d33
    c = m.d12 * m.d23 - m.d13 * m.d22
    e = m.d11 * m.d33 - m.d13 * m.d13
    f = m.d12 * m.d13 - m.d11 * m.d23
    i = m.d11 * m.d22 - m.d12 * m.d12
    inv_det = 1.0 / (m.d11 * a + m.d12 * b + m.d13 * c)
    return (
        (a * r1 + b * r2 + c * r3) * inv_det,
        (b * r1 + e * r2 + f * r3) * inv_det,
        (c * r1 + f * r2 + i * r3) * inv_det,
    )


class Dynamics:
    """D(q), c(q, q̇), G(q) and inverse dynamics on arrays of joint vectors.

    Every method takes arrays whose last axis holds the three joints (shape (3,) or (N, 3))
    and returns the matching shape. Units: rad, rad/s, rad/s², N·m, kg·m².
    """

    def __init__(
        self,
        params: PlantParameters,
        variant: ModelVariant = NOMINAL,
        payload: Payload | None = None,
    ) -> None:
        self.params = params
        self.constants = DynamicsConstants.build(params, variant, payload)

    @staticmethod
    def _joints(name: str, value: ArrayLike) -> NDArray[np.float64]:
        array = np.asarray(value, dtype=np.float64)
        if array.ndim not in (1, 2) or array.shape[-1] != JOINTS:
            raise ValueError(f"{name} must have shape (3,) or (N, 3), got {array.shape}")
        return array

    def _trig(self, q: NDArray[np.float64]) -> Trig:
        return trig(q[..., 1], q[..., 2], np.sin, np.cos)

    def inertia(self, q: ArrayLike, with_actuators: bool = False) -> NDArray[np.float64]:
        """D(q) (…, 3, 3); ``with_actuators`` adds diag(Ia)."""
        qa = self._joints("q", q)
        d = inertia_terms(self.constants, self._trig(qa))
        entries = (d.d11, d.d12, d.d13, d.d12, d.d22, d.d23, d.d13, d.d23, d.d33)
        matrix = np.moveaxis(np.array(np.broadcast_arrays(*entries)), 0, -1)
        matrix = matrix.reshape((*qa.shape[:-1], 3, 3))
        if with_actuators:
            matrix = matrix + np.diag(self.constants.actuator_inertia)
        return matrix

    def coriolis(self, q: ArrayLike, qd: ArrayLike) -> NDArray[np.float64]:
        """c(q, q̇) = Σ_jk C_ijk q̇_j q̇_k (…, 3), N·m."""
        qa, wa = self._joints("q", q), self._joints("qd", qd)
        terms = coriolis_terms(self.constants, self._trig(qa), wa[..., 0], wa[..., 1], wa[..., 2])
        return np.stack(np.broadcast_arrays(*terms), axis=-1)

    def gravity(self, q: ArrayLike) -> NDArray[np.float64]:
        """G(q) (…, 3), N·m: the joint torques that hold the arm still against gravity."""
        qa = self._joints("q", q)
        return np.stack(np.broadcast_arrays(*gravity_terms(self.constants, self._trig(qa))), -1)

    def inverse(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> NDArray[np.float64]:
        """Joint torques F = (D + Ia) q̈ + c + G + H q̇ (eq. 2.1), N·m."""
        qa, wa, aa = self._joints("q", q), self._joints("qd", qd), self._joints("qdd", qdd)
        inertia = self.inertia(qa, with_actuators=True)
        friction = np.asarray(self.constants.friction) * wa
        torque: NDArray[np.float64] = (
            np.einsum("...ij,...j->...i", inertia, aa)
            + self.coriolis(qa, wa)
            + self.gravity(qa)
            + friction
        )
        return torque

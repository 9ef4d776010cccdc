"""What the identification should find: the joints' linear models, thesis and local (§2.4).

The thesis's decoupled model (eq. 2.33, :func:`puma_description.linear.linear_models`) has the
actuator inertia Ia alone. Linearised about a configuration q, with the other two joints held
still, joint j of the plant is the same motor driving

    J q̈ + H q̇ + k q = kt i,      J = Ia + D_jj(q),   k = ∂G_j/∂q_j (q)

so Q(s)/V(s) = kt / (L J s³ + (R J + L H) s² + (R H + L k + kt·ke·N) s + R k) (k = 0 and
D_jj = 0 give eq. 2.33). Of its three ZOH poles (the integrator, exactly 1 without gravity
stiffness; the mechanical pole; the fast electrical pole) the identified 2nd-order model can
hold only the dominant two: those are the reference.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from puma_description.dynamics import NOMINAL, Dynamics, ModelVariant
from puma_description.parameters import PlantParameters, load_parameters
from puma_tools.identify.errors import IdentifyError

_STIFFNESS_STEP = 1e-6
"""rad: the central difference of G_j (its error is O(step²) of a trigonometric function)."""


@dataclass(frozen=True)
class LocalModel:
    """Joint ``joint`` linearised at configuration ``q`` (rad), sampled by ZOH at ``h`` (s).

    ``inertia`` J = Ia + D_jj(q) (kg·m²); ``stiffness`` k = ∂G_j/∂q_j (N·m/rad); ``poles``
    the three ZOH poles, largest real part first; ``dominant`` the first two;
    ``holding_volts`` R·G_j(q)/kt (V), what holds the joint still at q (§2.5).
    """

    joint: int
    q: tuple[float, float, float]
    h: float
    inertia: float
    stiffness: float
    poles: tuple[complex, complex, complex]
    holding_volts: float = 0.0

    @property
    def dominant(self) -> tuple[complex, complex]:
        """The two poles a 2nd-order model can hold (integrator and mechanical pole)."""
        return self.poles[0], self.poles[1]


def _joint(joint: int) -> int:
    if isinstance(joint, bool) or joint not in (1, 2, 3):
        raise IdentifyError(f"joint {joint!r} is not one of 1, 2, 3")
    return joint


def local_model(
    joint: int,
    q: npt.ArrayLike,
    h: float = 0.005,
    params: PlantParameters | None = None,
    variant: ModelVariant = NOMINAL,
) -> LocalModel:
    """The plant's joint ``joint`` (1-3) linearised at ``q`` (rad, 3 values); see the module.

    ``variant`` scales the link terms as the plant's :class:`ModelVariant` does (inertia = 0
    and gravity = 0 give eq. 2.33's model exactly).
    """
    j = _joint(joint) - 1
    where = np.asarray(q, dtype=np.float64)
    if where.shape != (3,) or not np.all(np.isfinite(where)):
        raise IdentifyError(f"configuration {q!r} must be 3 finite joint angles (rad)")
    if not (np.isfinite(h) and h > 0.0):
        raise IdentifyError(f"sampling interval {h!r} s must be finite and > 0")
    p = params if params is not None else load_parameters()
    dyn = Dynamics(p, variant=variant)
    m = p.motors
    inertia = m.actuator_inertia[j] + float(dyn.inertia(where)[j, j])
    step = np.zeros(3)
    step[j] = _STIFFNESS_STEP
    stiffness = float(dyn.gravity(where + step)[j] - dyn.gravity(where - step)[j]) / (
        2.0 * _STIFFNESS_STEP
    )
    ind, res, friction = m.inductance[j], m.resistance[j], dyn.constants.friction[j]
    kt, emf = m.torque_constant[j], m.emf_constant[j] * m.gear_ratio[j]
    denominator = [
        ind * inertia,
        res * inertia + ind * friction,
        res * friction + ind * stiffness + kt * emf,
        res * stiffness,
    ]
    roots = np.roots(denominator)
    poles = sorted((complex(np.exp(r * h)) for r in roots), key=lambda z: -z.real)
    holding = res * float(dyn.gravity(where)[j]) / kt
    return LocalModel(
        joint, (float(where[0]), float(where[1]), float(where[2])), float(h), inertia,
        stiffness, (poles[0], poles[1], poles[2]), holding,
    )


def linear_poles(
    joint: int, h: float = 0.005, params: PlantParameters | None = None
) -> tuple[complex, complex]:
    """The dominant two ZOH poles of eq. 2.33's model of ``joint`` (1 and the mechanical pole).

    The same poles as :meth:`puma_description.linear.LinearJointModel.zoh` (exp(s·h) of the
    roots of s(s² + a1 s + a2)), without scipy.
    """
    no_links = ModelVariant(gravity=0.0, inertia=0.0)
    return local_model(joint, (0.0, 0.0, 0.0), h, params, no_links).dominant


__all__ = ["LocalModel", "linear_poles", "local_model"]

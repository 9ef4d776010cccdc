"""The third-order motor + link model with voltage inputs, integrated by classical RK4.

Per joint, the armature circuit (eq. 2.21-2.24) and the rigid body (eq. 2.1):

    L di/dt = V − R i − ke·N·q̇          (ke at the motor shaft, motor speed N·q̇)
    (D(q) + Ia) q̈ = kt i − c(q, q̇) − G(q) − H q̇

The thesis integrates (q, q̇, q̈) (eq. 2.26-2.30), which needs the time derivatives of D, C and
G; with i = F/kt (F the joint torque) the two forms are the same ODE, so this module integrates
the state (q, q̇, i), nine states per arm in the order ``STATE_FIELDS``, and gives q̈ through
:meth:`Plant.accelerations`. A :class:`Plant` advances N independent arms (state (N, 9)); N = 1
runs the same term functions on Python floats, where numpy's per-call overhead would dominate.
Voltages are held constant over a step (§2.3), clipped to ±voltage_limit (reported); joint
limits are hard stops (velocity zeroed, hit reported); a brake locks its joint (q̇ = q̈ = 0).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from puma_description.dynamics import (
    NOMINAL,
    DynamicsConstants,
    Inertia,
    ModelVariant,
    Num,
    Payload,
    coriolis_terms,
    gravity_terms,
    inertia_terms,
    solve_symmetric,
    trig,
)
from puma_description.parameters import JOINTS, PlantParameters, load_parameters

STATE_FIELDS = ("q1", "q2", "q3", "qd1", "qd2", "qd3", "i1", "i2", "i3")
STATES = len(STATE_FIELDS)
MAX_RK4_STEP_S = 0.005
"""s: the longest RK4 step the plant takes; a longer ``h`` is integrated in equal substeps.
RK4 is stable while h·R/L < 2.785 (its stability boundary on the real axis): 8.4 ms for the
armature's electrical pole, L/R = 3.0 ms (``puma560.yaml``: 4.8 mH, 1.6 Ω); longer single
steps blow up to NaN. 5 ms, the DSPs' period, keeps a margin and leaves their runs as they are."""


class PlantInputError(ValueError):
    """A state, voltage or step argument is malformed; the message names arm, joint and value."""


@dataclass(frozen=True)
class StepReport:
    """What happened during one :meth:`Plant.step`, per arm and joint (shape (N, 3))."""

    limit_hits: NDArray[np.bool_]
    saturated: NDArray[np.bool_]


@dataclass(frozen=True)
class _Terms:
    """Everything the state derivative needs, as plain floats (rebuilt on payload changes)."""

    dyn: DynamicsConstants
    ia: tuple[float, float, float]
    kt: tuple[float, float, float]
    inv_l: tuple[float, float, float]
    r: tuple[float, float, float]
    emf: tuple[float, float, float]  # ke·N, V·s/rad at the joint


def _derivative(
    k: _Terms,
    x: Sequence[Num],
    v: Sequence[Num],
    free: Sequence[Num] | None,
    sin: Callable[[Any], Any],
    cos: Callable[[Any], Any],
) -> list[Num]:
    """d/dt of the nine states; ``free[j]`` is 1 for a joint that moves, 0 for a braked one."""
    q2, q3, w1, w2, w3, i1, i2, i3 = x[1], x[2], x[3], x[4], x[5], x[6], x[7], x[8]
    t = trig(q2, q3, sin, cos)
    d = inertia_terms(k.dyn, t)
    m = Inertia(d.d11 + k.ia[0], d.d12, d.d13, d.d22 + k.ia[1], d.d23, d.d33 + k.ia[2])
    c1, c2, c3 = coriolis_terms(k.dyn, t, w1, w2, w3)
    _, g2, g3 = gravity_terms(k.dyn, t)
    r1 = k.kt[0] * i1 - c1 - k.dyn.friction[0] * w1
    r2 = k.kt[1] * i2 - c2 - g2 - k.dyn.friction[1] * w2
    r3 = k.kt[2] * i3 - c3 - g3 - k.dyn.friction[2] * w3
    if free is not None:
        m, r1, r2, r3 = _lock_braked(m, r1, r2, r3, free)
    a1, a2, a3 = solve_symmetric(m, r1, r2, r3)
    return [
        w1,
        w2,
        w3,
        a1,
        a2,
        a3,
        (v[0] - k.r[0] * i1 - k.emf[0] * w1) * k.inv_l[0],
        (v[1] - k.r[1] * i2 - k.emf[1] * w2) * k.inv_l[1],
        (v[2] - k.r[2] * i3 - k.emf[2] * w3) * k.inv_l[2],
    ]


def _lock_braked(
    m: Inertia, r1: Num, r2: Num, r3: Num, f: Sequence[Num]
) -> tuple[Inertia, Num, Num, Num]:
    """Replace a braked joint's row and column by the identity (q̈_j = 0; the brake takes
    whatever torque that needs), leaving the free joints' coupled equations intact."""
    f1, f2, f3 = f
    locked = Inertia(
        m.d11 * f1 + (1.0 - f1),
        m.d12 * f1 * f2,
        m.d13 * f1 * f3,
        m.d22 * f2 + (1.0 - f2),
        m.d23 * f2 * f3,
        m.d33 * f3 + (1.0 - f3),
    )
    return locked, r1 * f1, r2 * f2, r3 * f3


def _rk4(f: Callable[[Sequence[Num]], list[Num]], x: list[Num], h: float) -> list[Num]:
    """One classical fourth-order Runge-Kutta step (thesis §2.3), input held constant."""
    k1 = f(x)
    k2 = f([xi + 0.5 * h * ki for xi, ki in zip(x, k1, strict=True)])
    k3 = f([xi + 0.5 * h * ki for xi, ki in zip(x, k2, strict=True)])
    k4 = f([xi + h * ki for xi, ki in zip(x, k3, strict=True)])
    return [
        xi + (h / 6.0) * (a + 2.0 * (b + c) + d)
        for xi, a, b, c, d in zip(x, k1, k2, k3, k4, strict=True)
    ]


class Plant:
    """N independent PUMA 560 arms (three primary joints each), state (N, 9).

    Units: q rad, q̇ rad/s, i A, volts V, h s.
    """

    def __init__(
        self,
        params: PlantParameters | None = None,
        arms: int = 1,
        variant: ModelVariant = NOMINAL,
        payload: Payload | None = None,
    ) -> None:
        if isinstance(arms, bool) or not isinstance(arms, int) or arms < 1:
            raise PlantInputError(f"arms must be an integer >= 1, got {arms!r}")
        self.params = params if params is not None else load_parameters()
        self.variant = variant
        self.arms = arms
        self._state = np.zeros((arms, STATES))
        self._brakes = np.zeros((arms, JOINTS), dtype=bool)
        self._limits = np.asarray(self.params.joint_limits, dtype=np.float64)
        self.payload = payload
        self._terms = self._build_terms(payload)

    def _build_terms(self, payload: Payload | None) -> _Terms:
        mot = self.params.motors
        return _Terms(
            dyn=DynamicsConstants.build(self.params, self.variant, payload),
            ia=mot.actuator_inertia,
            kt=mot.torque_constant,
            inv_l=_map3(lambda j: 1.0 / mot.inductance[j]),
            r=mot.resistance,
            emf=_map3(lambda j: mot.emf_constant[j] * mot.gear_ratio[j]),
        )

    # -- state -------------------------------------------------------------------------
    @property
    def state(self) -> NDArray[np.float64]:
        """A copy of the (N, 9) state: q (rad), q̇ (rad/s), armature current i (A)."""
        return self._state.copy()

    def set_state(self, state: ArrayLike) -> None:
        """Set the state of every arm: shape (9,) for all arms alike, or (N, 9)."""
        array = np.array(state, dtype=np.float64)
        if array.shape == (STATES,):
            array = np.tile(array, (self.arms, 1))
        if array.shape != (self.arms, STATES):
            raise PlantInputError(
                f"state must have shape (9,) or ({self.arms}, 9), got {array.shape}"
            )
        _require_finite("state", array, STATE_FIELDS)
        self._state = array
        self._state[:, 3:6][self._brakes] = 0.0

    def set_positions(self, q: ArrayLike) -> None:
        """Start every arm at rest at ``q`` (rad, (3,) or (N, 3)) with zero current."""
        q_array = np.broadcast_to(np.asarray(q, dtype=np.float64), (self.arms, JOINTS))
        state = np.zeros((self.arms, STATES))
        state[:, 0:3] = q_array
        self.set_state(state)

    # -- payload and brakes -------------------------------------------------------------
    def set_payload(self, mass: float, position: Sequence[float] | None = None) -> None:
        """Add (mass > 0) or remove (mass = 0) the point mass on link 3 between steps.

        ``position`` (m, link 3's frame) defaults to the parameter file's wrist centre.
        """
        where = tuple(position) if position is not None else self.params.payload_position
        payload = Payload(float(mass), (float(where[0]), float(where[1]), float(where[2])))
        self.payload = payload if payload.mass > 0.0 else None
        self._terms = self._build_terms(self.payload)

    @property
    def brakes(self) -> NDArray[np.bool_]:
        """(N, 3) True where a joint's brake is applied."""
        return self._brakes.copy()

    def set_brakes(self, applied: bool | ArrayLike) -> None:
        """Apply (True) or release (False) brakes: one bool, (3,) per joint, or (N, 3).

        Applying a brake stops the joint at once (q̇ = 0) and holds it (q̈ = 0).
        """
        mask = np.broadcast_to(np.asarray(applied, dtype=bool), (self.arms, JOINTS)).copy()
        self._brakes = mask
        self._state[:, 3:6][mask] = 0.0

    # -- outputs -----------------------------------------------------------------------
    def accelerations(self) -> NDArray[np.float64]:
        """q̈ (rad/s², (N, 3)) of the present state: the thesis's states q7, q8, q9."""
        x = [self._state[:, j] for j in range(STATES)]
        dx = _derivative(self._terms, x, [0.0, 0.0, 0.0], self._free_columns(), np.sin, np.cos)
        return np.stack(np.broadcast_arrays(*dx[3:6]), axis=-1)

    def torques(self) -> NDArray[np.float64]:
        """Motor torque at each joint, F = kt·i (N·m, (N, 3))."""
        torque: NDArray[np.float64] = self._state[:, 6:9] * np.asarray(self._terms.kt)
        return torque

    # -- stepping ----------------------------------------------------------------------
    def step(self, volts: ArrayLike, h: float, substeps: int | None = None) -> StepReport:
        """Advance every arm by ``h`` seconds with motor ``volts`` held constant.

        ``volts``: (3,) for all arms alike or (N, 3), finite; clipped to ±voltage_limit.
        ``substeps``: RK4 steps of h/substeps each (default: as few as keep each step within
        :data:`MAX_RK4_STEP_S`, one for the DSPs' 5 ms).
        """
        if not (isinstance(h, int | float) and math.isfinite(h) and h > 0.0):
            raise PlantInputError(f"step h must be a finite number > 0 s, got {h!r}")
        if substeps is None:
            substeps = max(1, math.ceil(h / MAX_RK4_STEP_S - 1e-9))
        if isinstance(substeps, bool) or not isinstance(substeps, int) or substeps < 1:
            raise PlantInputError(f"substeps must be an integer >= 1, got {substeps!r}")
        if self.arms == 1:
            return self._step_one(volts, h / substeps, substeps)
        v = self._volts(volts)
        limit = self.params.voltage_limit
        saturated = np.abs(v) > limit
        v = np.clip(v, -limit, limit)
        hits = self._step_batch(v, h / substeps, substeps)
        return StepReport(limit_hits=hits, saturated=saturated)

    def _step_one(self, volts: ArrayLike, h: float, substeps: int) -> StepReport:
        """One arm, in floats: the volts checked and clipped with ``math``, not numpy (on the
        200 Hz path numpy's per-call overhead would be a large part of a one-arm step)."""
        v = _three_floats(volts)
        if v is None or not all(map(math.isfinite, v)):
            v = self._volts(volts)[0].tolist()  # raises the error naming the bad value
        limit = self.params.voltage_limit
        saturated = [abs(x) > limit for x in v]
        hits = self._step_single([min(max(x, -limit), limit) for x in v], h, substeps)
        return StepReport(limit_hits=hits, saturated=np.array([saturated]))

    def _volts(self, volts: ArrayLike) -> NDArray[np.float64]:
        array = np.asarray(volts, dtype=np.float64)
        if array.shape == (JOINTS,):
            array = np.broadcast_to(array, (self.arms, JOINTS))
        if array.shape != (self.arms, JOINTS):
            raise PlantInputError(
                f"volts must have shape (3,) or ({self.arms}, 3), got {array.shape}"
            )
        _require_finite("volts", array, ("joint 1", "joint 2", "joint 3"))
        return array

    def _free_columns(self) -> list[NDArray[np.float64]] | None:
        if not self._brakes.any():
            return None
        free = (~self._brakes).astype(np.float64)
        return [free[:, 0], free[:, 1], free[:, 2]]

    def _step_single(self, volts: list[float], h: float, substeps: int) -> NDArray[np.bool_]:
        terms = self._terms
        braked = self._brakes[0].tolist()
        free = [0.0 if b else 1.0 for b in braked] if any(braked) else None
        x: list[Any] = self._state[0].tolist()
        lows, highs = self._limits[:, 0].tolist(), self._limits[:, 1].tolist()
        hits = [False, False, False]

        def f(y: Sequence[Num]) -> list[Num]:
            return _derivative(terms, y, volts, free, math.sin, math.cos)

        for _ in range(substeps):
            x = _rk4(f, x, h)
            for j in range(JOINTS):
                if x[j] < lows[j] or x[j] > highs[j]:
                    x[j] = min(max(x[j], lows[j]), highs[j])
                    x[3 + j] = 0.0
                    hits[j] = True
        self._state[0] = x
        return np.array([hits])

    def _step_batch(self, v: NDArray[np.float64], h: float, substeps: int) -> NDArray[np.bool_]:
        terms = self._terms
        volts = [v[:, 0], v[:, 1], v[:, 2]]
        free = self._free_columns()
        x: list[Any] = [self._state[:, j].copy() for j in range(STATES)]
        hits = np.zeros((self.arms, JOINTS), dtype=bool)

        def f(y: Sequence[Num]) -> list[Num]:
            return _derivative(terms, y, volts, free, np.sin, np.cos)

        for _ in range(substeps):
            x = _rk4(f, x, h)
            for j in range(JOINTS):
                low, high = self._limits[j]
                out = (x[j] < low) | (x[j] > high)
                if out.any():
                    x[j] = np.clip(x[j], low, high)
                    x[3 + j] = np.where(out, 0.0, x[3 + j])
                    hits[:, j] |= out
        self._state = np.stack(x, axis=-1)
        return hits


def _three_floats(volts: object) -> list[float] | None:
    """``volts`` as three floats if it is a list or tuple of three numbers or an array of
    shape (3,) or (1, 3); None otherwise (the general check then names what is wrong)."""
    if isinstance(volts, np.ndarray):
        if volts.shape not in ((JOINTS,), (1, JOINTS)):
            return None
        volts = volts.ravel().tolist()
    elif not isinstance(volts, list | tuple) or len(volts) != JOINTS:
        return None
    try:
        return [float(x) for x in volts]
    except (TypeError, ValueError):
        return None


def _map3(fn: Callable[[int], float]) -> tuple[float, float, float]:
    return (fn(0), fn(1), fn(2))


def _require_finite(name: str, array: NDArray[np.float64], fields: Sequence[str]) -> None:
    bad = np.argwhere(~np.isfinite(array))
    if bad.size:
        arm, column = (int(i) for i in bad[0])
        value = float(array[arm, column])
        raise PlantInputError(f"{name}[arm {arm}, {fields[column]}] is {value!r}")

"""The identified arm as a plant (thesis §8.4-8.5): a time-varying 2nd-order model per joint.

Per joint, the identified difference equation (:mod:`~puma_tools.identify.estimate`)

    y(k+1) = −a1 y(k) − a2 y(k−1) + b1 u(k) + b2 u(k−1) + c

with θ = (a1, a2, b1, b2, c) scheduled on ``position`` (default: the joint's own angle,
interpolated between the position bins' mean models, :class:`JointModel`) or ``time`` (the
estimate θ(t) replayed from ``start_s`` into the identification: the thesis's "time varying
second order model").

:class:`IdentifiedPlant` offers the part of :class:`puma_sim.plant.Plant` the offline loop uses
(:class:`PlantLike`). What it cannot know it says plainly: the velocity is the backward
difference, the currents and torques are 0, a payload is recorded but changes nothing, a braked
joint holds still, the joint limits are hard stops and the volts are clipped at ±voltage_limit.
:func:`run_on_identified` runs a :class:`~puma_bringup.options.RunOptions` on it (§8.5).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np
import numpy.typing as npt
from numpy.typing import ArrayLike

from puma_bringup import offline
from puma_bringup.offline import RunRecord
from puma_bringup.options import RunOptions, plan_run
from puma_description.dynamics import NOMINAL, ModelVariant
from puma_description.parameters import PlantParameters, load_parameters
from puma_sim.plant import StepReport
from puma_tools.identify.errors import IdentifyError
from puma_tools.identify.estimate import JointEstimate, estimate
from puma_tools.identify.experiment import experiment, run_experiment

FloatArray = npt.NDArray[np.float64]
SCHEDULES = ("position", "time")
JOINTS = 3


class PlantLike(Protocol):
    """What the offline loop asks of its plant (a subset of :class:`~puma_sim.plant.
    Plant`)."""

    @property
    def state(self) -> FloatArray: ...

    def set_positions(self, q: ArrayLike) -> None: ...

    def set_brakes(self, applied: bool | ArrayLike) -> None: ...

    def set_payload(self, mass: float, position: Sequence[float] | None = None) -> None: ...

    def torques(self) -> FloatArray: ...

    def step(self, volts: ArrayLike, h: float, substeps: int = 1) -> StepReport: ...


@dataclass(frozen=True)
class JointModel:
    """One joint's schedule: θ rows (m, 5) at increasing ``keys`` (m,) (rad or s).

    ``centred`` (the position schedule): the fifth column is the forcing *about the key*,
    c′ = c − (1 + a1 + a2)·key (the model in δ = y − key: δ(k+1) = −a1 δ(k) − a2 δ(k−1) + b1
    u(k) + b2 u(k−1) + c′), and :meth:`at` gives back c = c′ + (1 + a1 + a2)·key at the
    asked-for key (clamped to the keys' range). At a key this is the identified equation
    itself; between keys it interpolates c′ = −(b1 + b2)·u₀, the effect of the volts u₀ that
    hold the joint still there (gravity), which is what varies smoothly with position. c alone
    depends on where the angles' origin is: with the integrator estimated at 1.0024 instead of
    1, (1 + a1 + a2)·y is a spring centred on q = 0 that each bin's c cancels at that bin only.
    """

    joint: int
    keys: FloatArray
    theta: FloatArray
    centred: bool = False

    def __post_init__(self) -> None:
        m = len(self.keys)
        if m == 0 or self.theta.shape != (m, 5):
            raise IdentifyError(
                f"joint {self.joint} model: {m} keys need θ of shape ({m}, 5), got "
                f"{self.theta.shape}"
            )
        if not (np.all(np.isfinite(self.keys)) and np.all(np.isfinite(self.theta))):
            raise IdentifyError(f"joint {self.joint} model has non-finite keys or parameters")
        if m > 1 and not np.all(np.diff(self.keys) > 0.0):
            raise IdentifyError(f"joint {self.joint} model keys must be strictly increasing")

    @classmethod
    def centred_at(cls, joint: int, keys: FloatArray, theta: FloatArray) -> JointModel:
        """The position schedule of identified θ = (a1, a2, b1, b2, c) rows at ``keys``."""
        rows = np.array(theta, dtype=np.float64)
        rows[:, 4] -= (1.0 + rows[:, 0] + rows[:, 1]) * keys
        return cls(joint, np.asarray(keys, dtype=np.float64), rows, centred=True)

    def at(self, key: FloatArray) -> FloatArray:
        """θ = (a1, a2, b1, b2, c) (N, 5) at ``key`` (N,), interpolated linearly and held
        beyond the ends."""
        if len(self.keys) == 1:
            theta = np.repeat(self.theta, len(key), axis=0)
        else:
            theta = np.stack(
                [np.interp(key, self.keys, self.theta[:, i]) for i in range(5)], axis=-1
            )
        if self.centred:
            where = np.clip(key, self.keys[0], self.keys[-1])
            theta[:, 4] += (1.0 + theta[:, 0] + theta[:, 1]) * where
        return theta


@dataclass(frozen=True)
class IdentifiedModel:
    """The three joints' scheduled models at interval ``h`` (s); see the module."""

    h: float
    schedule: str
    joints: tuple[JointModel, JointModel, JointModel]
    source: str = ""

    def __post_init__(self) -> None:
        if self.schedule not in SCHEDULES:
            raise IdentifyError(
                f"unknown schedule {self.schedule!r}; valid: {', '.join(SCHEDULES)}"
            )
        if not (math.isfinite(self.h) and self.h > 0.0):
            raise IdentifyError(f"model interval {self.h!r} s must be finite and > 0")
        if tuple(m.joint for m in self.joints) != (1, 2, 3):
            raise IdentifyError("an identified model needs joints 1, 2 and 3, in that order")

    @classmethod
    def from_estimates(
        cls,
        estimates: Mapping[int, JointEstimate],
        schedule: str = "position",
        start_s: float | None = None,
    ) -> IdentifiedModel:
        """The model of the three joints' estimates (joints 1-3 all needed, one h)."""
        missing = [j for j in (1, 2, 3) if j not in estimates]
        if missing:
            raise IdentifyError(
                f"a plant needs all three joints; joint(s) {', '.join(map(str, missing))} "
                "were not identified"
            )
        steps = {estimates[j].samples.h for j in (1, 2, 3)}
        if len(steps) != 1:
            raise IdentifyError(f"the joints were identified at different intervals {steps}")
        if schedule not in SCHEDULES:
            raise IdentifyError(f"unknown schedule {schedule!r}; valid: {', '.join(SCHEDULES)}")
        models = tuple(
            _by_position(estimates[j]) if schedule == "position"
            else _by_time(estimates[j], start_s)
            for j in (1, 2, 3)
        )
        source = estimates[1].samples.source
        return cls(steps.pop(), schedule, models, source)  # type: ignore[arg-type]


def _by_position(estimate: JointEstimate) -> JointModel:
    if estimate.bins:
        keys = np.array([b.position for b in estimate.bins])
        theta = np.array([b.theta for b in estimate.bins])
    else:
        keys, theta = estimate.samples.y[-1:].copy(), estimate.theta[-1:].copy()
    return JointModel.centred_at(estimate.joint, keys, theta)


def _by_time(estimate: JointEstimate, start_s: float | None) -> JointModel:
    t = estimate.t
    ready = np.all(np.isfinite(estimate.theta), axis=1)
    if start_s is None:
        ready &= estimate.mu >= estimate.settings.settled_mu
    else:
        if not (math.isfinite(start_s) and 0.0 <= start_s <= t[-1]):
            raise IdentifyError(
                f"model start {start_s!r} s must lie within the identification (0 … {t[-1]} s)"
            )
        ready &= t >= start_s
    first = int(np.argmax(ready))
    if not ready.any():
        first = len(t) - 1
    return JointModel(estimate.joint, t[first:] - t[first], estimate.theta[first:].copy())


class IdentifiedPlant:
    """N arms of the identified model, stepped like :class:`~puma_sim.plant.Plant`.

    Units: q rad, q̇ rad/s, volts V, h s. See the module for what the model cannot know.
    """

    def __init__(
        self, model: IdentifiedModel, arms: int = 1, params: PlantParameters | None = None
    ) -> None:
        if isinstance(arms, bool) or not isinstance(arms, int) or arms < 1:
            raise IdentifyError(f"arms must be an integer >= 1, got {arms!r}")
        self.model = model
        self.arms = arms
        self.params = params if params is not None else load_parameters()
        self.payload: float | None = None
        self._limits = np.asarray(self.params.joint_limits, dtype=np.float64)
        self._y = np.zeros((arms, JOINTS))
        self._y1 = np.zeros((arms, JOINTS))
        self._u1 = np.zeros((arms, JOINTS))
        self._brakes = np.zeros((arms, JOINTS), dtype=bool)
        self._k = 0

    # -- state -------------------------------------------------------------------------
    @property
    def state(self) -> FloatArray:
        """(N, 9): q = y(k), q̇ = (y(k) − y(k−1))/h, currents 0 (the model has none)."""
        state = np.zeros((self.arms, 9))
        state[:, 0:3] = self._y
        state[:, 3:6] = (self._y - self._y1) / self.model.h
        return state

    def set_state(self, state: ArrayLike) -> None:
        """Set q and q̇ ((9,) or (N, 9); the currents are ignored); the schedule restarts."""
        array = np.array(state, dtype=np.float64)
        if array.shape == (9,):
            array = np.tile(array, (self.arms, 1))
        if array.shape != (self.arms, 9) or not np.all(np.isfinite(array)):
            raise IdentifyError(
                f"state must be finite with shape (9,) or ({self.arms}, 9), got {array.shape}"
            )
        self._y = array[:, 0:3].copy()
        velocity = np.where(self._brakes, 0.0, array[:, 3:6])
        self._y1 = self._y - velocity * self.model.h
        self._u1 = np.zeros((self.arms, JOINTS))
        self._k = 0

    def set_positions(self, q: ArrayLike) -> None:
        """Every arm at rest at ``q`` (rad, (3,) or (N, 3)), 0 V before; the schedule restarts."""
        state = np.zeros((self.arms, 9))
        state[:, 0:3] = np.broadcast_to(np.asarray(q, dtype=np.float64), (self.arms, JOINTS))
        self.set_state(state)

    def set_payload(self, mass: float, position: Sequence[float] | None = None) -> None:
        """Recorded only: the identified model has no payload term (see the module)."""
        self.payload = float(mass) if mass > 0.0 else None

    @property
    def brakes(self) -> npt.NDArray[np.bool_]:
        """(N, 3) True where a joint's brake is applied."""
        return self._brakes.copy()

    def set_brakes(self, applied: bool | ArrayLike) -> None:
        """Apply or release brakes (one bool, (3,) or (N, 3)); a braked joint stops at once."""
        mask = np.broadcast_to(np.asarray(applied, dtype=bool), (self.arms, JOINTS)).copy()
        self._brakes = mask
        self._y1 = np.where(mask, self._y, self._y1)

    def torques(self) -> FloatArray:
        """Zeros (N, 3): the identified model has no torque."""
        return np.zeros((self.arms, JOINTS))

    def parameters(self) -> FloatArray:
        """θ (N, 3, 5) the next step will use."""
        keys = self._k * self.model.h if self.model.schedule == "time" else None
        return np.stack([
            m.at(np.full(self.arms, keys) if keys is not None else self._y[:, j])
            for j, m in enumerate(self.model.joints)
        ], axis=1)

    # -- stepping ----------------------------------------------------------------------
    def step(self, volts: ArrayLike, h: float, substeps: int = 1) -> StepReport:
        """Advance every arm by one sample with ``volts`` ((3,) or (N, 3)) held.

        ``h`` must be the model's interval and ``substeps`` 1: a difference equation has one
        step size.
        """
        if not (isinstance(h, int | float) and abs(h - self.model.h) <= 1e-12):
            raise IdentifyError(
                f"step h {h!r} s: the identified model runs at its own {self.model.h!r} s"
            )
        if substeps != 1:
            raise IdentifyError(f"substeps {substeps!r}: a difference equation has no substeps")
        v = np.asarray(volts, dtype=np.float64)
        if v.shape == (JOINTS,):
            v = np.broadcast_to(v, (self.arms, JOINTS))
        if v.shape != (self.arms, JOINTS) or not np.all(np.isfinite(v)):
            raise IdentifyError(
                f"volts must be finite with shape (3,) or ({self.arms}, 3), got {v.shape}"
            )
        limit = self.params.voltage_limit
        saturated = np.abs(v) > limit
        u = np.clip(v, -limit, limit)
        th = self.parameters()
        y, y1, u1 = self._y, self._y1, self._u1
        nxt = (-th[..., 0] * y - th[..., 1] * y1 + th[..., 2] * u + th[..., 3] * u1
               + th[..., 4])
        nxt = np.where(self._brakes, y, nxt)
        low, high = self._limits[:, 0], self._limits[:, 1]
        hits = (nxt < low) | (nxt > high)
        nxt = np.clip(nxt, low, high)
        self._y1 = np.where(hits | self._brakes, nxt, y)
        self._y = nxt
        self._u1 = u
        self._k += 1
        return StepReport(limit_hits=hits, saturated=saturated)


def plant_factory(model: IdentifiedModel) -> Callable[..., IdentifiedPlant]:
    """``factory(arms=N, variant=…)`` building :class:`IdentifiedPlant` arms of ``model`` (the
    offline loop's call); a non-nominal ``variant`` is refused (the model has no terms to
    scale)."""

    def make(arms: int = 1, variant: ModelVariant = NOMINAL) -> IdentifiedPlant:
        if variant != NOMINAL:
            raise IdentifyError(
                f"plant model {variant!r}: the identified model has no dynamics terms to scale"
            )
        return IdentifiedPlant(model, arms=arms)

    return make


def run_on_identified(options: RunOptions, model: IdentifiedModel) -> RunRecord:
    """Run ``options`` with the offline loop on the identified arm (one arm)."""
    h = plan_run(options).scenario.h
    if abs(h - model.h) > 1e-12:
        raise IdentifyError(
            f"scenario {options.scenario!r} runs at {h!r} s; the model was identified at "
            f"{model.h!r} s"
        )
    return offline.run_offline(options, plant_factory=plant_factory(model))


def identified_model(
    motion: str = "large", sensors: str = "hardware", schedule: str = "position"
) -> IdentifiedModel:
    """The whole §8.4 chain on the plant: the ``motion`` experiment read with ``sensors``,
    estimated per joint (bins at the experiment's positions), scheduled by ``schedule``.
    What ``puma evaluate --model identified`` needs."""
    plan = experiment(motion, sensors)
    estimates = estimate(run_experiment(plan), bins={j: plan.bin_edges(j) for j in (1, 2, 3)})
    return IdentifiedModel.from_estimates(estimates, schedule)


__all__ = [
    "SCHEDULES", "IdentifiedModel", "IdentifiedPlant", "JointModel", "PlantLike",
    "identified_model", "plant_factory", "run_on_identified",
]

"""The excitation experiment on the plant (thesis §5.1.5, §8.4): PRBS volts on one joint.

Each joint is identified in its own run, on a one-arm :class:`~puma_sim.plant.Plant`. The joint
under test is held by a soft PID (:data:`STABILISER`) whose output gets a PRBS of
±``amplitude`` volts added (each bit held 8 samples, 9 bits: its input never repeats within a
test); the other two joints follow the same path under the preset PID (§4.1.2), so the joint
under test sees the plant's diagonal dynamics (:func:`puma_tools.identify.reference.local_model`).
``settle_s`` of stabiliser alone comes before the record, so its integrator has taken up the
holding volts against gravity.

Motions: ``small`` holds q = 0 for 10 s; ``large`` holds five configurations from (−0.5, 0.5,
−0.5) to (1.5, −1.5, 1.5) rad and back (2 s each, 1 s cosine moves between), so every position
is visited again once §8.4's slowly rising forgetting factor has settled. Sensors:
``hardware`` runs the loop through the emulated card (:class:`~puma_sim.board.Board`, preset
counters) and takes the samples from its words (:mod:`~puma_tools.identify.words`); ``ideal``
uses exact angles and continuous volts.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from puma_description.board import BoardSpec, load_board_spec
from puma_description.dynamics import NOMINAL, ModelVariant
from puma_description.parameters import PlantParameters, load_parameters
from puma_dsp.controller import preset_count
from puma_dsp.identification import Prbs
from puma_dsp.laws import ControlLaw, GainError, Reference, make_law
from puma_msgs_py.codecs import CountUnwrapper, volts_to_dac_word
from puma_msgs_py.codecs.messages import CommandWords
from puma_sim.board import Board
from puma_sim.plant import Plant
from puma_tools.identify.errors import IdentifyError
from puma_tools.identify.words import hardware_series

FloatArray = npt.NDArray[np.float64]
MOTIONS = ("small", "large")
SENSORS = ("hardware", "ideal")
JOINTS = (1, 2, 3)
STABILISER: Mapping[str, float] = {"kg": 100.0, "ti": 0.5, "td": 0.0}
"""The PID gains holding the joint under test (V/rad, s, s): soft, so that the volts are mostly
the PRBS rather than feedback of the output (under the stiff preset PID the fit would identify
the closed loop)."""
SMALL_AT = (0.0, 0.0, 0.0)
LARGE_FROM = (-0.5, 0.5, -0.5)
LARGE_TO = (1.5, -1.5, 1.5)
LARGE_HOLDS = 5
LARGE_HOLD_S = 2.0
LARGE_MOVE_S = 1.0


@dataclass(frozen=True)
class JointSamples:
    """One joint's identification data at interval ``h`` (s), k = 0 … n − 1 at t = k·h.

    ``y`` (n,) the joint's angle (rad); ``u`` (n,) the motor volts held from k·h to (k + 1)·h
    (V); ``q`` (n, 3) the whole configuration (rad; for the position summary and the local
    reference models); ``source`` says where the data came from.
    """

    joint: int
    h: float
    y: FloatArray
    u: FloatArray
    q: FloatArray
    source: str

    def __post_init__(self) -> None:
        n = len(self.y)
        if self.joint not in JOINTS:
            raise IdentifyError(f"joint {self.joint!r} is not one of 1, 2, 3")
        if not (math.isfinite(self.h) and self.h > 0.0):
            raise IdentifyError(f"sampling interval {self.h!r} s must be finite and > 0")
        if self.y.shape != (n,) or self.u.shape != (n,) or self.q.shape != (n, 3):
            raise IdentifyError(
                f"joint {self.joint} samples: y {self.y.shape}, u {self.u.shape} and q "
                f"{self.q.shape} must be (n,), (n,) and (n, 3)"
            )
        if n < 3:
            raise IdentifyError(f"joint {self.joint} has {n} samples; a 2nd-order fit needs >= 3")

    @property
    def t(self) -> FloatArray:
        """Sample times (s from the first sample)."""
        return np.arange(len(self.y), dtype=np.float64) * self.h


@dataclass(frozen=True)
class Excitation:
    """The PRBS added to the stabiliser's volts: ±``amplitude`` V, each bit held ``clock``
    samples, a ``bits``-bit register (:class:`puma_dsp.identification.Prbs`)."""

    amplitude: float = 5.0
    clock: int = 8
    bits: int = 9


def _positive(name: str, value: float, zero: bool = False) -> None:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value) \
            or value < 0.0 or (value == 0.0 and not zero):
        raise IdentifyError(f"{name} is {value!r}; it must be a finite number > 0"
                            + (" or 0" if zero else ""))


@dataclass(frozen=True)
class Experiment:
    """One identification experiment: the path, its timing, the excitation, the sensors.

    ``positions``: the configurations held in turn (rad); ``hold_s`` each is held, ``move_s``
    the cosine move between two; ``settle_s`` the stabiliser alone at the first one before the
    record starts; ``stabiliser``: the joint under test's PID gains; ``h`` the period (s);
    ``plant_model``: the plant's :class:`ModelVariant` (``ModelVariant(inertia=0, gravity=0)``
    makes it eq. 2.33's decoupled linear model exactly, up to RK4).
    """

    motion: str = "small"
    sensors: str = "hardware"
    positions: tuple[tuple[float, float, float], ...] = (SMALL_AT,)
    hold_s: float = 10.0
    move_s: float = 1.5
    settle_s: float = 1.0
    excitation: Excitation = field(default_factory=Excitation)
    stabiliser: Mapping[str, float] = field(default_factory=lambda: dict(STABILISER))
    h: float = 0.005
    plant_model: ModelVariant = NOMINAL

    def __post_init__(self) -> None:
        if self.motion not in MOTIONS:
            raise IdentifyError(f"unknown motion {self.motion!r}; valid: {', '.join(MOTIONS)}")
        if self.sensors not in SENSORS:
            raise IdentifyError(f"unknown sensors {self.sensors!r}; valid: {', '.join(SENSORS)}")
        if not self.positions:
            raise IdentifyError("an experiment needs at least one position")
        limits = load_parameters().joint_limits
        for i, where in enumerate(self.positions):
            if len(where) != 3:
                raise IdentifyError(f"position {i} {where!r} must hold 3 joint angles")
            for j, (value, (low, high)) in enumerate(zip(where, limits, strict=True)):
                if not (isinstance(value, int | float) and low < value < high):
                    raise IdentifyError(
                        f"position {i}: joint {j + 1} at {value!r} rad is not inside its range "
                        f"({low:.4f}, {high:.4f})"
                    )
        _positive("hold time", self.hold_s)
        _positive("move time", self.move_s)
        _positive("settle time", self.settle_s, zero=True)
        _positive("sampling interval", self.h)
        _positive("prbs amplitude", self.excitation.amplitude)

    @property
    def duration_s(self) -> float:
        """Length of the record (s): the holds and the moves between them."""
        return len(self.positions) * self.hold_s + (len(self.positions) - 1) * self.move_s

    @property
    def samples(self) -> int:
        """Samples in the record."""
        return round(self.duration_s / self.h)

    def reference(self, t: float) -> tuple[float, float, float]:
        """The configuration the joints are held at or moving to at ``t`` (s into the record)."""
        period = self.hold_s + self.move_s
        i = min(int(max(t, 0.0) // period), len(self.positions) - 1)
        here = self.positions[i]
        into = t - i * period - self.hold_s
        if i == len(self.positions) - 1 or into <= 0.0:
            return here
        s = 0.5 - 0.5 * math.cos(math.pi * min(into / self.move_s, 1.0))
        there = self.positions[i + 1]
        return (here[0] + s * (there[0] - here[0]), here[1] + s * (there[1] - here[1]),
                here[2] + s * (there[2] - here[2]))

    def bin_edges(self, joint: int) -> tuple[float, ...]:
        """Position bin edges for ``joint`` (rad): midway between its held positions."""
        held = sorted({p[joint - 1] for p in self.positions})
        return tuple(0.5 * (a + b) for a, b in itertools.pairwise(held))


def experiment(motion: str = "small", sensors: str = "hardware") -> Experiment:
    """The standard experiment of ``motion`` (``small`` or ``large``), see the module."""
    if motion == "small":
        return Experiment("small", sensors)
    if motion == "large":
        steps = np.linspace(0.0, 1.0, LARGE_HOLDS)
        a, b = np.asarray(LARGE_FROM), np.asarray(LARGE_TO)
        there = [_configuration(a + s * (b - a)) for s in steps]
        path = (*there, *there[-2::-1])
        return Experiment("large", sensors, path, hold_s=LARGE_HOLD_S, move_s=LARGE_MOVE_S)
    raise IdentifyError(f"unknown motion {motion!r}; valid: {', '.join(MOTIONS)}")


def _configuration(q: FloatArray) -> tuple[float, float, float]:
    return float(q[0]), float(q[1]), float(q[2])


def parse_joints(text: str) -> tuple[int, ...]:
    """``"1,3"`` → (1, 3); refuses anything but distinct joints 1-3, naming the value."""
    joints: list[int] = []
    for part in text.split(","):
        item = part.strip()
        if item not in ("1", "2", "3"):
            raise IdentifyError(f"joint {item!r} in {text!r} is not one of 1, 2, 3")
        if int(item) in joints:
            raise IdentifyError(f"joint {item} is given twice in {text!r}")
        joints.append(int(item))
    return tuple(sorted(joints))


def _check_joints(joints: Sequence[int]) -> tuple[int, ...]:
    chosen = tuple(joints)
    if not chosen or any(isinstance(j, bool) or j not in JOINTS for j in chosen) \
            or len(set(chosen)) != len(chosen):
        raise IdentifyError(f"joints {list(joints)!r} must be distinct joints among 1, 2, 3")
    return chosen


class _Arm:
    """One joint's run: joint ``excited`` gets the PRBS; the three laws and (hardware) card."""

    def __init__(
        self, plan: Experiment, excited: int, spec: BoardSpec, params: PlantParameters
    ) -> None:
        self.excited = excited
        self.spec = spec
        self.ranges = [(float(lo), float(hi)) for lo, hi in params.joint_limits]
        h = plan.h
        try:
            self.laws: list[ControlLaw] = [
                make_law("pid", j, h, dict(plan.stabiliser) if j == excited else None)
                for j in JOINTS
            ]
        except GainError as error:
            raise IdentifyError(f"stabiliser of joint {excited}: {error}") from None
        e = plan.excitation
        self.prbs = Prbs(e.bits, e.amplitude, e.clock, seed=excited)
        self.board: Board | None = None
        self.counters: list[CountUnwrapper] = []
        if plan.sensors == "hardware":
            self.board = Board(spec, plan.positions[0], preset=True)
            self.board.set_brake_enable(True)

    def volts(self, now_ns: int, q: Sequence[float], r: Sequence[float], excite: bool,
              record: list[list[int]]) -> tuple[float, float, float]:
        """The volts of the step at ``now_ns`` for true angles ``q`` and references ``r``;
        appends the step's counter and DAC words to ``record`` (hardware sensors)."""
        dither = self.prbs.next() if excite else 0.0
        board = self.board
        if board is None:
            ideal = [law.step(q[j], Reference(r[j])) + (dither if j + 1 == self.excited else 0.0)
                     for j, law in enumerate(self.laws)]
            return ideal[0], ideal[1], ideal[2]
        spec = self.spec
        words = board.sense(now_ns, q)
        if not self.counters:
            self.counters = [
                CountUnwrapper(preset_count(w.encoder_count, c.encoder.counts_per_rad, span))
                for w, c, span in zip(words, spec.joints, self.ranges, strict=True)
            ]
        dac = []
        for j, law in enumerate(self.laws):
            cal = spec.joints[j]
            angle = self.counters[j].update(words[j].encoder_count) * cal.encoder.rad_per_count
            v = law.step(angle, Reference(r[j])) + (dither if j + 1 == self.excited else 0.0)
            word = volts_to_dac_word(v, spec.dac)
            board.command(j + 1, CommandWords(now_ns, word, False))
            dac.append(word)
        record.append([w.encoder_count for w in words] + dac)
        return board.actuate().volts


def _run_arm(
    plan: Experiment, arm: _Arm, params: PlantParameters
) -> tuple[FloatArray, FloatArray]:
    """One joint's run: the configuration q (n, 3) and volts u (n, 3) of the record."""
    plant = Plant(params, variant=plan.plant_model)  # one arm: the fast scalar path
    plant.set_positions(plan.positions[0])
    h, h_ns = plan.h, round(plan.h * 1e9)
    settle = round(plan.settle_s / h)
    total = settle + plan.samples
    q_true = np.empty((total, 3))
    volts = np.empty((total, 3))
    words: list[list[int]] = []
    limit = params.voltage_limit
    for k in range(total):
        q = plant.state[0, 0:3]
        q_true[k] = q
        v = arm.volts(k * h_ns, q.tolist(), plan.reference((k - settle) * h), k >= settle, words)
        volts[k] = np.clip(v, -limit, limit)
        plant.step(volts[k], h)
    if arm.board is None:
        return q_true[settle:], volts[settle:]
    table = np.asarray(words, dtype=np.int64)
    series = hardware_series(table[:, 0:3], table[:, 3:6], arm.spec, params)
    return series.q[settle:], series.u[settle:]


def run_experiment(plan: Experiment, joints: Sequence[int] = JOINTS) -> dict[int, JointSamples]:
    """Run ``plan`` once per joint in ``joints``; the samples by joint."""
    chosen = _check_joints(joints)
    params = load_parameters()
    spec = load_board_spec()
    result = {}
    for joint in chosen:
        q, u = _run_arm(plan, _Arm(plan, joint, spec, params), params)
        result[joint] = JointSamples(
            joint, plan.h, q[:, joint - 1].copy(), u[:, joint - 1].copy(), q,
            f"plant, {plan.motion} motion, {plan.sensors} sensors",
        )
    return result


__all__ = [
    "JOINTS", "MOTIONS", "SENSORS", "STABILISER", "Excitation", "Experiment", "JointSamples",
    "experiment", "parse_joints", "run_experiment",
]

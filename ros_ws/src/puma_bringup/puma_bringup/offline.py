"""The run loop with no ROS: the graph's plant, board and DSP objects in one Python loop.

Step k, in the graph's order (docs/architecture.md, "Clock modes"): the plant's state of
step k → the board's words stamped k → each DSP's reply for step k → the board's amplifier
volts and brake line → the plant advances to k + 1. The graph in simulated time does exactly
this with messages in between, so its recording equals this loop's (``--offline``).
With ``sensors="ideal"`` (the thesis's own simulations) the DSPs see the exact angles and the
motors get their continuous volts; there is no board.

:func:`run_offline_batch` runs N arms at once, one batch :class:`~puma_sim.plant.Plant`
step for all of them, each arm with its own DSPs and board (a gain sweep: ``puma evaluate``'s
robustness test); :func:`run_offline` is the batch of one.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, fields, replace
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

from puma_analysis.metrics import JointMetrics, tracking_metrics
from puma_bringup.inject import Injections
from puma_bringup.options import RunOptions, RunOptionsError, RunPlan, plan_run
from puma_description.board import load_board_spec
from puma_description.dynamics import ModelVariant
from puma_description.parameters import load_parameters
from puma_dsp.build import joint_controller, joint_range
from puma_dsp.controller import JointController
from puma_dsp.homing import HomingSettings
from puma_dsp.injection import inject_nan
from puma_dsp.safety import SafetySettings
from puma_dsp.setpoints import joint_table
from puma_msgs_py.codecs.messages import CommandWords, SensorWords, trajectory_from_cdr
from puma_msgs_py.codecs.stamps import seconds_to_ns
from puma_msgs_py.faults import Fault, FaultKind
from puma_msgs_py.topics import JOINT_NAMES
from puma_sim.board import Board, BoardOutput
from puma_sim.plant import Plant
from puma_sim.stops import StopArrivals

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class RunRecord:
    """Every sample of a run, k = 0 … last_step at t = k·h.

    ``q`` rad, ``qd`` rad/s, ``torque`` N·m (ground truth, as ``/joint_states``), ``volts`` V
    (the motor volts applied from step k to k + 1), all shape (K, 3). ``faults``: every fault
    event in step order, the records the graph's nodes publish (board watchdog trips, the
    DSPs' tolerance, saturation, law and adaptation events, hard-stop arrivals). ``plant_s``
    and ``wall_s``: the loop's wall time in the plant and in all, divided among a batch's arms.
    """

    plan: RunPlan
    t: FloatArray
    q: FloatArray
    qd: FloatArray
    torque: FloatArray
    volts: FloatArray
    faults: tuple[Fault, ...]
    plant_s: float = 0.0  #: wall s spent integrating the plant (a batch's, shared per arm)
    wall_s: float = 0.0  #: wall s of the whole loop (likewise shared per arm)

    @property
    def serious_faults(self) -> tuple[Fault, ...]:
        """The faults at ERROR level (every kind but the warnings: saturation, hard stops, an
        adaptive law's fallback): what gives ``puma run`` its fault exit code."""
        return tuple(f for f in self.faults if f.serious)

    def metrics(self) -> list[JointMetrics]:
        """Per-joint tracking metrics over the measured move."""
        k0 = self.plan.start_step
        return tracking_metrics(self.plan.table.q, self.q[k0:], self.plan.scenario.h)


def build_controllers(plan: RunPlan) -> list[JointController]:
    """The three DSPs of a run, each holding its column of the downloaded move."""
    options = plan.options
    homing: HomingSettings | None = options.homing_settings if options.homing else None
    params = load_parameters()
    board = load_board_spec()
    arrays = trajectory_from_cdr(plan.setpoints_cdr())
    model = ModelVariant(gravity=plan.scenario.model_gravity_scale)
    controllers = []
    for joint, name in enumerate(JOINT_NAMES, start=1):
        controller = joint_controller(
            joint, options.law, plan.scenario.h, homing, gains=options.joint_gains(joint),
            board=board, params=params, model=model,
            safety=SafetySettings(path_tolerance_rad=options.path_tolerance_rad),
        )
        controller.set_table(joint_table(arrays, name, plan.h_ns, joint_range(params, joint)))
        nan_at = options.injections.nan_at_s[joint - 1]
        if nan_at is not None:
            inject_nan(controller, seconds_to_ns(nan_at))
        controllers.append(controller)
    return controllers


ARM_FIELDS = ("law", "gains")
"""The options in which the arms of one batch may differ; they share everything else."""


def check_batch(arms: Sequence[RunOptions]) -> None:
    """Raise :class:`RunOptionsError` unless ``arms`` can run as one batch of the plant.

    The arms share one plant (its payload, model and step grid), so they must share every
    option but :data:`ARM_FIELDS`.
    """
    if not arms:
        raise RunOptionsError("a batch of runs needs at least one arm")
    first = arms[0]
    shared = [f.name for f in fields(RunOptions) if f.name not in ARM_FIELDS]
    for index, arm in enumerate(arms[1:], start=1):
        for name in shared:
            if getattr(arm, name) != getattr(first, name):
                raise RunOptionsError(
                    f"arm {index} of the batch differs from arm 0 in {name} "
                    f"({getattr(arm, name)!r} against {getattr(first, name)!r}); the arms of "
                    f"one batch may differ only in {', '.join(ARM_FIELDS)}"
                )


class StepTrace(NamedTuple):
    """What one step of the hardware-word loop exchanged, for an observer of the loop.

    ``state`` (9,) q, q̇, i of step k; ``torque`` (3,) N·m; ``sensors`` / ``commands`` the
    board's words and the DSPs' replies (stamped k·h; None for a DSP whose sample was lost, an
    injected fault); ``out`` the board's output;
    ``controllers`` the three DSPs after their step.
    """

    k: int
    now_ns: int
    state: FloatArray
    torque: FloatArray
    sensors: tuple[SensorWords, ...]
    commands: tuple[CommandWords | None, ...]
    out: BoardOutput
    controllers: tuple[JointController, ...]


PlantFactory = Callable[..., Any]
"""Builds the loop's plant as ``factory(arms=N, variant=ModelVariant)``: :class:`Plant` by
default, or another arm with its interface (state, set_positions, set_brakes, set_payload,
torques, step; e.g. :class:`puma_tools.identify.model.IdentifiedPlant`)."""


def run_offline(
    options: RunOptions,
    observe: Callable[[StepTrace], None] | None = None,
    plant_factory: PlantFactory = Plant,
) -> RunRecord:
    """Run ``options`` in one Python loop and return every sample.

    ``observe`` (hardware sensors only) is called once per step with its :class:`StepTrace`,
    e.g. to record the loop's messages or follow the DSPs' internals. ``plant_factory``: the
    arm the laws control (:data:`PlantFactory`).
    """
    return run_offline_batch([options], observe, plant_factory)[0]


def offline_only(injections: Injections) -> None:
    """Refuse the injected faults that need the node graph (processes, a late sample)."""
    if injections.processes or any(injections.encoder_delay_s):
        kinds = sorted({p.action for p in injections.processes}
                       | ({"delay"} if any(injections.encoder_delay_s) else set()))
        raise RunOptionsError(
            f"--inject {', '.join(kinds)} acts on the node graph; the offline loop has no "
            "processes or message timing (run without --offline)"
        )


class _Arm:
    """One arm of a batch: its plan, its three DSPs and (hardware sensors) its board."""

    def __init__(self, options: RunOptions) -> None:
        offline_only(options.injections)
        self.plan = plan_run(options)
        self.controllers = build_controllers(self.plan)
        self.board: Board | None = None
        if options.sensors != "ideal":
            self.board = Board(
                load_board_spec(), self.plan.start_q, preset=not options.homing,
                power_on_words=options.power_on_words, link=options.injections.link,
            )
            self.board.set_brake_enable(True)
        self.faults: list[Fault] = []
        self._abort_action = options.abort_action
        self._aborted = False
        self._seen = 0  # faults already looked at for the first serious one
        self._braked = False  # ideal sensors (no board): the brakes applied by a fault
        self._tripped = False
        self._stops = StopArrivals()

    def step(
        self, k: int, now_ns: int, state: FloatArray, torque: FloatArray,
        observe: Callable[[StepTrace], None] | None,
    ) -> tuple[tuple[float, ...], bool]:
        """The DSPs' step k for ``state`` (9,): the motor volts and whether the brakes are off."""
        q = state[0:3].tolist()
        controllers = self.controllers
        if self.board is None:
            released = not self._braked
            volts = tuple(
                c.step_ideal(now_ns, q[j], released) for j, c in enumerate(controllers)
            )
            self._collect()
            return volts, not self._braked
        words = self.board.sense(now_ns, q)
        delivered = self.board.delivered
        # A lost sample (injected) never reaches its DSP, which therefore does not reply.
        commands = tuple(
            c.step(now_ns, words[j]) if delivered[j] else None for j, c in enumerate(controllers)
        )
        for j, command in enumerate(commands, start=1):
            if command is not None:
                self.board.command(j, command)
        out = self.board.actuate()
        if out.tripped and not self._tripped:
            self.faults.append(Fault(now_ns, FaultKind.WATCHDOG, out.fault, "board"))
        self._tripped = out.tripped
        self._collect()
        if observe is not None:
            observe(StepTrace(k, now_ns, state, torque, words, commands, out, tuple(controllers)))
        return out.volts, out.brake_release

    def _collect(self) -> None:
        """Drain the DSPs' events under their node names (as the DSP nodes publish them); at
        the first serious one, do what the upper node does: every joint holds, or brakes."""
        for j, c in enumerate(self.controllers, start=1):
            if c.events:
                self.faults.extend(replace(f, node=f"dsp{j}") for f in c.drain())
        if self._aborted or self._seen == len(self.faults):
            return
        new, self._seen = self.faults[self._seen :], len(self.faults)
        serious = next((f for f in new if f.serious), None)
        if serious is not None:
            self._aborted = True
            if serious.reaction(self._abort_action) == "brake":
                if self.board is not None:
                    self.board.set_brake_enable(False)
                self._braked = True
            else:
                for c in self.controllers:
                    c.hold()

    def stops(self, hits: Sequence[bool], t_ns: int, step: int) -> None:
        """The plant's hard-stop arrivals of this arm's last step (as the plant node's)."""
        self.faults.extend(replace(f, node="plant") for f in self._stops.update(hits, t_ns, step))


def run_offline_batch(
    arms: Sequence[RunOptions],
    observe: Callable[[StepTrace], None] | None = None,
    plant_factory: PlantFactory = Plant,
) -> list[RunRecord]:
    """Run several arms at once on one batch :class:`~puma_sim.plant.Plant`.

    Each arm has its own DSPs (and board), built from its options; the plant advances all arms
    in one step (state (N, 9)). The arms may differ only in :data:`ARM_FIELDS`
    (:func:`check_batch`), e.g. a gain sweep; one arm is exactly :func:`run_offline`.
    ``observe`` follows a batch of one arm only.
    """
    check_batch(arms)
    if observe is not None and len(arms) > 1:
        raise RunOptionsError(f"observe follows one arm; this batch has {len(arms)}")
    batch = [_Arm(options) for options in arms]
    plan = batch[0].plan
    options = plan.options
    h = plan.scenario.h
    n = len(batch)
    plant = plant_factory(arms=n, variant=options.plant_model)
    plant.set_positions(plan.start_q)
    payload = plan.scenario.payload
    # The plant node's rule: the mass is added before integrating from the first k·h ≥ its time.
    payload_step = None if plan.payload_ns is None else -(-plan.payload_ns // plan.h_ns)
    samples = plan.last_step + 1
    states = np.empty((n, samples, 9))
    torque = np.empty((n, samples, 3))
    volts = np.empty((n, samples, 3))
    braked = np.zeros((n, 1), dtype=bool)
    plant_s = 0.0
    started = time.perf_counter()
    for k in range(samples):
        now_ns = k * plan.h_ns
        if payload is not None and k == payload_step and plan.scenario.model_payload:
            for arm in batch:  # a known load: the laws' models take it from this sample on
                for controller in arm.controllers:
                    controller.set_payload(payload.mass)
        states[:, k] = plant.state
        torque[:, k] = plant.torques()
        for a, arm in enumerate(batch):
            volts[a, k], released = arm.step(k, now_ns, states[a, k], torque[a, k], observe)
            braked[a, 0] = not released
        if k < plan.last_step:
            plant.set_brakes(braked)
            if payload is not None and k == payload_step:
                plant.set_payload(payload.mass)
            before = time.perf_counter()
            hits = plant.step(volts[:, k], h).limit_hits.tolist()
            plant_s += time.perf_counter() - before
            for a, arm in enumerate(batch):
                arm.stops(hits[a], (k + 1) * plan.h_ns, k + 1)
    wall_s = time.perf_counter() - started
    t = np.arange(samples, dtype=np.float64) * h
    return [
        RunRecord(arm.plan, t, states[a, :, 0:3], states[a, :, 3:6], torque[a], volts[a],
                  tuple(arm.faults), plant_s=plant_s / n, wall_s=wall_s / n)
        for a, arm in enumerate(batch)
    ]


__all__ = [
    "ARM_FIELDS",
    "RunRecord",
    "StepTrace",
    "build_controllers",
    "check_batch",
    "run_offline",
    "run_offline_batch",
]

"""The run loop with no ROS: the graph's plant, board and DSP objects in one Python loop.

Step k, in the graph's order (ARCHITECTURE "Clock modes"): the plant's state of step k → the
board's words stamped k → each DSP's reply for step k → the board's amplifier volts and brake
line → the plant advances to k + 1. The graph in simulated time does exactly this with
messages in between, so its recording equals this loop's (``--offline``).
With ``sensors="ideal"`` (the thesis's own simulations) the DSPs see the exact angles and the
motors get their continuous volts; there is no board.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from puma_dsp.build import joint_controller, joint_range
from puma_dsp.controller import JointController
from puma_dsp.homing import HomingSettings
from puma_dsp.laws import law_condition
from puma_dsp.setpoints import joint_table
from puma_msgs_py.codecs.messages import CommandWords, SensorWords, trajectory_from_msg
from puma_msgs_py.topics import JOINT_NAMES
from puma_sim.board import Board, BoardOutput, load_board_spec
from puma_sim.model.dynamics import ModelVariant
from puma_sim.model.parameters import load_parameters
from puma_sim.model.plant import Plant
from puma_upper.analysis.metrics import JointMetrics, tracking_metrics
from puma_upper.run.options import RunOptions, RunPlan, plan_run

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class RunRecord:
    """Every sample of a run, k = 0 … last_step at t = k·h.

    ``q`` rad, ``qd`` rad/s, ``torque`` N·m (ground truth, as ``/joint_states``), ``volts`` V
    (the motor volts applied from step k to k + 1), all shape (K, 3).
    """

    plan: RunPlan
    t: FloatArray
    q: FloatArray
    qd: FloatArray
    torque: FloatArray
    volts: FloatArray
    faults: tuple[str, ...]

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
    arrays = trajectory_from_msg(plan.setpoints_message())
    model = ModelVariant(gravity=plan.scenario.model_gravity_scale)
    controllers = []
    for joint, name in enumerate(JOINT_NAMES, start=1):
        controller = joint_controller(
            joint, options.law, plan.scenario.h, homing, board=board, params=params, model=model
        )
        controller.set_table(joint_table(arrays, name, plan.h_ns, joint_range(params, joint)))
        controllers.append(controller)
    return controllers


class StepTrace(NamedTuple):
    """What one step of the hardware-word loop exchanged, for an observer of the loop.

    ``state`` (9,) q, q̇, i of step k; ``torque`` (3,) N·m; ``sensors`` / ``commands`` the
    board's words and the DSPs' replies (stamped k·h); ``out`` the board's output;
    ``controllers`` the three DSPs after their step.
    """

    k: int
    now_ns: int
    state: FloatArray
    torque: FloatArray
    sensors: tuple[SensorWords, ...]
    commands: tuple[CommandWords, ...]
    out: BoardOutput
    controllers: tuple[JointController, ...]


def run_offline(
    options: RunOptions, observe: Callable[[StepTrace], None] | None = None
) -> RunRecord:
    """Run ``options`` in one Python loop and return every sample.

    ``observe`` (hardware sensors only) is called once per step with its :class:`StepTrace`,
    e.g. to record the loop's messages or follow the DSPs' internals.
    """
    plan = plan_run(options)
    h = plan.scenario.h
    controllers = build_controllers(plan)
    plant = Plant()
    plant.set_positions(plan.start_q)
    board = Board(
        load_board_spec(), plan.start_q, preset=not options.homing,
        power_on_words=options.power_on_words,
    )
    board.set_brake_enable(True)
    ideal = options.sensors == "ideal"
    payload = plan.scenario.payload
    # The plant node's rule: the mass is added before integrating from the first k·h ≥ its time.
    payload_step = None if plan.payload_ns is None else -(-plan.payload_ns // plan.h_ns)
    samples = plan.last_step + 1
    states = np.empty((samples, 9))
    torque = np.empty((samples, 3))
    volts = np.empty((samples, 3))
    faults: list[str] = []
    for k in range(samples):
        now_ns = k * plan.h_ns
        states[k] = plant.state[0]
        torque[k] = plant.torques()[0]
        q = states[k, 0:3].tolist()
        if ideal:
            v = tuple(c.step_ideal(now_ns, q[j]) for j, c in enumerate(controllers))
            released = True
        else:
            words = board.sense(now_ns, q)
            commands = tuple(c.step(now_ns, words[j]) for j, c in enumerate(controllers))
            for j, command in enumerate(commands, start=1):
                board.command(j, command)
            out = board.actuate()
            v, released = out.volts, out.brake_release
            if out.fault:
                faults.append(out.fault)
            if observe is not None:
                observe(StepTrace(k, now_ns, states[k], torque[k], words, commands, out,
                                  tuple(controllers)))
        volts[k] = v
        if k < plan.last_step:
            plant.set_brakes(not released)
            if payload is not None and k == payload_step:
                plant.set_payload(payload.mass)
            plant.step(v, h)
    faults.extend(f"joint {j}: {c.fault}" for j, c in enumerate(controllers, 1) if c.fault)
    for j, c in enumerate(controllers, 1):
        law_fault = law_condition(c.law).get("law_fault")
        if law_fault:
            faults.append(f"joint {j}: law {c.law.name}: {law_fault}")
    t = np.arange(samples, dtype=np.float64) * h
    return RunRecord(plan, t, states[:, 0:3], states[:, 3:6], torque, volts, tuple(faults))


__all__ = ["RunRecord", "StepTrace", "build_controllers", "run_offline"]

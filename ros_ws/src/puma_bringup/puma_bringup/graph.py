"""The one description of the node graph of a run (docs/architecture.md).

:func:`describe_graph` turns a :class:`~puma_bringup.options.RunPlan` into the nodes of the
run, each with its role, console script, node class and parameters. ``puma run`` starts them
as processes (``--ros-args --params-file``) or composes them in one process; the integration
tests compose them; the launch file shipped in ``puma_bringup/launch`` builds launch_ros
``Node`` actions from the same list.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from puma_bringup.options import WALL_LEAD_S, RunOptions, RunOptionsError, RunPlan
from puma_msgs_py import topics


@dataclass(frozen=True, slots=True)
class NodeSpec:
    """One node of the graph.

    ``name``: the node's name (also its role); ``package`` / ``executable``: its ament package
    and console script; ``factory``: ``module:Class`` of the node for composition;
    ``parameters``: ROS parameter values (SI units, as each node documents them);
    ``namespace``: the node's namespace (``""``: the root), its topics resolved in it, and
    ``/clock`` remapped to ``<namespace>/clock`` so that each arm has a clock of its own.
    """

    name: str
    package: str
    executable: str
    factory: str
    parameters: dict[str, Any] = field(default_factory=dict)
    namespace: str = ""

    def node_class(self) -> Any:
        """Import and return the node class."""
        module, _, cls = self.factory.partition(":")
        return getattr(importlib.import_module(module), cls)

    def remaps(self) -> list[str]:
        """The ``--ros-args`` remapping arguments: the node's name, and its namespace."""
        arguments = ["-r", f"__node:={self.name}"]
        if self.namespace:
            ns = "/" + self.namespace.strip("/")
            arguments += ["-r", f"__ns:={ns}", "-r", f"{topics.CLOCK}:={ns}{topics.CLOCK}"]
        return arguments

    def arguments(self, params_file: Path) -> list[str]:
        """Command-line arguments of the console script, parameters from ``params_file``."""
        return ["--ros-args", "--params-file", str(params_file), *self.remaps()]


RECORDER_QUIET_S = 0.1
"""Wall s of quiet after which a graph's recorder has everything: it is stopped after every
other node process has ended (:mod:`puma_bringup.launcher`), so nothing more is on its way
(its own default, 0.3 s, is for a recorder stopped while others still publish)."""

CONFIG_FILES = {"puma_plant": "plant", "puma_board": "board", "puma_dsp": "dsp",
                "puma_upper": "upper"}
"""The console scripts whose package installs a parameters file, ``config/<name>.yaml``."""


def installed_parameter_files(spec: NodeSpec) -> list[str]:
    """The installed parameters file of ``spec``'s node (``share/<package>/config``), if it
    has one: a launch file gives it first, then the spec's own values."""
    from ament_index_python.packages import get_package_share_directory  # noqa: PLC0415

    name = CONFIG_FILES.get(spec.executable)
    if name is None:
        return []
    path = Path(get_package_share_directory(spec.package)) / "config" / f"{name}.yaml"
    return [str(path)] if path.exists() else []


def params_document(specs: list[NodeSpec]) -> dict[str, Any]:
    """A ROS 2 parameters file (``name: {ros__parameters: …}``, the node's fully qualified name
    under a namespace) for every node of ``specs``."""
    return {
        (f"/{spec.namespace.strip('/')}/{spec.name}" if spec.namespace else spec.name):
        {"ros__parameters": dict(spec.parameters)}
        for spec in specs
    }


def _overrides(options: RunOptions, joint: int) -> list[tuple[str, float]]:
    """The DSP's ``gains.<key>`` overrides of ``joint`` (none: the law's presets)."""
    return list((options.joint_gains(joint) or {}).items())


def _board_injections(options: RunOptions) -> dict[str, Any]:
    """The board's ``inject_*`` parameters (its link faults and sample delays)."""
    injections = options.injections
    link = injections.link
    return {
        "inject_drop_encoder": list(link.drop_encoder), "inject_drop_dac": list(link.drop_dac),
        "inject_adc_noise_lsb": link.adc_noise_lsb, "inject_seed": link.seed,
        "inject_encoder_delay_s": list(injections.encoder_delay_s),
    }


def _nan_at(options: RunOptions, joint: int) -> float:
    """The DSP's ``inject_nan_at`` (s; −1 = none)."""
    at = options.injections.nan_at_s[joint - 1]
    return -1.0 if at is None else at


def _model_payload(plan: RunPlan) -> dict[str, float]:
    """The DSP's ``model_payload_kg`` and ``model_payload_time`` (s; −1 = never): the
    scenario's payload when its law's model is told of it (``model_payload``)."""
    payload = plan.scenario.payload
    if payload is None or not plan.scenario.model_payload or plan.payload_ns is None:
        return {"model_payload_kg": 0.0, "model_payload_time": -1.0}
    return {"model_payload_kg": payload.mass, "model_payload_time": plan.payload_ns / 1e9}


def describe_graph(plan: RunPlan, record_path: Path | None) -> list[NodeSpec]:
    """The nodes of ``plan``'s run, recorder included when ``record_path`` is given.

    The upper node is given the scenario's :attr:`~puma_upper.trajectory.Scenario.origin` (a
    built-in name or a file's absolute path) and plans it itself; a scenario built in code has
    none and is refused (write it to a file first).
    """
    options = plan.options
    if not plan.scenario.origin:
        raise RunOptionsError(
            f"scenario {plan.scenario.name} was built in code; the upper node loads a "
            "scenario by name or file, so write it to a file first (write_scenario)"
        )
    sim = options.clock == "sim"
    roles = [role for role in topics.GRAPH_ROLES if role != "recorder" or record_path]
    if options.injections.processes:  # puma run's monitor follows the clock to inject them:
        roles.append("operator")  # the plant starts once it listens, so none comes late
    h = plan.scenario.h
    start = [float(q) for q in plan.start_q]
    common = {"use_sim_time": sim, "roles": roles}
    priority = {"lockstep_priority": options.lockstep_priority}  # the loop's processes
    # The recorder one below: it yields to the loop, not to the rest of the host (whose busy
    # processes would otherwise starve it while the loop runs ahead of them).
    asked = options.lockstep_priority
    recorder_priority = max(asked - 1, 1) if asked else 0
    payload = plan.scenario.payload
    # In wall time the plant starts up to a lead before the download; give it that margin.
    last_step = plan.last_step + (0 if sim else round(WALL_LEAD_S / h))
    specs = [
        NodeSpec("plant", "puma_sim", "puma_plant", "puma_sim.nodes.plant:PlantNode", {
            "roles": roles, "start_q": start, "h": h, "last_step": last_step,
            "lockstep": sim, "clock_hz": options.clock_hz, **priority,
            "payload_mass": payload.mass if payload else 0.0,
            "payload_time": plan.payload_ns / 1e9 if plan.payload_ns is not None else -1.0,
            "plant_gravity_scale": options.plant_model.gravity,
            "plant_inertia_scale": options.plant_model.inertia,
            "plant_friction_scale": options.plant_model.friction,
        }),
        NodeSpec("board", "puma_sim", "puma_board", "puma_sim.nodes.board:BoardNode", {
            "roles": roles, "start_q": start, "preset": not options.homing,
            "power_on_words": list(options.power_on_words), "lockstep": sim, **priority,
            "watchdog_periods": options.watchdog_periods,
            **_board_injections(options),
        }),
    ]
    settings = options.homing_settings
    for joint in topics.JOINTS:
        specs.append(NodeSpec(
            f"dsp{joint}", "puma_dsp", "puma_dsp", "puma_dsp.nodes.dsp:DspNode", {
                # lockstep: a DSP ticks on each stamped sample and needs no /clock
                "roles": roles, "use_sim_time": False, "lockstep": sim, **priority,
                "wait_for_setpoints": True,  # the loop starts with the scenario's move
                "joint": joint, "law": options.law, "h": h,
                "homing": options.homing, "homing_speed_rev_s": settings.speed_rev_s,
                "homing_budget_s": settings.budget_s, "homing_approach_s": settings.approach_s,
                "model_gravity_scale": plan.scenario.model_gravity_scale,
                **_model_payload(plan),
                "path_tolerance": options.path_tolerance_rad,
                "sensor_timeout_periods": options.watchdog_periods,
                "inject_nan_at": _nan_at(options, joint),
                **{f"gains.{key}": value for key, value in _overrides(options, joint)},
            },
        ))
    specs.append(NodeSpec("upper", "puma_upper", "puma_upper", "puma_upper.nodes.upper:UpperNode", {
        **common, "scenario": plan.scenario.origin, "h": h,
        "start_delay": options.move_start_s, "release_brakes": True,
        "run_length": options.run_length or 0.0, "abort_action": options.abort_action,
    }))
    if record_path is not None:
        specs.append(NodeSpec(
            "recorder", "puma_bringup", "puma_recorder", "puma_bringup.nodes.recorder:RecorderNode",
            # lockstep: log time from the recorded /clock (no second /clock subscription)
            {"use_sim_time": False, "lockstep": sim, "path": str(record_path), "roles": roles,
             "lockstep_priority": recorder_priority, "drain_quiet_s": RECORDER_QUIET_S},
        ))
    return specs


__all__ = ["CONFIG_FILES", "RECORDER_QUIET_S", "NodeSpec", "describe_graph",
           "installed_parameter_files", "params_document"]

"""The open arm: the graph ``puma bringup`` starts, which holds and waits for goals.

Unlike a run (:mod:`puma_bringup.options`), nothing is downloaded at start-up: the arm comes
up (counters preset, or homed), the upper level releases the brakes once every DSP listens,
every joint holds where it is, and goals on ``/upper/goal`` or ``/upper/goal_pose`` move it,
for as long as the graph runs. In simulated time the plant keeps stepping while the arm holds,
at most ``rate`` simulated seconds per wall second.
"""

from __future__ import annotations

import dataclasses
import math
import re
from dataclasses import dataclass
from pathlib import Path

from puma_bringup.graph import RECORDER_QUIET_S, NodeSpec
from puma_bringup.options import ABORT_ACTIONS, CLOCKS, RunOptionsError
from puma_dsp.build import check_homing
from puma_dsp.laws import law_names
from puma_msgs_py import topics
from puma_upper.start_check import DEFAULT_START_TOLERANCE
from puma_upper.trajectory import PUMA560_JOINT_RANGES

H = 0.005
"""s: the DSPs' sample period and the plant's step (200 Hz, thesis §2.3)."""
_NAMESPACE = re.compile(r"/?[A-Za-z_][A-Za-z0-9_]*(/[A-Za-z_][A-Za-z0-9_]*)*/?")


@dataclass(frozen=True, slots=True)
class ArmOptions:
    """How the arm comes up (``puma bringup``'s flags), checked on construction.

    ``clock``: ``wall`` (real time) or ``sim`` (lockstep simulated time); ``rate``: sim only,
    most simulated s per wall s (1.0 real time, 0 as fast as the loop goes); ``law``: the
    DSPs' control law; ``homing``: home at start-up (else counters preset); ``start_q``: the
    arm's true position at power-on (rad); ``start_tolerance``: rad, how far a goal's first
    point may be from the arm (0 unchecked); ``path_tolerance``: rad, largest error of a move
    (0 unchecked); ``abort_action``: ``hold`` or ``brake`` after a serious fault;
    ``watchdog_periods``: missed periods before the board's watchdog acts (the card's 3).
    """

    clock: str = "wall"
    rate: float = 1.0
    law: str = "pid"
    homing: bool = False
    start_q: tuple[float, float, float] = (0.0, 0.0, 0.0)
    start_tolerance: float = DEFAULT_START_TOLERANCE
    path_tolerance: float = 0.0
    abort_action: str = "hold"
    watchdog_periods: int = 3

    def __post_init__(self) -> None:
        for what, value, valid in (("clock", self.clock, CLOCKS), ("law", self.law, law_names()),
                                   ("abort action", self.abort_action, ABORT_ACTIONS)):
            if value not in valid:
                raise RunOptionsError(f"unknown {what} {value!r}; valid: {', '.join(valid)}")
        for what, number in (("rate", self.rate), ("start tolerance", self.start_tolerance),
                             ("path tolerance", self.path_tolerance)):
            if not (math.isfinite(number) and number >= 0.0):
                raise RunOptionsError(f"{what} {number!r} must be a finite number >= 0")
        if len(self.start_q) != len(topics.JOINTS):
            raise RunOptionsError(f"start position {self.start_q!r} needs one angle per joint")
        for j, (q, (low, high)) in enumerate(zip(self.start_q, PUMA560_JOINT_RANGES,
                                                 strict=True), start=1):
            if not low <= q <= high:
                raise RunOptionsError(
                    f"start position of joint {j} is {q!r} rad, outside its range "
                    f"{low:.4f}..{high:.4f} rad"
                )
        if isinstance(self.watchdog_periods, bool) or not (
            isinstance(self.watchdog_periods, int) and self.watchdog_periods >= 1
        ):
            raise RunOptionsError(f"watchdog periods {self.watchdog_periods!r} must be >= 1")
        if self.homing:
            check_homing(self.law)


def describe_arm(
    options: ArmOptions, record_path: Path | None, namespace: str = ""
) -> list[NodeSpec]:
    """The nodes of the open arm, the recorder included when ``record_path`` is given, in
    ``namespace`` (``""``: the root; ``"arm2"``: every topic and service under ``/arm2``)."""
    check_namespace(namespace)
    sim = options.clock == "sim"
    roles = [*topics.ARM_ROLES, *(["recorder"] if record_path is not None else [])]
    start = [float(q) for q in options.start_q]
    specs = [
        NodeSpec("plant", "puma_sim", "puma_plant", "puma_sim.nodes.plant:PlantNode", {
            "roles": roles, "start_q": start, "h": H, "last_step": 0, "lockstep": sim,
            "rate": options.rate if sim else 0.0,
        }),
        NodeSpec("board", "puma_sim", "puma_board", "puma_sim.nodes.board:BoardNode", {
            "roles": roles, "start_q": start, "preset": not options.homing, "lockstep": sim,
            "watchdog_periods": options.watchdog_periods,
        }),
    ]
    for joint in topics.JOINTS:
        specs.append(NodeSpec(
            f"dsp{joint}", "puma_dsp", "puma_dsp", "puma_dsp.nodes.dsp:DspNode", {
                "roles": roles, "lockstep": sim, "joint": joint, "law": options.law, "h": H,
                "homing": options.homing, "wait_for_setpoints": False,
                "path_tolerance": options.path_tolerance,
                "sensor_timeout_periods": options.watchdog_periods,
            },
        ))
    specs.append(NodeSpec("upper", "puma_upper", "puma_upper", "puma_upper.nodes.upper:UpperNode", {
        "use_sim_time": sim, "roles": roles, "h": H, "release_brakes": True,
        "start_tolerance": options.start_tolerance, "abort_action": options.abort_action,
    }))
    if record_path is not None:
        specs.append(NodeSpec(
            "recorder", "puma_bringup", "puma_recorder",
            "puma_bringup.nodes.recorder:RecorderNode",
            {"use_sim_time": False, "lockstep": sim, "path": str(record_path), "roles": roles,
             "drain_quiet_s": RECORDER_QUIET_S},
        ))
    return [dataclasses.replace(spec, namespace=namespace) for spec in specs]


def check_namespace(namespace: str) -> str:
    """``namespace`` if it is a valid ROS namespace (``""``, ``arm2``, ``/lab/arm2``); else
    :class:`RunOptionsError` naming it."""
    if namespace and not _NAMESPACE.fullmatch(namespace):
        raise RunOptionsError(
            f"namespace {namespace!r} is not a ROS namespace: names of letters, digits and _ "
            "(not starting with a digit) joined by /"
        )
    return namespace


__all__ = ["ArmOptions", "H", "check_namespace", "describe_arm"]

"""What a run is: the options of ``puma run`` and the schedule they imply.

Without homing the measured move starts at t = 0 with the arm at the scenario's start, brakes
released at t = 0 and counters preset (the thesis's conditions). With homing the DSPs first
home (``budget_s``), approach the scenario's start (``approach_s``) and hold it for ``hold_s``;
the measured move starts after that, and the run is longer by the same amount.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from numbers import Real

from puma_bringup.inject import Injections
from puma_description.dynamics import NOMINAL, ModelVariant
from puma_dsp.build import check_homing
from puma_dsp.homing import HomingSettings
from puma_dsp.laws import law_names
from puma_msgs_py.codecs.messages import trajectory_to_cdr
from puma_msgs_py.codecs.stamps import seconds_to_ns, steps_between
from puma_msgs_py.errors import StampError
from puma_msgs_py.limits import CLOCK_HZ_RANGE, check_range
from puma_msgs_py.topics import CLOCK_HZ, JOINT_NAMES
from puma_runtime.realtime import is_priority
from puma_upper.trajectory import (
    SCENARIO_NAMES,
    Scenario,
    SetpointTable,
    is_scenario_path,
    resolve_scenario,
)

CLOCKS = ("sim", "wall")
WALL_LEAD_S = 1.0
"""Wall clock: s from the download to the move's start, so the DSPs have loaded it and the
board has released the brakes before it begins (a lockstep run starts at step 0 exactly)."""
SENSORS = ("hardware", "ideal")
ABORT_ACTIONS = ("hold", "brake")


class RunOptionsError(ValueError):
    """A run option with a bad value; the message names it and the valid choices."""


def _choice(what: str, value: str, valid: tuple[str, ...]) -> None:
    if value not in valid:
        raise RunOptionsError(f"unknown {what} {value!r}; valid: {', '.join(valid)}")


def _joint_gains(joint: int, gains: object) -> dict[str, float]:
    """One joint's gain overrides as a fresh dict of finite floats, or RunOptionsError."""
    if not isinstance(gains, Mapping):
        raise RunOptionsError(f"gains of joint {joint} must be a mapping, got {gains!r}")
    checked: dict[str, float] = {}
    for key, value in gains.items():
        if not isinstance(key, str):
            raise RunOptionsError(f"gain name {key!r} of joint {joint} is not a string")
        if isinstance(value, bool) or not isinstance(value, Real) or not math.isfinite(value):
            raise RunOptionsError(f"gain {key} of joint {joint} is {value!r}; not a finite number")
        checked[key] = float(value)
    return checked


@dataclass(frozen=True, slots=True)
class RunOptions:
    """The options of one run (``puma run``'s flags).

    ``scenario``: a built-in scenario's name, the path of a scenario file (loaded by
    :func:`plan_run`), or a :class:`~puma_upper.trajectory.Scenario` built in code (a graph
    run needs it written to a file first: :func:`~puma_upper.trajectory.write_scenario`).
    ``start_q``: the arm's true start (rad); ``None`` = the scenario's q0. ``power_on_words``:
    the counters' words at power-on (homing runs only). ``run_length``: s of the measured part
    (``None`` = the scenario's; longer holds the final position longer). ``gains``: ``()`` for
    the law's presets, or one mapping per joint (1-3) of gains overriding them key by key (the
    DSP nodes' ``gains.<key>`` parameters; checked when the law is built). ``plant_model``:
    scale factors of the *plant's* dynamics (the arm the laws control; the laws' own models
    keep the nominal parameters). ``injections``: the faults ``--inject`` asks for
    (:mod:`puma_bringup.inject`; none by default). ``path_tolerance_rad``: the DSPs' path
    tolerance (rad, 0 = unchecked); ``abort_action``: what a serious fault does to the arm,
    ``hold`` or ``brake`` (the upper node's parameter). ``watchdog_periods``: missed periods
    before the board's watchdog (and a wall-clock DSP's sensor timeout) act: the card's 3, or
    more on a host that is not real-time (a long wall-clock soak on a shared machine).
    ``clock_hz``: the rate of ``/clock`` in a lockstep run (Hz of simulated time, the step rate
    divided by a whole number; checked against the scenario's step by :func:`plan_run`).
    ``lockstep_priority``: the SCHED_FIFO priority of every thread of the loop's node processes
    (plant, board, DSPs) in a lockstep run, 1..99, or 0 (the default: ordinary scheduling),
    and one less for the recorder's; opt-in, since the loop then runs ahead of everything else
    on the host.
    """

    scenario: str | Scenario = "standard"
    law: str = "pid"
    clock: str = "sim"
    sensors: str = "hardware"
    homing: bool = False
    homing_settings: HomingSettings = field(default_factory=HomingSettings)
    hold_s: float = 1.0
    start_q: tuple[float, float, float] | None = None
    power_on_words: tuple[int, int, int] = (0, 0, 0)
    run_length: float | None = None
    gains: tuple[Mapping[str, float], ...] = ()
    plant_model: ModelVariant = NOMINAL
    injections: Injections = field(default_factory=Injections)
    path_tolerance_rad: float = 0.0
    abort_action: str = "hold"
    watchdog_periods: int = 3
    clock_hz: float = CLOCK_HZ
    lockstep_priority: int = 0

    def __post_init__(self) -> None:
        gains = tuple(self.gains)
        if len(gains) not in (0, len(JOINT_NAMES)):
            raise RunOptionsError(
                f"gains must be empty (presets) or one mapping per joint (3), got {len(gains)}"
            )
        object.__setattr__(
            self, "gains", tuple(_joint_gains(j, g) for j, g in enumerate(gains, start=1))
        )
        if not isinstance(self.plant_model, ModelVariant):
            raise RunOptionsError(f"plant model {self.plant_model!r} is not a ModelVariant")
        if isinstance(self.scenario, str) and not is_scenario_path(self.scenario):
            _choice("scenario", self.scenario, SCENARIO_NAMES)
        elif not isinstance(self.scenario, str | Scenario):
            raise RunOptionsError(f"scenario {self.scenario!r} is not a name, a path or a Scenario")
        _choice("law", self.law, law_names())
        _choice("clock", self.clock, CLOCKS)
        _choice("sensors", self.sensors, SENSORS)
        _choice("abort action", self.abort_action, ABORT_ACTIONS)
        if isinstance(self.watchdog_periods, bool) or not (
            isinstance(self.watchdog_periods, int) and self.watchdog_periods >= 1
        ):
            raise RunOptionsError(f"watchdog periods {self.watchdog_periods!r} must be >= 1")
        _check_lockstep_priority(self.lockstep_priority, self.clock)
        if not (math.isfinite(self.path_tolerance_rad) and self.path_tolerance_rad >= 0.0):
            raise RunOptionsError(
                f"path tolerance {self.path_tolerance_rad!r} rad must be >= 0 (0 = unchecked)"
            )
        if self.homing:
            check_homing(self.law)
        if self.sensors == "ideal" and self.homing:
            raise RunOptionsError("--sensors ideal has no encoders to home; use --no-homing")
        if not self.hold_s >= 0.0:
            raise RunOptionsError(f"hold time {self.hold_s!r} s must be >= 0")

    def joint_gains(self, joint: int) -> dict[str, float] | None:
        """The gain overrides of ``joint`` (1-3) as a fresh dict, or None for the presets."""
        return dict(self.gains[joint - 1]) if self.gains else None

    @property
    def move_start_s(self) -> float:
        """When the measured move starts (s from the run's start, or the download in wall time)."""
        lead = WALL_LEAD_S if self.clock == "wall" else 0.0
        if not self.homing:
            return lead
        s = self.homing_settings
        return lead + s.budget_s + s.approach_s + self.hold_s


def _check_lockstep_priority(priority: object, clock: str) -> None:
    if not is_priority(priority):
        raise RunOptionsError(
            f"lockstep priority {priority!r} is not a SCHED_FIFO priority 1..99 (0 = off)"
        )
    if priority and clock != "sim":
        raise RunOptionsError(
            f"lockstep priority {priority} is for lockstep runs (--clock sim); in wall time "
            "the DSPs' executor threads run at their thread_priority"
        )


@dataclass(frozen=True, slots=True)
class RunPlan:
    """The schedule of a run: the scenario, its setpoint table and the step grid."""

    options: RunOptions
    scenario: Scenario
    table: SetpointTable
    h_ns: int
    start_ns: int  #: the move's first setpoint (ns)
    last_step: int  #: index of the run's last sample; samples k = 0 … last_step

    @property
    def payload_ns(self) -> int | None:
        """When the scenario's payload is added (ns on the run's clock), or None."""
        payload = self.scenario.payload
        if payload is None:
            return None
        return self.start_ns + seconds_to_ns(payload.time)

    @property
    def start_step(self) -> int:
        """Index of the move's first sample."""
        return self.start_ns // self.h_ns

    @property
    def start_q(self) -> tuple[float, float, float]:
        """The arm's true start (rad)."""
        if self.options.start_q is not None:
            return self.options.start_q
        q0 = self.scenario.q0
        return float(q0[0]), float(q0[1]), float(q0[2])

    def setpoints_cdr(self) -> bytes:
        """The ``/upper/setpoints`` JointTrajectory of the move as CDR bytes (what the upper
        node sends)."""
        t = self.table
        return trajectory_to_cdr(self.start_ns, JOINT_NAMES, t.t, t.q, t.qd, t.qdd)


def plan_run(options: RunOptions) -> RunPlan:
    """Resolve ``options`` into a :class:`RunPlan` (a scenario file is read here)."""
    given = options.scenario
    chosen = given if isinstance(given, Scenario) else resolve_scenario(given)
    table = chosen.setpoints(run_length=options.run_length)
    h_ns = seconds_to_ns(chosen.h)
    start_ns = seconds_to_ns(options.move_start_s)
    if start_ns % h_ns:
        raise RunOptionsError(
            f"the move would start at {options.move_start_s!r} s, not on the {chosen.h!r} s grid"
        )
    check_range("the /clock rate", options.clock_hz, *CLOCK_HZ_RANGE, "Hz")
    try:
        steps_between(options.clock_hz, h_ns, "/clock rate")
    except StampError as error:  # a bad option: this module's error
        raise RunOptionsError(str(error)) from None
    last_step = start_ns // h_ns + len(table.t) - 1
    return RunPlan(options, chosen, table, h_ns, start_ns, last_step)


__all__ = ["CLOCKS", "SENSORS", "RunOptions", "RunOptionsError", "RunPlan", "plan_run"]

"""One test of one law (a *case*): its inputs, and running it offline or through the graph.

The tests of a law (thesis ch. 7 and the team's scenario file): ``standard`` (the standard
move: peak |e| per joint, the transient grade, and the error trace ``payload`` is compared
with); ``setpoint`` (the 0.5 rad step: static |e| at the end); ``payload`` (the standard move
with 2.5 kg added at t = 3 s: its error trace); ``mismatch`` (the law's internal model's
gravity × 0.5; laws with an internal model only); ``robustness`` (the gain sweep of
:mod:`puma_tools.evaluation.robustness`: all its arms in one batch of the plant offline, or one
graph run per arm stopping at the first failing factor); ``cost`` (the law's median ``step``
time, µs, timed offline on the standard move whatever the sensors or the mode).

A case's result is a JSON-able dict (:func:`run_case`); a case that raises gives
``{"error": sentence}``: a law that cannot be built or that raises is reported, not fatal.
"""

from __future__ import annotations

import functools
import math
import statistics
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from puma_analysis.metrics import tracking_metrics
from puma_bringup.offline import (
    PlantFactory,
    RunRecord,
    build_controllers,
    run_offline,
    run_offline_batch,
)
from puma_bringup.options import SENSORS, RunOptions, plan_run
from puma_description.dynamics import NOMINAL, ModelVariant
from puma_dsp.laws import law_info, make_law
from puma_msgs_py.faults import Fault, FaultKind
from puma_sim.plant import Plant
from puma_tools.evaluation.arms import SampledArm, SampledPlant
from puma_tools.evaluation.robustness import (
    DEFAULT_FACTORS,
    HELD_KINDS,
    PARAMETER_FACTORS,
    UNSTABLE_FAULTS,
    ArmFigures,
    arm_verdict,
    buildable,
    robustness_factor,
    scaled_gains,
    sweep_parameters,
    swept_parameters,
)

FloatArray = npt.NDArray[np.float64]

TESTS = ("standard", "setpoint", "payload", "mismatch", "robustness", "cost")
"""Every test a law can have, in the order they are reported."""

PLANT_MODELS: dict[str, ModelVariant] = {
    "nominal": NOMINAL,
    "heavy": ModelVariant(inertia=1.25, friction=1.5),
    "light": ModelVariant(inertia=0.8, friction=0.5),
}
"""The arms ``--model`` can put under the laws (which keep their nominal designs): the shipped
model, one with the link inertias × 1.25 and friction × 1.5, and one with × 0.8 and × 0.5.
``identified`` (:data:`IDENTIFIED`) is the time-varying second-order arm that ``puma identify``
estimates (§8.5's comparison)."""

IDENTIFIED = "identified"
MODELS = (*PLANT_MODELS, IDENTIFIED)
"""Every ``--model``."""


@functools.cache
def _identified_plant() -> PlantFactory:
    """The identified arm's factory: the §8.4 large-motion experiment on the card's words, once
    per process."""
    from puma_tools.identify.model import identified_model, plant_factory  # noqa: PLC0415

    return plant_factory(identified_model())


def _plant(case: Case) -> PlantFactory:
    if case.arm is not None:
        return functools.partial(SampledPlant, case.arm)
    return _identified_plant() if case.settings.model == IDENTIFIED else Plant

TRACE_TESTS = ("standard", "payload")
"""The tests whose result keeps the whole error trace (the payload's added error, figures)."""

_COST_REPEATS = 3


class CaseError(ValueError):
    """A campaign setting that cannot be run; the message names it and the valid choices."""


@dataclass(frozen=True)
class Settings:
    """What every case of one campaign shares: sensors, mode, the plant and the sweep
    (``per_parameter``: also each swept parameter alone, offline only)."""

    sensors: str = "ideal"
    graph: bool = False
    model: str = "nominal"
    factors: tuple[float, ...] = DEFAULT_FACTORS
    per_parameter: bool = False

    def __post_init__(self) -> None:
        if self.sensors not in SENSORS:
            raise CaseError(f"unknown sensors {self.sensors!r}; valid: {', '.join(SENSORS)}")
        if self.model not in MODELS:
            raise CaseError(f"unknown model {self.model!r}; valid: {', '.join(MODELS)}")
        if self.graph and self.model == IDENTIFIED:
            raise CaseError("--model identified is an offline arm; the graph runs the plant node")
        if self.graph and self.sensors == "ideal":
            raise CaseError(
                "--sensors ideal is the thesis's simulation, offline only; the graph speaks "
                "hardware words (use --sensors hardware with --graph)"
            )
        if self.graph and self.per_parameter:
            raise CaseError("--per-parameter sweeps offline only (a graph sweep is one run per "
                            "arm, stopping at the first failure)")
        factors = tuple(float(f) for f in self.factors)
        if any(not (math.isfinite(f) and f > 1.0) for f in factors):
            raise CaseError(f"sweep factors must be finite and > 1, got {self.factors!r}")
        object.__setattr__(self, "factors", tuple(sorted(set(factors))))

    @property
    def mode(self) -> str:
        """``"graph"`` or ``"offline"``."""
        return "graph" if self.graph else "offline"

    def as_dict(self) -> dict[str, Any]:
        """The JSON form."""
        return {"sensors": self.sensors, "mode": self.mode, "model": self.model,
                "factors": list(self.factors), "per_parameter": self.per_parameter}


@dataclass(frozen=True)
class Case:
    """One test of one law under the campaign's settings, on the nominal plant or ``arm``."""

    law: str
    test: str
    settings: Settings
    arm: SampledArm | None = None

    def __post_init__(self) -> None:
        if self.test not in TESTS:
            raise CaseError(f"unknown test {self.test!r}; valid: {', '.join(TESTS)}")
        if self.arm is not None and (self.settings.graph or self.settings.model != "nominal"
                                     or self.test == "cost"):
            raise CaseError("a sampled arm is an offline plant around the nominal model, "
                            f"with no cost test; got {self.settings.as_dict()}, {self.test!r}")

    @property
    def name(self) -> str:
        """``law/test`` (``law/test@armI`` on a sampled arm), for progress and messages."""
        suffix = "" if self.arm is None else f"@{self.arm.name}"
        return f"{self.law}/{self.test}{suffix}"

    def inputs(self) -> dict[str, Any]:
        """Everything the result depends on besides the code (the cache key's inputs)."""
        if self.test == "cost":
            return {"law": self.law, "test": self.test}
        inputs: dict[str, Any] = {"law": self.law, "test": self.test,
                                  "sensors": self.settings.sensors, "mode": self.settings.mode,
                                  "model": self.settings.model}
        if self.test == "robustness":
            inputs["factors"] = list(self.settings.factors)
            if self.settings.per_parameter:
                inputs["per_parameter"] = list(PARAMETER_FACTORS)
        if self.arm is not None:
            inputs["arm"] = self.arm.inputs()
        return inputs


def cases_of(law: str, settings: Settings) -> list[Case]:
    """The cases of ``law``: every test, ``mismatch`` only for a law with an internal model."""
    tests = [t for t in TESTS if t != "mismatch" or law_info(law).internal_model]
    return [Case(law, test, settings) for test in tests]


# -- running ---------------------------------------------------------------------------------

_fresh_domain = False  # a pool worker claims a DDS domain of its own (see worker_init)
_isolated = False


def worker_init() -> None:
    """Initializer of a pool worker: its graph runs take a DDS domain of their own."""
    global _fresh_domain  # noqa: PLW0603 - one flag per worker process
    _fresh_domain = True


def _isolate() -> None:
    global _isolated  # noqa: PLW0603 - once per process, before rclpy loads
    if not _isolated:
        from puma_runtime.isolation import isolate  # noqa: PLC0415 - graph runs only

        isolate(keep_domain=not _fresh_domain)
        _isolated = True


def _options(case: Case, scenario: str, gains: tuple[dict[str, float], ...] = ()) -> RunOptions:
    s = case.settings
    return RunOptions(scenario=scenario, law=case.law, sensors=s.sensors,
                      plant_model=PLANT_MODELS.get(s.model, NOMINAL), gains=gains)


@dataclass
class _Run:
    """One run's error over the measured move (K, 3) rad, its faults and its timing.

    ``faults``: the loop's (a non-finite law output held, a board fault, a graph run that did
    not finish); ``lost``: the warnings that the loop lost control (a command on its rail for
    ``saturation_s``, a joint on its hard stop; offline runs); ``law_faults``: a supervised
    law's own reports of a degraded condition (its output stayed finite and bounded), which the
    sweep's verdict leaves to the errors.
    """

    error: FloatArray
    faults: list[str]
    lost: list[str]
    law_faults: list[str]
    h: float
    wall_s: float
    plant_s: float


def _from_record(record: RunRecord) -> _Run:
    k0 = record.plan.start_step
    error = np.asarray(record.plan.table.q - record.q[k0:], dtype=np.float64)
    loop_faults = [_sentence(f) for f in record.serious_faults]
    law_faults = [_sentence(f) for f in record.faults if f.kind is FaultKind.ADAPTATION]
    lost = [_sentence(f) for f in record.faults if f.kind in UNSTABLE_FAULTS]
    return _Run(error, loop_faults, lost, law_faults, record.plan.scenario.h,
                record.wall_s, record.plant_s)


def _sentence(fault: Fault) -> str:
    return f"{fault.node} {fault.kind} at {fault.t_ns / 1e9:.3f} s: {fault.detail}"


def _graph_run(options: RunOptions) -> _Run:
    _isolate()
    from puma_analysis.recording import read_run  # noqa: PLC0415
    from puma_bringup.graph import describe_graph  # noqa: PLC0415 - imports rclpy
    from puma_bringup.launcher import Outcome, run_composed  # noqa: PLC0415

    plan = plan_run(options)
    started = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="puma-evaluate-") as tmp:
        path = Path(tmp) / "case.mcap"
        timeout = 60.0 + 10.0 * plan.last_step * plan.scenario.h
        result = run_composed(describe_graph(plan, path), timeout, sim=True)
        faults = [] if result.outcome is Outcome.OK else [result.reason]
        reference, measured = read_run(path).move_samples()
    if len(measured) != len(plan.table.t):
        faults.append(f"the graph recorded {len(measured)} of {len(plan.table.t)} move samples")
        padded = np.full((len(plan.table.t), 3), np.nan)
        padded[: len(measured)] = reference[: len(padded)] - measured[: len(padded)]
        error = padded
    else:
        error = reference - measured
    return _Run(error, faults, [], [], plan.scenario.h, time.perf_counter() - started,
                math.nan)


def _run(case: Case, scenario: str) -> _Run:
    options = _options(case, scenario)
    if case.settings.graph:
        return _graph_run(options)
    return _from_record(run_offline(options, plant_factory=_plant(case)))


def _tracking(case: Case) -> dict[str, Any]:
    run = _run(case, case.test)
    metrics = tracking_metrics(np.zeros_like(run.error), -run.error, run.h)
    result: dict[str, Any] = {
        "peak_error_rad": [m.peak_error_rad for m in metrics],
        "static_error_rad": [m.static_error_rad for m in metrics],
        "rms_error_rad": [m.rms_error_rad for m in metrics],
        "total_error_rad_s": [m.total_error_rad_s for m in metrics],
        "faults": run.faults, "law_faults": run.law_faults, "h": run.h,
        "wall_s": run.wall_s, "plant_s": None if math.isnan(run.plant_s) else run.plant_s,
    }
    if case.test in TRACE_TESTS:
        result["error_trace_rad"] = run.error.tolist()
    return result


@dataclass(frozen=True)
class _Arm:
    """One arm of the sweep: its sweep factor s, the factor applied (s or 1/s), the gains, and
    the one parameter it varies (None: all of them)."""

    base: float
    factor: float
    gains: tuple[dict[str, float], ...]
    parameter: str | None = None


def _pairs(factors: tuple[float, ...]) -> list[tuple[float, float]]:
    return [pair for s in factors for pair in ((s, s), (s, 1.0 / s))]


def _sweep_arms(case: Case) -> list[_Arm]:
    """The nominal arm, then × s and ÷ s for every factor s, ascending; then, if the settings
    ask, every swept parameter alone at :data:`PARAMETER_FACTORS`."""
    def arm(base: float, factor: float, only: str | None = None) -> _Arm:
        gains = tuple(scaled_gains(case.law, j, factor, only) for j in (1, 2, 3))
        return _Arm(base, factor, gains, only)

    arms = [arm(1.0, 1.0)] + [arm(base, f) for base, f in _pairs(case.settings.factors)]
    if case.settings.per_parameter:
        arms += [arm(base, f, name) for name in swept_parameters(case.law)
                 for base, f in _pairs(PARAMETER_FACTORS)]
    return arms


def _batch(case: Case, arms: list[_Arm]) -> list[_Run | str]:
    """Run the buildable arms in one batch (one by one if the batch raises); a str: why not."""
    results: list[_Run | str] = [buildable(case.law, arm.gains) for arm in arms]
    runnable = [i for i, r in enumerate(results) if r == ""]
    options = [_options(case, "standard", arms[i].gains) for i in runnable]
    try:
        with np.errstate(all="ignore"):
            records = run_offline_batch(options, plant_factory=_plant(case))
        for i, record in zip(runnable, records, strict=True):
            results[i] = _from_record(record)
    except (ArithmeticError, ValueError):  # one arm's law raised: run them apart
        for i, arm_options in zip(runnable, options, strict=True):
            try:
                with np.errstate(all="ignore"):
                    results[i] = _from_record(
                        run_offline(arm_options, plant_factory=_plant(case))
                    )
            except (ArithmeticError, ValueError) as error:
                results[i] = f"raised {type(error).__name__}: {error}"
    return results


def _graph_sweep(case: Case, arms: list[_Arm]) -> list[_Run | str]:
    """One graph run per arm, nominal first, factors ascending; stop at the first failure."""
    results: list[_Run | str] = []
    for index, arm in enumerate(arms):
        reason = buildable(case.law, arm.gains)
        run: _Run | str = reason or _graph_run(_options(case, "standard", arm.gains))
        results.append(run)
        if isinstance(run, str):
            break
        if index > 0 and arm_verdict(ArmFigures.of(run.error, run.h), run.faults, run.lost):
            break
    return results + ["not run: a smaller factor failed"] * (len(arms) - len(results))


def _robustness(case: Case) -> dict[str, Any]:
    parameters = sweep_parameters(case.law)
    if all(kind in HELD_KINDS for kind in parameters.values()):
        return {"factor": None, "parameters": parameters, "arms": [], "wall_s": 0.0,
                "plant_s": 0.0, "note": "no tuning parameter to vary"}
    arms = _sweep_arms(case)
    started = time.perf_counter()
    runs = _graph_sweep(case, arms) if case.settings.graph else _batch(case, arms)
    wall_s = time.perf_counter() - started
    nominal_run = runs[0]
    if isinstance(nominal_run, str):
        raise CaseError(f"the nominal arm of the sweep failed: {nominal_run}")
    nominal = ArmFigures.of(nominal_run.error, nominal_run.h)
    verdicts: list[dict[str, Any]] = []
    passed: dict[str | None, dict[float, bool]] = {}  # parameter (None: all) → factor → ok
    for arm, run in zip(arms[1:], runs[1:], strict=True):
        if isinstance(run, str):
            reason, peaks = run, None
        else:
            figures = ArmFigures.of(run.error, run.h)
            reason = arm_verdict(figures, run.faults, run.lost)
            peaks = [p if math.isfinite(p) else None for p in figures.peak]
        verdicts.append({"factor": arm.factor, "parameter": arm.parameter, "ok": not reason,
                         "reason": reason, "peak_error_rad": peaks})
        mine = passed.setdefault(arm.parameter, {})
        mine[arm.base] = mine.get(arm.base, True) and not reason
    plant_s = [r.plant_s for r in runs if not isinstance(r, str)]
    return {
        "factor": robustness_factor(case.settings.factors, passed.get(None, {})),
        "per_parameter": {name: robustness_factor(PARAMETER_FACTORS, ok)
                          for name, ok in passed.items() if name is not None} or None,
        "parameters": parameters,
        "arms": verdicts,
        "nominal_peak_error_rad": list(nominal.peak),
        "wall_s": wall_s,
        "plant_s": None if case.settings.graph else math.fsum(plant_s),
    }


def _cost(case: Case) -> dict[str, Any]:
    """The median ``step`` time (µs) over the standard move's samples, 3 joints × 3 passes."""
    record = run_offline(RunOptions(scenario="standard", law=case.law, sensors="ideal"))
    plan = record.plan
    controllers = build_controllers(plan)
    steps = range(plan.last_step + 1)
    timer = time.perf_counter_ns
    samples: list[int] = []
    overhead: list[int] = []
    for joint, controller in enumerate(controllers, start=1):
        table = controller.table
        assert table is not None  # build_controllers gives every DSP the move
        references = [table.at(k * plan.h_ns) for k in steps]
        measured = record.q[:, joint - 1].tolist()
        law = make_law(case.law, joint, plan.scenario.h)
        for _ in range(_COST_REPEATS):
            law.reset()
            for k in steps:
                before = timer()
                law.step(measured[k], references[k])
                samples.append(timer() - before)
                before = timer()
                overhead.append(timer() - before)
    step_ns = statistics.median(samples) - statistics.median(overhead)
    return {"step_us": max(step_ns, 0.0) / 1e3, "calls": len(samples),
            "timer_overhead_us": statistics.median(overhead) / 1e3}


def run_case(case: Case) -> dict[str, Any]:
    """Run ``case``; its JSON-able result, or ``{"error": sentence}`` if it raised.

    Any exception of a case is caught here, at the campaign's boundary, so that one broken
    law (or one graph run that timed out) is reported instead of ending the campaign.
    """
    started = time.perf_counter()
    try:
        if case.test == "cost":
            result = _cost(case)
        elif case.test == "robustness":
            result = _robustness(case)
        else:
            result = _tracking(case)
    except Exception as error:  # reported, see the docstring
        return {"error": f"{case.name}: {type(error).__name__}: {error}",
                "case_s": time.perf_counter() - started}
    result["case_s"] = time.perf_counter() - started
    return result


__all__ = [
    "IDENTIFIED", "MODELS", "PLANT_MODELS", "TESTS", "Case", "CaseError", "Settings", "cases_of",
    "run_case", "worker_init",
]

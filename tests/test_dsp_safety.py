"""A DSP's safety checks (puma_dsp.safety) and what the controller does with them."""

from __future__ import annotations

import math
import re

import pytest

from puma_description.board import load_board_spec
from puma_description.parameters import load_parameters
from puma_dsp.build import joint_range
from puma_dsp.controller import JointController
from puma_dsp.injection import NanFrom, inject_nan
from puma_dsp.laws import ControlLaw, Reference, Supervised, make_law
from puma_dsp.laws.adaptive_pd import AdaptivePdLaw
from puma_dsp.safety import SafetyError, SafetySettings, Supervisor
from puma_dsp.setpoints import JointTable
from puma_msgs_py.faults import FaultKind

SPEC = load_board_spec()
PARAMS = load_parameters()
H_NS = 5_000_000
RAIL = 40.0  # V, the amplifier's limit


def controller(tolerance: float, law: str = "pd") -> JointController:
    """Joint 1 with preset counters, ideal-sensor stepping and the given path tolerance."""
    return JointController(
        make_law(law, 1), SPEC.joints[0], SPEC.dac, SPEC.adc, joint_range(PARAMS, 1),
        safety=SafetySettings(path_tolerance_rad=tolerance),
    )


def ramp(start_ns: int = 0, samples: int = 200, slope: float = 1.0) -> JointTable:
    """A move q*(k) = slope·k·h rad (1 rad/s by default), from ``start_ns``."""
    q = tuple(slope * k * 0.005 for k in range(samples))
    return JointTable(start_ns, H_NS, q, (slope,) * samples, (0.0,) * samples)


# --- settings ------------------------------------------------------------------------------


@pytest.mark.parametrize("tolerance", [-0.1, math.nan, math.inf])
def test_a_bad_path_tolerance_is_refused_naming_it(tolerance: float) -> None:
    with pytest.raises(SafetyError, match=re.escape(f"path tolerance {tolerance!r} rad")):
        SafetySettings(path_tolerance_rad=tolerance)


@pytest.mark.parametrize("seconds", [0.0, -1.0, math.nan])
def test_a_bad_saturation_time_is_refused_naming_it(seconds: float) -> None:
    with pytest.raises(SafetyError, match=re.escape(f"saturation time {seconds!r} s")):
        SafetySettings(saturation_s=seconds)


# --- the supervisor ------------------------------------------------------------------------


def test_saturation_is_reported_once_when_it_has_lasted_its_time() -> None:
    # 0.02 s at h = 5 ms is 4 samples on the rail: the 4th reports, the 5th does not.
    supervisor = Supervisor(SafetySettings(saturation_s=0.02), H_NS, RAIL)
    events = [supervisor.saturation(k * H_NS, -RAIL) for k in range(6)]
    assert [e is not None for e in events] == [False, False, False, True, False, False]
    event = events[3]
    assert event is not None
    assert event.kind is FaultKind.SATURATION
    assert event.detail == "command on the -40 V rail for 0.02 s (t = 0.015 s)"


def test_leaving_the_rail_starts_a_new_saturation_episode() -> None:
    supervisor = Supervisor(SafetySettings(saturation_s=0.01), H_NS, RAIL)  # 2 samples
    volts = [RAIL, RAIL, 0.0, RAIL, RAIL]
    events = [supervisor.saturation(k * H_NS, v) for k, v in enumerate(volts)]
    assert [e is not None for e in events] == [False, True, False, False, True]


def test_a_run_of_non_finite_outputs_is_one_event() -> None:
    supervisor = Supervisor(SafetySettings(), H_NS, RAIL)
    first = supervisor.non_finite(0, "law gave nan")
    assert first is not None and first.kind is FaultKind.LAW
    assert supervisor.non_finite(H_NS, "law gave nan") is None
    supervisor.finite()
    assert supervisor.non_finite(2 * H_NS, "law gave nan") is not None


def test_an_error_inside_the_tolerance_or_with_the_check_off_is_no_event() -> None:
    assert Supervisor(SafetySettings(0.1), H_NS, RAIL).tolerance(0, 0.1) is None  # at the edge
    assert Supervisor(SafetySettings(0.0), H_NS, RAIL).tolerance(0, 5.0) is None  # off


def test_a_non_finite_error_leaves_the_tolerance() -> None:
    # NaN compares false with everything; "not |e| <= tol" makes it a violation, not a pass.
    event = Supervisor(SafetySettings(0.1), H_NS, RAIL).tolerance(0, math.nan)
    assert event is not None and event.kind is FaultKind.TOLERANCE


# --- the controller ------------------------------------------------------------------------


def test_leaving_the_path_tolerance_aborts_the_move_and_holds_the_angle() -> None:
    c = controller(tolerance=0.05)
    c.set_table(ramp())
    # The arm stays at 0 while q* rises 5 mrad per sample: |e| = 0.055 > 0.05 at k = 11.
    for k in range(11):
        c.step_ideal(k * H_NS, 0.0)
        assert c.drain() == []
    c.step_ideal(11 * H_NS, 0.0)
    (event,) = c.drain()
    assert (event.t_ns, event.kind) == (11 * H_NS, FaultKind.TOLERANCE)
    assert "error +0.055 rad outside the path tolerance 0.05 rad" in event.detail
    assert c.holding
    assert c.reference.q == 0.0  # the angle it was at, not the ramp's 0.055
    c.step_ideal(50 * H_NS, 0.01)
    assert c.reference.q == 0.0  # still holding where it aborted
    assert c.drain() == []  # a hold is no move: no further tolerance events


def test_the_next_download_ends_the_hold() -> None:
    c = controller(tolerance=0.05)
    c.set_table(ramp())
    c.step_ideal(0, 0.0)
    c.hold()
    c.step_ideal(H_NS, 0.0)
    assert c.holding and c.reference.q == 0.0
    c.set_table(ramp(start_ns=2 * H_NS, slope=0.0))
    c.step_ideal(2 * H_NS, 0.0)
    assert not c.holding


def test_a_stop_holds_the_last_angle() -> None:
    c = controller(tolerance=0.0)
    c.set_table(ramp())
    c.step_ideal(0, 0.0)
    c.step_ideal(H_NS, 0.004)
    c.hold()
    c.step_ideal(2 * H_NS, 0.004)
    assert c.reference.q == 0.004


def test_tolerance_is_checked_only_while_the_move_executes() -> None:
    # Before the table's start the DSP holds its first point; no check there (the arm is
    # far from it here: 1 rad), so no event.
    c = controller(tolerance=0.05)
    c.set_table(JointTable(10 * H_NS, H_NS, (1.0, 1.0), (0.0, 0.0), (0.0, 0.0)))
    c.step_ideal(0, 0.0)
    assert c.drain() == []


def test_an_injected_nan_is_one_law_fault_and_holds_the_last_word() -> None:
    # nan:law1@T: from T the law's output is NaN; the controller holds its last DAC word and
    # reports one LAW event for the run of NaNs.
    c = controller(tolerance=0.0)
    c.set_table(ramp())
    inject_nan(c, 2 * H_NS)
    assert c.step_ideal(0, 0.0) == 0.0  # PD on e = 0: 0 V
    c.step_ideal(H_NS, 0.0)
    assert c.drain() == []
    assert c.step_ideal(2 * H_NS, 0.0) == 0.0  # ideal sensors: NaN becomes 0 V
    c.step_ideal(3 * H_NS, 0.0)
    (event,) = c.drain()
    assert (event.t_ns, event.kind) == (2 * H_NS, FaultKind.LAW)
    assert c.faults == 2


def test_the_injected_nan_wraps_the_law_and_leaves_its_state_and_name() -> None:
    # NanFrom steps the real law every sample, so after the fault its state is the unwrapped
    # law's; only the returned volts are NaN, from the controller's time T on.
    c = controller(tolerance=0.0)
    plain = make_law("pd", 1)
    inject_nan(c, 2 * H_NS)
    wrapped = c.law
    assert isinstance(wrapped, NanFrom) and isinstance(wrapped, ControlLaw)
    assert (wrapped.name, wrapped.h, wrapped.fault, wrapped.estimator) == ("pd", 0.005, "", None)
    c.set_table(ramp())
    volts = [c.control(k * H_NS, 0.0, True) for k in range(4)]
    expected = [plain.step(0.0, ramp().at(k * H_NS)) for k in range(4)]
    assert volts[:2] == expected[:2]
    assert all(math.isnan(v) for v in volts[2:])
    # PD on the ramp's e(k) = 5·k mrad: the next finite step shows the law kept stepping.
    assert wrapped.law.step(0.0, Reference(0.02)) == plain.step(0.0, Reference(0.02))


def test_the_injected_nan_shows_an_adaptive_laws_fault_and_estimator() -> None:
    law = make_law("adaptive_pd", 1)
    assert isinstance(law, AdaptivePdLaw)
    wrapped = NanFrom(law, 0, lambda: 0)
    assert isinstance(wrapped, Supervised)
    assert wrapped.estimator is law.estimator
    assert math.isnan(wrapped.step(0.0, Reference(0.0)))
    assert wrapped.fault == law.fault


class FallingBackLaw:
    """A law whose fault sentence changes every sample from the 3rd on (a fallback count)."""

    name = "falling_back"
    h = 0.005

    def __init__(self) -> None:
        self.k = 0

    @property
    def fault(self) -> str:
        return f"kept the last good gains ({self.k - 2} fallbacks)" if self.k > 2 else ""

    def reset(self) -> None:
        self.k = 0

    def step(self, measurement: float, reference: Reference) -> float:
        self.k += 1
        return 0.0


def test_an_adaptive_laws_fallback_episode_is_one_event_however_often_it_falls_back() -> None:
    c = JointController(FallingBackLaw(), SPEC.joints[0], SPEC.dac, SPEC.adc,
                        joint_range(PARAMS, 1))
    for k in range(10):
        c.step_ideal(k * H_NS, 0.0)
    (event,) = c.drain()
    assert (event.t_ns, event.kind) == (2 * H_NS, FaultKind.ADAPTATION)  # 3rd sample
    assert event.detail == "kept the last good gains (1 fallbacks)"

"""Faults as one contract record (puma_msgs_py.faults) and hard-stop arrivals (puma_sim)."""

from __future__ import annotations

import pytest

from puma_msgs_py.codecs.diagnostics import ERROR, OK, WARN, Status
from puma_msgs_py.faults import Fault, FaultKind, fault_from_status, fault_status
from puma_sim.stops import StopArrivals


@pytest.mark.parametrize(
    ("kind", "level"),
    [(FaultKind.TOLERANCE, ERROR), (FaultKind.WATCHDOG, ERROR), (FaultKind.SATURATION, WARN),
     (FaultKind.LIMIT, WARN), (FaultKind.ADAPTATION, WARN)],
)
def test_a_fault_round_trips_through_its_diagnostic_status(kind: FaultKind, level: int) -> None:
    fault = Fault(2_500_000_000, kind, "one sentence", "dsp2")
    status = fault_status(fault, "joint2")
    assert (status.name, status.level, status.message, status.hardware_id) == (
        "dsp2", level, "one sentence", "joint2"
    )
    assert fault_from_status(status) == fault


def test_a_periodic_report_is_no_fault() -> None:
    assert fault_from_status(Status("dsp1", ERROR, "no index pulse", {"ticks": "3"})) is None


def test_an_unknown_kind_or_a_bad_time_does_not_break_the_reader() -> None:
    unknown = Status("x", ERROR, "?", {"fault": "gremlins", "fault_t": "1.0"})
    assert fault_from_status(unknown) is None
    bad_time = Status("x", ERROR, "detail", {"fault": "law", "fault_t": "soon"})
    assert fault_from_status(bad_time) == Fault(0, FaultKind.LAW, "detail", "x")


def test_the_json_form_states_time_in_seconds() -> None:
    assert Fault(1_500_000_000, FaultKind.KILLED, "dsp2 killed", "launcher").as_dict() == {
        "time": 1.5, "node": "launcher", "kind": "killed", "detail": "dsp2 killed",
    }


def test_a_joint_arriving_at_its_stop_is_one_fault_until_it_leaves() -> None:
    stops = StopArrivals()
    assert stops.update([False, False, False], 5, 1) == []
    (arrival,) = stops.update([False, True, False], 10, 2)
    assert arrival == Fault(10, FaultKind.LIMIT, "joint 2 hit its hard stop at step 2")
    assert stops.update([False, True, False], 15, 3) == []  # still there: no new event
    assert stops.update([False, False, False], 20, 4) == []
    assert len(stops.update([False, True, True], 25, 5)) == 2  # back again, and joint 3


def test_ok_level_is_never_a_fault_level() -> None:
    assert all(fault_status(Fault(0, kind, "")).level != OK for kind in FaultKind)

"""A DSP's share of a downloaded move (puma_dsp.setpoints): arrival checks and sampling."""

from __future__ import annotations

import re
import sys

import numpy as np
import numpy.typing as npt
import pytest

from puma_description.parameters import load_parameters
from puma_dsp.build import joint_range
from puma_dsp.laws import Reference
from puma_dsp.setpoints import JointTable, SetpointError, joint_table
from puma_msgs_py.codecs.messages import (
    TrajectoryArrays,
    trajectory_from_msg,
    trajectory_to_msg,
)
from puma_msgs_py.topics import JOINT_NAMES

PARAMS = load_parameters()
H_NS = 5_000_000
RANGE_2 = joint_range(PARAMS, 2)  # −3.9269908169872414 .. 0.7853981633974483 rad

# Four points on the 5 ms grid for joints 1-3 (rad, rad/s, rad/s²); columns differ.
T_NS = np.array([0, 5, 10, 15], dtype=np.int64) * 1_000_000
Q = np.array([[0.0, -1.0, 1.0], [0.1, -1.1, 1.2], [0.2, -1.2, 1.4], [0.3, -1.3, 1.6]])
QD = 10.0 * Q
QDD = 100.0 * Q


def arrays(
    t_ns: npt.NDArray[np.int64] = T_NS,
    q: npt.NDArray[np.float64] = Q,
    qd: npt.NDArray[np.float64] | None = QD,
    qdd: npt.NDArray[np.float64] | None = QDD,
    names: tuple[str, ...] = JOINT_NAMES,
) -> TrajectoryArrays:
    """A decoded /upper/setpoints message starting at 2 s."""
    return TrajectoryArrays(2_000_000_000, names, t_ns, q, qd, qdd)


# --- refusals --------------------------------------------------------------------------------


def test_a_table_without_the_joint_is_refused_naming_it_and_the_joints_present() -> None:
    message = "Incoming setpoints have no joint joint2 (joints: joint1, joint3)"
    with pytest.raises(SetpointError, match=re.escape(message)):
        joint_table(arrays(q=Q[:, [0, 2]], qd=None, qdd=None, names=("joint1", "joint3")),
                    "joint2", H_NS, RANGE_2)


@pytest.mark.parametrize(
    ("t_ms", "k", "at"),
    [
        ((0, 5, 11, 15), 2, "0.011"),  # point 2 at 11 ms, not 2·5 = 10 ms
        ((1, 6, 11, 16), 0, "0.001"),  # the grid starts at 0
        ((0, 10, 20, 30), 1, "0.01"),  # every h, not every 2h
    ],
)
def test_a_setpoint_off_the_dsps_grid_is_refused_naming_it(
    t_ms: tuple[int, ...], k: int, at: str
) -> None:
    message = (
        f"Setpoint {k} of joint2 is at {at} s; this DSP needs one setpoint every "
        "h = 0.005 s from 0"
    )
    t_ns = np.array(t_ms, dtype=np.int64) * 1_000_000
    with pytest.raises(SetpointError, match=re.escape(message)):
        joint_table(arrays(t_ns=t_ns), "joint2", H_NS, RANGE_2)


@pytest.mark.parametrize("value", [0.7853981633974484, 1.0, -3.9269908169872423, -10.0])
def test_a_position_outside_the_joint_range_is_refused_naming_it(value: float) -> None:
    # Joint 2's range is −225°..45° = −3.9269908169872414..0.7853981633974483 rad; the
    # values are just (one ulp or more) outside it, placed at point 1.
    q = Q.copy()
    q[1, 1] = value
    message = (
        f"Setpoint 1 of joint2 is {value!r} rad, outside the joint range "
        "-3.9269908169872414..0.7853981633974483 rad"
    )
    with pytest.raises(SetpointError, match=re.escape(message)):
        joint_table(arrays(q=q), "joint2", H_NS, RANGE_2)


def test_setpoint_error_is_a_value_error() -> None:
    assert issubclass(SetpointError, ValueError)


# --- accepted tables -------------------------------------------------------------------------


@pytest.mark.parametrize("column", [0, 1, 2])
def test_an_accepted_table_holds_its_joints_column(column: int) -> None:
    name = JOINT_NAMES[column]
    table = joint_table(arrays(), name, H_NS, joint_range(PARAMS, column + 1))
    assert table == JointTable(
        2_000_000_000,
        H_NS,
        tuple(Q[:, column].tolist()),
        tuple(QD[:, column].tolist()),
        tuple(QDD[:, column].tolist()),
        tuple(Q.reshape(-1).tolist()),  # the arm's rows, flat
    )
    assert table.end_ns == 2_015_000_000  # 2 s + 3·5 ms


ROWS = tuple(tuple(row) for row in Q.tolist())


@pytest.mark.parametrize(
    ("now_ns", "ahead"),
    [
        (2_000_000_000, ROWS),  # k = 0: rows 0-3, the whole table
        (2_005_000_000, ROWS[1:] + ROWS[3:]),  # k = 1: rows 1-3, then the last held
        (2_015_000_000, ROWS[3:] * 4),  # the last sample: the hold
        (1_000_000_000, ROWS[:1] * 4),  # long before the move: the first row held
        (1_990_000_000, ROWS[:1] * 3 + ROWS[1:2]),  # k = −2: rows −2, −1, 0 held, then row 1
        (3_000_000_000, ROWS[3:] * 4),  # after the move: the last row held
    ],
)
def test_every_reference_carries_the_arms_next_four_rows(
    now_ns: int, ahead: tuple[tuple[float, float, float], ...]
) -> None:
    table = joint_table(arrays(), "joint2", H_NS, RANGE_2)
    assert table.at(now_ns).ahead == ahead


def test_a_table_missing_a_primary_joint_gives_no_rows_ahead() -> None:
    table = joint_table(arrays(q=Q[:, [0, 2]], qd=None, qdd=None, names=("joint1", "joint3")),
                        "joint1", H_NS, joint_range(PARAMS, 1))
    assert len(table.arm) == 0
    assert table.at(2_005_000_000).ahead == ()


def test_the_rows_ahead_are_a_sequence_of_four_that_ends_where_tuples_do() -> None:
    rows = joint_table(arrays(), "joint2", H_NS, RANGE_2).at(2_005_000_000).ahead
    assert len(rows) == 4 and list(rows) == list(ROWS[1:] + ROWS[3:])
    assert rows[-1] == rows[3] == ROWS[3] and rows[1:3] == ROWS[2:4]
    with pytest.raises(IndexError):
        rows[4]


def test_a_ten_minute_table_is_held_in_eight_bytes_a_value() -> None:
    # 120 001 samples: q, qd, qdd of this joint and the arm's 3 positions, 6 float64 each,
    # 6 · 8 · 120 001 = 5.76 MB; tuples of Python floats took 28 MB (24-byte floats, 8-byte
    # pointers, a 64-byte tuple per row). 10 % allows for the arrays' spare capacity.
    n = 120_001
    t_ns = np.arange(n, dtype=np.int64) * H_NS
    q = np.zeros((n, 3))
    table = joint_table(arrays(t_ns, q, q, q), "joint1", H_NS, joint_range(PARAMS, 1))
    held = sum(sys.getsizeof(v) for v in (table.q, table.qd, table.qdd, table.arm))
    assert held < 6 * 8 * n * 1.1


def test_the_range_ends_themselves_are_accepted() -> None:
    q = Q.copy()
    q[0, 1], q[3, 1] = RANGE_2
    table = joint_table(arrays(q=q), "joint2", H_NS, RANGE_2)
    assert (table.q[0], table.q[3]) == RANGE_2


def test_a_table_without_velocities_or_accelerations_has_zeros() -> None:
    table = joint_table(arrays(qd=None, qdd=None), "joint3", H_NS, joint_range(PARAMS, 3))
    assert tuple(table.qd) == (0.0,) * 4
    assert tuple(table.qdd) == (0.0,) * 4


def test_a_table_through_the_message_codec_is_the_same() -> None:
    # What the DSP node does: decode the JointTrajectory, then take its column.
    msg = trajectory_to_msg(2_000_000_000, JOINT_NAMES, T_NS / 1e9, Q, QD, QDD)
    decoded = trajectory_from_msg(msg)
    assert joint_table(decoded, "joint2", H_NS, RANGE_2) == joint_table(
        arrays(), "joint2", H_NS, RANGE_2
    )


# --- sampling ----------------------------------------------------------------------------------

TABLE = JointTable(
    start_ns=1_000_000_000,
    period_ns=H_NS,
    q=(0.5, 0.6, 0.8),
    qd=(1.0, 2.0, 3.0),
    qdd=(-1.0, -2.0, -3.0),
)  # rows at 1.000, 1.005, 1.010 s


@pytest.mark.parametrize(
    ("offset_ns", "expected"),
    [
        (-1_000_000_000, Reference(0.5)),  # long before: the first point at rest
        (-1, Reference(0.5)),  # 1 ns before: still at rest, not row 0
        (0, Reference(0.5, 1.0, -1.0)),  # row 0
        (2_499_999, Reference(0.5, 1.0, -1.0)),  # < ½h past row 0: nearest is row 0
        (2_500_000, Reference(0.6, 2.0, -2.0)),  # exactly ½h: halves go to the later row
        (7_499_999, Reference(0.6, 2.0, -2.0)),  # nearest row 1
        (7_500_000, Reference(0.8, 3.0, -3.0)),  # nearest row 2
        (10_000_000, Reference(0.8, 3.0, -3.0)),  # row 2, the last
        (12_499_999, Reference(0.8, 3.0, -3.0)),  # nearest is still row 2
        (12_500_000, Reference(0.8)),  # nearest would be row 3: past the end, at rest
        (10_000_000_000, Reference(0.8)),
    ],
)
def test_at_rounds_to_the_nearest_row_and_holds_at_rest_outside(
    offset_ns: int, expected: Reference
) -> None:
    # k = (offset + h//2) // h with h = 5 ms.
    assert TABLE.at(TABLE.start_ns + offset_ns) == expected


def test_first_is_the_first_point_at_rest() -> None:
    assert TABLE.first() == Reference(0.5, 0.0, 0.0)
    assert TABLE.end_ns == 1_010_000_000

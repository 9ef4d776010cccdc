"""One joint's share of a downloaded setpoint table, checked on arrival (thesis §8.3).

The upper level downloads a whole move before it starts (``/upper/setpoints``); each DSP keeps
its own joint's column. Before the move's first point the DSP holds that point, after the last
it holds the last one (joint_trajectory_controller's "hold position"). Arrival checks raise a
:class:`SetpointError` whose message is one sentence naming the fault, so the node can refuse
the table and carry on with the motion it has.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from puma_dsp.laws import Reference
from puma_msgs_py.codecs.messages import TrajectoryArrays
from puma_msgs_py.topics import JOINT_NAMES

AHEAD = 4
"""Rows of all joints' desired positions a :class:`Reference` carries: samples k … k+3."""

Row = tuple[float, float, float]


class SetpointError(ValueError):
    """A downloaded setpoint table this DSP cannot use; the message names the fault."""


@dataclass(frozen=True, slots=True)
class JointTable:
    """Setpoints of one joint sampled every ``period_ns`` from ``start_ns`` (ROS time, ns).

    ``q`` rad, ``qd`` rad/s, ``qdd`` rad/s², one value per sample (equal lengths ≥ 1).
    ``arm``: the desired positions (rad) of all three primary joints, one row per sample, when
    the download holds all three (a multivariable law's input, :attr:`Reference.ahead`);
    empty otherwise.
    """

    start_ns: int
    period_ns: int
    q: tuple[float, ...]
    qd: tuple[float, ...]
    qdd: tuple[float, ...]
    arm: tuple[Row, ...] = ()

    @property
    def end_ns(self) -> int:
        """Time of the last sample (ns)."""
        return self.start_ns + (len(self.q) - 1) * self.period_ns

    def first(self) -> Reference:
        """The first point, at rest (what the DSP holds before the move starts)."""
        return Reference(self.q[0])

    def at(self, now_ns: int) -> Reference:
        """The setpoint for time ``now_ns``: the nearest sample; held at rest outside the move.

        Its ``ahead`` holds the arm's rows k … k+3, the first row standing in for samples before
        the move and the last for samples after it (the holds the DSPs apply).
        """
        offset = now_ns - self.start_ns
        k = (offset + self.period_ns // 2) // self.period_ns
        if offset < 0:
            return Reference(self.q[0], ahead=self._ahead(k))
        if k >= len(self.q):
            return Reference(self.q[-1], ahead=self._ahead(len(self.q) - 1))
        return Reference(self.q[k], self.qd[k], self.qdd[k], self._ahead(k))

    def _ahead(self, k: int) -> tuple[Row, ...]:
        arm = self.arm
        if not arm:
            return ()
        last = len(arm) - 1
        if k >= 0 and k + AHEAD - 1 <= last:
            return arm[k : k + AHEAD]
        return tuple(arm[min(max(k + i, 0), last)] for i in range(AHEAD))


def _column(
    values: Sequence[Sequence[float]] | None, column: int, n: int
) -> tuple[float, ...]:
    if values is None:
        return (0.0,) * n
    return tuple(float(row[column]) for row in values)


def joint_table(
    arrays: TrajectoryArrays,
    joint_name: str,
    period_ns: int,
    joint_range: tuple[float, float],
) -> JointTable:
    """This joint's :class:`JointTable` from a decoded ``/upper/setpoints`` message.

    ``arrays`` comes from :func:`puma_msgs_py.codecs.messages.trajectory_from_msg`, which has
    already refused non-finite values, duplicate names and non-increasing times. Checked here:
    the joint is in the table, the samples lie on this DSP's grid (time_from_start = k·h,
    the sampling period ``period_ns``), and every position is inside ``joint_range`` (rad).
    """
    if joint_name not in arrays.joint_names:
        raise SetpointError(
            f"Incoming setpoints have no joint {joint_name} (joints: "
            f"{', '.join(arrays.joint_names) or 'none'})"
        )
    column = arrays.joint_names.index(joint_name)
    t_ns = arrays.t_ns.tolist()
    for k, ns in enumerate(t_ns):
        if ns != k * period_ns:
            raise SetpointError(
                f"Setpoint {k} of {joint_name} is at {ns / 1e9!r} s; this DSP needs one "
                f"setpoint every h = {period_ns / 1e9!r} s from 0"
            )
    q = _column(arrays.q.tolist(), column, len(t_ns))
    lower, upper = joint_range
    for k, value in enumerate(q):
        if not lower <= value <= upper:
            raise SetpointError(
                f"Setpoint {k} of {joint_name} is {value!r} rad, outside the joint range "
                f"{lower!r}..{upper!r} rad"
            )
    qd = _column(None if arrays.qd is None else arrays.qd.tolist(), column, len(t_ns))
    qdd = _column(None if arrays.qdd is None else arrays.qdd.tolist(), column, len(t_ns))
    return JointTable(arrays.start_ns, period_ns, q, qd, qdd, _arm_rows(arrays))


def _arm_rows(arrays: TrajectoryArrays) -> tuple[Row, ...]:
    """Rows (q1, q2, q3) of every sample, or () if the table lacks one of the primary joints."""
    names = arrays.joint_names
    if not all(name in names for name in JOINT_NAMES):
        return ()
    i, j, k = (names.index(name) for name in JOINT_NAMES)
    return tuple((float(row[i]), float(row[j]), float(row[k])) for row in arrays.q.tolist())


__all__ = ["JointTable", "SetpointError", "joint_table"]

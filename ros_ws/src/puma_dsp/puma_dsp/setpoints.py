"""One joint's share of a downloaded setpoint table, checked on arrival (thesis §8.3).

The upper level downloads a whole move before it starts (``/upper/setpoints``); each DSP keeps
its own joint's column. Before the move's first point the DSP holds that point, after the last
it holds the last one (joint_trajectory_controller's "hold position"). Arrival checks raise a
:class:`SetpointError` whose message is one sentence naming the fault, so the node can refuse
the table and carry on with the motion it has.
"""

from __future__ import annotations

from array import array
from collections.abc import Sequence
from dataclasses import dataclass
from typing import overload

import numpy as np
import numpy.typing as npt

from puma_dsp.laws import Reference
from puma_msgs_py.codecs.messages import TrajectoryArrays
from puma_msgs_py.topics import JOINT_NAMES

AHEAD = 4
"""Rows of all joints' desired positions a :class:`Reference` carries: samples k … k+3."""

Row = tuple[float, float, float]


class SetpointError(ValueError):
    """A downloaded setpoint table this DSP cannot use; the message names the fault."""


def _floats(values: Sequence[float] | npt.NDArray[np.float64]) -> array[float]:
    """``values`` as a compact ``array('d')`` (8 bytes a value; indexing gives a float)."""
    if isinstance(values, array) and values.typecode == "d":
        return values
    if isinstance(values, np.ndarray):
        packed = array("d")
        packed.frombytes(np.ascontiguousarray(values, dtype=np.float64).data.cast("B"))
        return packed
    return array("d", values)


@dataclass(frozen=True, slots=True)
class JointTable:
    """Setpoints of one joint sampled every ``period_ns`` from ``start_ns`` (ROS time, ns).

    ``q`` rad, ``qd`` rad/s, ``qdd`` rad/s², one value per sample (equal lengths ≥ 1).
    ``arm``: the desired positions (rad) of all three primary joints, three values (q1, q2,
    q3) per sample, when the download holds all three (a multivariable law's input,
    :attr:`Reference.ahead`); empty otherwise. Any sequence or array is stored as an
    ``array('d')``: a 10-minute table (120 001 samples) takes 5.8 MB, where tuples of floats
    took 28 MB.
    """

    start_ns: int
    period_ns: int
    q: Sequence[float]
    qd: Sequence[float]
    qdd: Sequence[float]
    arm: Sequence[float] = ()

    def __post_init__(self) -> None:
        for name in ("q", "qd", "qdd", "arm"):
            object.__setattr__(self, name, _floats(getattr(self, name)))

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

    def _ahead(self, k: int) -> Sequence[Row]:
        if not self.arm:
            return ()
        return AheadRows(self.arm, k)


class AheadRows(Sequence[Row]):
    """The arm's rows k … k+3 (:data:`AHEAD`) of a table's flat ``arm`` values, made on
    demand: a law that reads no rows (all but computed torque) pays only for this view. A row
    before the first or after the last sample is the first or the last (the holds)."""

    __slots__ = ("_arm", "_k", "_last")

    def __init__(self, arm: Sequence[float], k: int) -> None:
        self._arm = arm
        self._k = k
        self._last = len(arm) // 3 - 1

    def __len__(self) -> int:
        return AHEAD

    @overload
    def __getitem__(self, i: int) -> Row: ...

    @overload
    def __getitem__(self, i: slice) -> tuple[Row, ...]: ...

    def __getitem__(self, i: int | slice) -> Row | tuple[Row, ...]:
        if isinstance(i, slice):
            return tuple(self[j] for j in range(*i.indices(AHEAD)))
        if not -AHEAD <= i < AHEAD:
            raise IndexError(f"row {i} of {AHEAD} rows ahead")
        j = 3 * min(max(self._k + i % AHEAD, 0), self._last)
        arm = self._arm
        return arm[j], arm[j + 1], arm[j + 2]

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Sequence) and tuple(self) == tuple(other)

    def __hash__(self) -> int:
        return hash(tuple(self))

    def __repr__(self) -> str:
        return repr(tuple(self))


def _column(
    values: npt.NDArray[np.float64] | None, column: int, n: int
) -> npt.NDArray[np.float64]:
    return np.zeros(n) if values is None else values[:, column]


def joint_table(
    arrays: TrajectoryArrays,
    joint_name: str,
    period_ns: int,
    joint_range: tuple[float, float],
) -> JointTable:
    """This joint's :class:`JointTable` from a decoded ``/upper/setpoints`` message.

    ``arrays`` comes from :func:`puma_msgs_py.codecs.messages.trajectory_arrays`, which has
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
    n = arrays.t_ns.size
    off_grid = np.flatnonzero(arrays.t_ns != np.arange(n, dtype=np.int64) * period_ns)
    if off_grid.size:
        k = int(off_grid[0])
        raise SetpointError(
            f"Setpoint {k} of {joint_name} is at {int(arrays.t_ns[k]) / 1e9!r} s; this DSP "
            f"needs one setpoint every h = {period_ns / 1e9!r} s from 0"
        )
    q = arrays.q[:, column]
    lower, upper = joint_range
    outside = np.flatnonzero(~((lower <= q) & (q <= upper)))
    if outside.size:
        k = int(outside[0])
        raise SetpointError(
            f"Setpoint {k} of {joint_name} is {float(q[k])!r} rad, outside the joint range "
            f"{lower!r}..{upper!r} rad"
        )
    return JointTable(
        arrays.start_ns, period_ns, _floats(q), _floats(_column(arrays.qd, column, n)),
        _floats(_column(arrays.qdd, column, n)), _floats(_arm_rows(arrays)),
    )


def _arm_rows(arrays: TrajectoryArrays) -> npt.NDArray[np.float64]:
    """q1, q2, q3 of every sample, flat; empty if the table lacks one of the primary joints."""
    names = arrays.joint_names
    if not all(name in names for name in JOINT_NAMES):
        return np.zeros(0)
    return arrays.q[:, [names.index(name) for name in JOINT_NAMES]].reshape(-1)


__all__ = ["AheadRows", "JointTable", "SetpointError", "joint_table"]

"""One entry point for the three planners: ``plan(method, knots, durations)``."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Final, Protocol

from puma_upper.trajectory.errors import TrajectoryError
from puma_upper.trajectory.five_cubic import plan_5cubic
from puma_upper.trajectory.four_three_four import plan_434
from puma_upper.trajectory.knots import Durations, Knots, Trajectory
from puma_upper.trajectory.three_five_three import plan_353


class Planner(Protocol):
    """Signature shared by :func:`plan_434`, :func:`plan_353` and :func:`plan_5cubic`."""

    def __call__(
        self, knots: Knots, durations: Durations, *, start: float = 0.0
    ) -> Trajectory: ...


PLANNERS: Final[Mapping[str, Planner]] = {"434": plan_434, "353": plan_353, "5cubic": plan_5cubic}
METHODS: Final[tuple[str, ...]] = tuple(PLANNERS)


def plan(
    method: str, knots: Knots, durations: Durations, *, start: float = 0.0
) -> Trajectory:
    """Plan ``knots`` with ``method`` ("434", "353" or "5cubic") and segment times (s).

    ``durations`` is (t_1, t_mid, t_n): initial → lift-off, lift-off → set-down, set-down →
    final (the 5-cubic splits t_mid evenly between its three middle segments). ``start`` is the
    time of the initial knot (s).
    """
    planner = PLANNERS.get(method)
    if planner is None:
        raise TrajectoryError(
            f"Unknown trajectory method {method!r}; expected one of {', '.join(METHODS)}"
        )
    return planner(knots, durations, start=start)

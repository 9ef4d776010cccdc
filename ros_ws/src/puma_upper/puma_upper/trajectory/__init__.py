"""Joint-interpolated trajectory planning (thesis §3.2): 4-3-4, 3-5-3, 5-cubic, and the
(N+1)-cubic spline through N points.

Plain library, no ROS. Typical use::

    from puma_upper.trajectory import Knots, plan, sample
    knots = Knots.of(initial=q0, lift_off=q1, set_down=q2, final=qf)   # rad, shape (n,) each
    trajectory = plan("5cubic", knots, (1.0, 2.0, 1.0))                # segment times, s
    table = sample(trajectory, 0.005, until=6.0)                       # SetpointTable

or through N timed points (s, rad), every one of them met::

    trajectory = plan_ncubic(Waypoints.of([0.0, 1.0, 2.5, 4.0], q))    # q shape (4, n)

or one named scenario: ``scenario("standard").setpoints()``, or a scenario file:
``load_scenario_file("move.yaml").setpoints()``.
"""

from puma_upper.trajectory.cubic_spline import plan_ncubic
from puma_upper.trajectory.errors import (
    JointCountError,
    JointNameError,
    JointRangeError,
    KnotError,
    LimitError,
    NonFiniteError,
    SamplingError,
    ScenarioFileError,
    SegmentTimeError,
    TimeOrderError,
    TimingError,
    TrajectoryError,
    UnknownScenarioError,
)
from puma_upper.trajectory.five_cubic import plan_5cubic
from puma_upper.trajectory.four_three_four import plan_434
from puma_upper.trajectory.knots import KNOT_NAMES, Durations, Knots, Trajectory, Waypoints
from puma_upper.trajectory.planning import METHODS, plan
from puma_upper.trajectory.polynomials import PiecewisePolynomial
from puma_upper.trajectory.scenario_files import (
    load_scenario_file,
    scenario_from_document,
    scenario_text,
    write_scenario,
)
from puma_upper.trajectory.scenarios import (
    PUMA560_JOINT_RANGES,
    SCENARIO_NAMES,
    KnotRule,
    Payload,
    Scenario,
    builtin_scenario_text,
    is_scenario_path,
    pick_and_place_durations,
    pick_and_place_knots,
    point_to_point,
    resolve_scenario,
    scenario,
    standard_move,
)
from puma_upper.trajectory.setpoints import SetpointTable, sample
from puma_upper.trajectory.three_five_three import plan_353
from puma_upper.trajectory.timing import durations_for_limits
from puma_upper.trajectory.validation import (
    validate_joint_names,
    validate_joint_ranges,
    validate_knots,
    validate_points,
    validate_table,
    validate_trajectory,
)

__all__ = [
    "KNOT_NAMES",
    "METHODS",
    "PUMA560_JOINT_RANGES",
    "SCENARIO_NAMES",
    "Durations",
    "JointCountError",
    "JointNameError",
    "JointRangeError",
    "KnotError",
    "KnotRule",
    "Knots",
    "LimitError",
    "NonFiniteError",
    "Payload",
    "PiecewisePolynomial",
    "SamplingError",
    "Scenario",
    "ScenarioFileError",
    "SegmentTimeError",
    "SetpointTable",
    "TimeOrderError",
    "TimingError",
    "Trajectory",
    "TrajectoryError",
    "UnknownScenarioError",
    "Waypoints",
    "builtin_scenario_text",
    "durations_for_limits",
    "is_scenario_path",
    "load_scenario_file",
    "pick_and_place_durations",
    "pick_and_place_knots",
    "plan",
    "plan_5cubic",
    "plan_353",
    "plan_434",
    "plan_ncubic",
    "point_to_point",
    "resolve_scenario",
    "sample",
    "scenario",
    "scenario_from_document",
    "scenario_text",
    "standard_move",
    "validate_joint_names",
    "validate_joint_ranges",
    "validate_knots",
    "validate_points",
    "validate_table",
    "validate_trajectory",
    "write_scenario",
]

"""``puma_tools.identify.model``: the identified arm as a plant for the offline loop (§8.5).

:class:`IdentifiedPlant` is stepped with made-up models whose output is worked out by hand;
:func:`run_on_identified` runs the standard scenario on a model identified on the plant.
"""

from __future__ import annotations

import numpy as np
import pytest

from puma_bringup import offline
from puma_bringup.offline import run_offline
from puma_bringup.options import RunOptions
from puma_description.dynamics import ModelVariant
from puma_sim.plant import Plant
from puma_tools.identify import (
    IdentifiedModel,
    IdentifiedPlant,
    IdentifyError,
    estimate,
    experiment,
    identified_model,
    run_experiment,
    run_on_identified,
)
from puma_tools.identify.estimate import JointEstimate
from puma_tools.identify.model import JointModel

H = 0.005


def _constant(theta: tuple[float, float, float, float, float]) -> IdentifiedModel:
    rows = np.array([theta])
    return IdentifiedModel(H, "position", tuple(  # type: ignore[arg-type]
        JointModel(j, np.zeros(1), rows) for j in (1, 2, 3)
    ))


@pytest.fixture(scope="module")
def identified() -> dict[int, JointEstimate]:
    plan = experiment("large", "hardware")
    return estimate(run_experiment(plan), bins={j: plan.bin_edges(j) for j in (1, 2, 3)})


def test_identified_model_is_the_whole_chain(identified: dict[int, JointEstimate]) -> None:
    model = identified_model()  # large motion, hardware words, position schedule
    expected = IdentifiedModel.from_estimates(identified)
    for ours, theirs in zip(model.joints, expected.joints, strict=True):
        np.testing.assert_array_equal(ours.theta, theirs.theta)


def test_a_step_is_the_difference_equation() -> None:
    # θ = (a1, a2, b1, b2, c) = (−1.9, 0.9, 1e-5, 2e-5, 1e-6): poles 1 and 0.9.
    plant = IdentifiedPlant(_constant((-1.9, 0.9, 1e-5, 2e-5, 1e-6)))
    plant.set_positions((0.1, -0.2, 0.3))
    plant.step((10.0, 0.0, -10.0), H)
    # y(1) = 1.9·y0 − 0.9·y0 + 1e-5·u(0) + 2e-5·0 + 1e-6 = y0 + 1e-5·u + 1e-6.
    np.testing.assert_allclose(plant.state[0, 0:3], [0.1 + 1.01e-4, -0.2 + 1e-6, 0.3 - 9.9e-5])
    plant.step((0.0, 0.0, 0.0), H)
    # y(2) = 1.9·y(1) − 0.9·y0 + 0 + 2e-5·u(0) + 1e-6 = y(1) + 0.9·(y(1) − y0) + 2e-4 + 1e-6.
    y1 = 0.1 + 1.01e-4
    assert plant.state[0, 0] == pytest.approx(y1 + 0.9 * 1.01e-4 + 2e-4 + 1e-6, rel=1e-12)
    # q̇ is the backward difference.
    assert plant.state[0, 3] == pytest.approx((plant.state[0, 0] - y1) / H, rel=1e-9)
    np.testing.assert_array_equal(plant.torques(), np.zeros((1, 3)))


def test_brakes_limits_and_the_amplifier_rails() -> None:
    plant = IdentifiedPlant(_constant((-2.0, 1.0, 0.5, 0.0, 0.0)), arms=2)
    plant.set_positions((0.0, 0.0, 3.9))
    plant.set_brakes([[True, False, False], [False, False, False]])
    report = plant.step((50.0, 0.0, 50.0), H)
    # u is clipped to 40 V: y(1) = 0.5·40 = 20 rad, beyond every limit; the braked joint holds.
    assert report.saturated[:, 0].all() and report.saturated[:, 2].all()
    assert plant.state[0, 0] == 0.0
    assert plant.state[1, 0] == pytest.approx(2.792526803190927)  # joint 1's upper stop
    assert report.limit_hits[1, 0] and report.limit_hits[:, 2].all()
    assert plant.state[1, 3] == 0.0  # a stop zeroes the velocity


def test_the_position_schedule_interpolates_between_bins(
    identified: dict[int, JointEstimate],
) -> None:
    model = IdentifiedModel.from_estimates(identified)
    joint2 = model.joints[1]
    bins = identified[2].bins
    assert len(joint2.keys) == len(bins) == 5
    # At a bin, the bin's own model.
    np.testing.assert_allclose(joint2.at(np.array([bins[1].position]))[0], bins[1].theta,
                               rtol=1e-9)
    # Between two bins: a1 … b2 interpolated, and c so that the holding volts are too:
    # c = c′ + (1 + a1 + a2)·q with c′ = c_b − (1 + a1 + a2)_b·q_b interpolated.
    middle = 0.5 * (bins[0].position + bins[1].position)
    mean = 0.5 * (np.array(bins[0].theta) + np.array(bins[1].theta))
    theta = joint2.at(np.array([middle]))[0]
    np.testing.assert_allclose(theta[:4], mean[:4], rtol=1e-12)
    centred = [b.theta[4] - (1.0 + b.theta[0] + b.theta[1]) * b.position for b in bins[:2]]
    assert theta[4] == pytest.approx(0.5 * sum(centred) + (1.0 + mean[0] + mean[1]) * middle)
    np.testing.assert_allclose(joint2.at(np.array([-9.0]))[0], bins[0].theta, rtol=1e-9)


def test_the_time_schedule_replays_the_estimates(identified: dict[int, JointEstimate]) -> None:
    model = IdentifiedModel.from_estimates(identified, "time", start_s=0.5)
    plant = IdentifiedPlant(model)
    plant.set_positions((0.0, 0.0, 0.0))
    for _ in range(10):
        plant.step((0.0, 0.0, 0.0), H)
    # Ten steps after the start, the model uses θ(0.5 s + 10·h) = θ at sample 110.
    np.testing.assert_allclose(plant.parameters()[0, 0], identified[1].theta[110], rtol=1e-12)


def test_pid_on_the_identified_arm_tracks_as_on_the_model(
    identified: dict[int, JointEstimate],
) -> None:
    model = IdentifiedModel.from_estimates(identified)
    record = run_on_identified(RunOptions(law="pid"), model)
    nominal = run_offline(RunOptions(law="pid"))
    for ours, theirs in zip(record.metrics(), nominal.metrics(), strict=True):
        # Measured 0.0025 / 0.0109 / 0.0014 rad against 0.0027 / 0.0108 / 0.0015.
        assert ours.peak_error_rad == pytest.approx(theirs.peak_error_rad, rel=0.25)
    assert record.faults == ()
    assert vars(offline)["Plant"] is Plant


def test_bad_models_and_runs_are_refused(identified: dict[int, JointEstimate]) -> None:
    with pytest.raises(IdentifyError, match=r"joint\(s\) 3 were not identified"):
        IdentifiedModel.from_estimates({1: identified[1], 2: identified[2]})
    with pytest.raises(IdentifyError, match="unknown schedule 'speed'"):
        IdentifiedModel.from_estimates(identified, "speed")
    plant = IdentifiedPlant(_constant((-2.0, 1.0, 1e-5, 1e-5, 0.0)))
    with pytest.raises(IdentifyError, match=r"its own 0\.005 s"):
        plant.step((0.0, 0.0, 0.0), 0.001)
    with pytest.raises(IdentifyError, match="volts must be finite"):
        plant.step((0.0, float("nan"), 0.0), H)
    with pytest.raises(IdentifyError, match="no dynamics terms to scale"):
        run_on_identified(RunOptions(plant_model=ModelVariant(gravity=0.5)), _constant(
            (-2.0, 1.0, 1e-5, 1e-5, 0.0)))
    assert vars(offline)["Plant"] is Plant  # the loop's plant is back after the refused run

"""``puma_tools.identify`` on the plant: the PRBS experiment, RLS with the §8.4 forgetting
factor, against what the linear models say (thesis §2.4, §5.1.5, §8.4).

Tolerances (derived, not fitted; the measured figures are in the comments):

* The identified model is 2nd order; every joint is 3rd order (integrator, mechanical pole,
  electrical pole ≈ 0.2). The equation-error fit of a 2nd-order model to a 3rd-order system is
  biased: driving eq. 2.33's *exact* ZOH model (scipy's dlsim) with the experiment's volts and
  identifying from that moves the mechanical pole by +0.029 / +0.013 / +0.035 (joints 1/2/3).
  That is the reduction bias; the bound used is 0.04 on the mechanical pole.
* What the plant and the words add on top of the method: the plant's response against the
  exact ZOH model's (1.5e-5 rad apart over 10 s) and the counters' quantisation; the two
  estimates agree to 0.003 (ideal sensors) and 0.009 (hardware words): bound 0.012.
* The integrator comes out at 0.998-0.999 (the forcing term c and 1 + a1 + a2 share the
  holding volts' effect over a small motion): bound 0.003.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
import scipy.signal

from puma_description.dynamics import ModelVariant
from puma_description.linear import linear_models
from puma_description.parameters import load_parameters
from puma_tools.identify import (
    EstimateSettings,
    IdentifyError,
    JointEstimate,
    JointSamples,
    estimate,
    experiment,
    run_experiment,
)
from puma_tools.identify.estimate import estimate_joint
from puma_tools.identify.experiment import Experiment, parse_joints
from puma_tools.identify.reference import linear_poles, local_model

H = 0.005
LINEAR_PLANT = ModelVariant(inertia=0.0, gravity=0.0)  # the plant is then eq. 2.33 exactly
REDUCTION = 0.04
PLANT_AND_WORDS = 0.012
INTEGRATOR = 0.003


@pytest.fixture(scope="module")
def small_linear() -> dict[int, JointSamples]:
    return run_experiment(replace(experiment("small", "hardware"), plant_model=LINEAR_PLANT))


@pytest.fixture(scope="module")
def small_nominal() -> dict[int, JointEstimate]:
    return estimate(run_experiment(experiment("small", "hardware")))


@pytest.fixture(scope="module")
def large() -> dict[int, JointEstimate]:
    plan = experiment("large", "hardware")
    return estimate(run_experiment(plan), bins={j: plan.bin_edges(j) for j in (1, 2, 3)})


@pytest.mark.parametrize("joint", [1, 2, 3])
def test_on_the_linear_plant_the_dominant_poles_of_eq_2_33_are_recovered(
    small_linear: dict[int, JointSamples], joint: int
) -> None:
    samples = small_linear[joint]
    identified = estimate_joint(samples).model
    zoh = linear_models(load_parameters())[joint - 1].zoh(H)
    # The same estimator on eq. 2.33's exact ZOH model driven by the same volts.
    _, y = scipy.signal.dlsim((zoh.num, zoh.den, H), samples.u)
    exact = JointSamples(joint, H, y[:, 0] + samples.y[0], samples.u, samples.q, "zoh")
    reduced = estimate_joint(exact).model
    assert abs(identified.p1 - 1.0) <= INTEGRATOR
    assert abs(identified.p2.real - zoh.poles[1]) <= REDUCTION  # 0.020 / 0.007 / 0.032
    assert abs(identified.p2.real - reduced.p2.real) <= PLANT_AND_WORDS  # ≤ 0.009
    assert identified.p2.imag == 0.0


@pytest.mark.parametrize("joint", [1, 2, 3])
def test_on_the_plant_small_motions_recover_the_local_linear_model(
    small_nominal: dict[int, JointEstimate], joint: int
) -> None:
    e = small_nominal[joint]
    local = local_model(joint, e.samples.q.mean(axis=0), H)
    assert abs(e.model.p1 - local.dominant[0]) <= INTEGRATOR
    # Measured: 0.9417 / 0.9321 / 0.8417 against 0.9399 / 0.9343 / 0.8182.
    assert abs(e.model.p2 - local.dominant[1]) <= REDUCTION


def test_the_link_inertia_makes_joint_1_slower_than_eq_2_33_says(
    small_nominal: dict[int, JointEstimate],
) -> None:
    # eq. 2.33 has Ia1 = 1.14 kg·m² alone: pole 0.827; with D11(0) = 2.08 the local model's is
    # exp(−B/J·h) ≈ 0.940 (B = H + kt·ke·N/R = 38.4 N·m·s/rad, J = 3.22 kg·m²).
    e = small_nominal[1]
    local = e.local_model()
    assert local.inertia == pytest.approx(3.216, abs=0.01)
    assert abs(e.model.p2.real - linear_poles(1, H)[1].real) > 0.1
    assert abs(e.model.p2 - local.dominant[1]) < 0.01


def test_large_motions_show_joint_1s_gain_following_its_inertia(
    large: dict[int, JointEstimate],
) -> None:
    e = large[1]
    inertia = [b.local.inertia for b in e.bins]
    predicted = max(inertia) / min(inertia)  # 3.216 / 2.774 = 1.16 (D11 with q2, q3)
    variation = e.variation()
    assert variation is not None and variation.bins == 5
    # b1 + b2 ∝ 1/J: the numerator must vary by at least half the inertia's ratio; measured
    # 1.29.
    assert variation.gain_ratio >= 1.0 + 0.5 * (predicted - 1.0)
    gain = [b.theta[2] + b.theta[3] for b in e.bins]
    assert np.corrcoef(gain, 1.0 / np.asarray(inertia))[0, 1] > 0.8


def test_large_motions_show_joint_2s_integrator_following_gravity(
    large: dict[int, JointEstimate],
) -> None:
    # Gravity's stiffness ∂G2/∂q2 changes sign between near-upright (q2 ≈ −1.5: the link
    # topples, pole 1.0024) and below the horizontal (q2 = 0.5: it restores, 0.9988).
    e = large[2]
    local = [b.local.dominant[0].real for b in e.bins]
    identified = [b.model.p1.real for b in e.bins]
    variation = e.variation()
    assert variation is not None
    assert variation.p1_spread >= 0.5 * (max(local) - min(local))  # 0.0031 against 0.0036
    assert np.max(np.abs(np.subtract(identified, local))) <= 1e-3  # measured ≤ 0.0006


def test_large_motions_find_joint_2s_holding_volts(large: dict[int, JointEstimate]) -> None:
    # At rest the model needs (b1 + b2)·u₀ = (1 + a1 + a2)·q − c; the plant R·G2(q)/kt, from
    # −0.7 V near upright to −13.7 V at the horizontal. Within 5 % of the largest (0.7 V);
    # measured ≤ 0.39 V.
    for b in large[2].bins:
        assert b.holding_volts == pytest.approx(b.local.holding_volts, abs=0.7)


def test_large_motions_leave_joint_3_alone(large: dict[int, JointEstimate]) -> None:
    # D33 is a constant and G3 is small (≤ 0.15 N·m): nothing to vary; measured 1.015.
    variation = large[3].variation()
    assert variation is not None
    assert variation.gain_ratio <= 1.03
    assert variation.p2_spread <= 0.01


def test_the_zeros_vary_with_position(large: dict[int, JointEstimate]) -> None:
    # The thesis's finding: the zeros move widely (here by 2-3 across the path, joints 1-2).
    for joint in (1, 2):
        variation = large[joint].variation()
        assert variation is not None and variation.zero_spread >= 1.0


def test_without_the_forcing_term_joint_2_is_misidentified() -> None:
    # Held against gravity by a constant holding voltage, a model whose integrator is at 1
    # cannot explain the constant volts; plain RLS moves the poles instead (measured: a
    # complex pair 0.99 ± 0.04j).
    samples = run_experiment(experiment("small", "ideal"), joints=(2,))[2]
    plain = estimate_joint(samples, EstimateSettings(forcing=False)).model
    forced = estimate_joint(samples).model
    assert plain.p1.imag != 0.0
    assert abs(forced.p2 - local_model(2, samples.q.mean(axis=0), H).dominant[1]) <= REDUCTION


def test_the_estimate_history_and_forgetting_factor(
    small_nominal: dict[int, JointEstimate],
) -> None:
    e = small_nominal[1]
    assert e.theta.shape == (2000, 5)
    assert np.all(np.isnan(e.theta[:2])) and np.all(np.isfinite(e.theta[2:]))
    # Forgetting.reaching(0.8, 0.995, 1998): μ = 0.8 until the first update (sample 2), at
    # the end 0.995 − 0.01·0.195.
    assert e.mu[1] == 0.8
    assert e.mu[-1] == pytest.approx(0.995 - 0.01 * 0.195, abs=1e-4)
    assert len(e.models()) == 2000
    assert e.bins and len(e.bins) <= 5


def test_bad_inputs_are_refused_naming_the_value() -> None:
    with pytest.raises(IdentifyError, match=r"joint '4' in '1,4'"):
        parse_joints("1,4")
    with pytest.raises(IdentifyError, match="joint 2 is given twice"):
        parse_joints("2,2")
    with pytest.raises(IdentifyError, match=r"joint 2 at 1\.0 rad is not inside its range"):
        Experiment(positions=((0.0, 1.0, 0.0),))
    with pytest.raises(IdentifyError, match="unknown motion 'huge'"):
        experiment("huge")
    with pytest.raises(IdentifyError, match=r"joints \[0\]"):
        run_experiment(experiment(), joints=(0,))
    with pytest.raises(IdentifyError, match="kg"):
        run_experiment(Experiment(stabiliser={"kg": -1.0, "ti": 0.5, "td": 0.0}), joints=(1,))
    with pytest.raises(IdentifyError, match="y"):
        JointSamples(1, H, np.zeros(5), np.zeros(4), np.zeros((5, 3)), "bad")

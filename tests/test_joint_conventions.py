"""Kinematics (Lee's DH frames, Fig 3.1) and dynamics (Bejczy) use the same joint angles."""

from __future__ import annotations

import numpy as np

from puma_description.parameters import load_parameters
from puma_sim.openloop import open_loop
from puma_upper.kinematics import default_model, wrist_position


def test_the_arm_falling_under_gravity_in_the_dynamics_lowers_the_wrist_in_the_kinematics() -> None:
    # Test 2a: from q = 0 with 0 V the dynamics let q2 grow (positive q2 lowers the arm).
    # The kinematics must agree that the same joint motion moves the wrist centre down,
    # and the forearm, still pointing up along z at q2 = q3 = 0, keeps the wrist above the
    # elbow (z0 up along joint 1's axis in both models).
    run = open_loop(load_parameters(), (0.0, 0.0, 0.0), duration=0.5)
    start, end = wrist_position(run.q[0]), wrist_position(run.q[-1])
    assert run.q[-1, 1] > 0.1
    assert end[2] < start[2] - 0.02
    assert np.isclose(start[2], 0.43307, atol=1e-9)  # d4 above the shoulder at q = 0


def test_kinematics_and_plant_files_give_the_same_ranges_for_joints_1_to_3() -> None:
    # Fig 3.1: −160..160°, −225..45°, −45..225°, kept in both data files.
    plant = np.asarray(load_parameters().joint_limits)
    kinematic = np.array([(r.lower, r.upper) for r in default_model().ranges[:3]])
    assert np.allclose(plant, kinematic, rtol=0, atol=1e-12)
    assert np.allclose(np.degrees(plant), [(-160, 160), (-225, 45), (-45, 225)])

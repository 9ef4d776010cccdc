# PUMA 560, three primary joints: the plant model's parameters (SI units throughout).
#
# Sources
# - links: Bejczy's inertial and geometric data as printed in Gibbs (1991), Tables 2.1 and 2.2.
#   Converted to SI: masses in g·s²/cm × 0.980665 → kg; lengths cm × 0.01 → m; radii of
#   gyration squared cm² × 1e-4 → m². Centre of mass (x, y, z) and radii of gyration are in
#   link i's own frame, second moments about that frame's origin (the parallel-axis shift is
#   already in Bejczy's numbers: D11 has no m2·x2² term). Link 3's z printed "03" reads 0.3 cm.
#   Table 2.2 is mislabelled: the formulas' d3 (lateral shoulder offset) is the table's "d2",
#   15.05 cm; the table's 43.31 cm is the forearm length d4 (kinematics only).
#   The link-2 data is not physically realisable (∫z²dm/m = 0.0219 m² < z2² = 0.0415 m²), so
#   D(q) alone is indefinite; D + Ia is positive definite (kept as printed, tested).
# - motors: the thesis's decoupled linear models (eq. 2.33, §2.4) fix b = kt/(L·Ia),
#   a1 = R/L + H/Ia, a2 = (R·H + ke·N·kt)/(L·Ia) per joint:
#     joint 1: 687.1058/(s³ + 333.46 s² + 11219.45 s)
#     joint 2: 225.9552/(s³ + 333.47 s² + 6380.87 s)
#     joint 3: 915.7552/(s³ + 333.58 s² + 12853.34 s)
#   Motor set "A": R = 1.6 Ω, L = 4.8 mH (R/L = 333.33 1/s), gear ratios N from Armstrong,
#   Khatib & Burdick (1986), actuator inertias Ia (referred to the joint) from the literature;
#   H, kt, ke are then derived from b, a1, a2 (12 significant digits):
#     H = (a1 − R/L)·Ia,  kt = b·L·Ia,  ke = (a2·L·Ia − R·H)/(N·kt).
#   ke comes out ≈ 0.260 V·s/rad on every joint, evidence that this is the thesis's set.
# - joint_limits: thesis Fig 3.1 ranges, joints 1-3: −160..160°, −225..45°, −45..225°.
# - voltage_limit: ±40 V motor voltage (thesis §4.3.4: a ×4 amplifier behind a ±10 V DAC).
# - payload_position: the wrist centre in link 3's frame, (0, 0, d4) with d4 = 43.31 cm.

gravity: 9.80665            # m/s²

links:
  mass: [12.95458465, 22.359162, 5.01119815]          # kg (13.21, 22.8, 5.11 g·s²/cm)
  com:                                                # m, in link i's frame
    - [0.0, 0.3088, 0.0389]
    - [-0.3289, 0.0, 0.2038]
    - [-0.0204, -0.0137, 0.003]
  gyration_sq:                                        # m², (kxx², kyy², kzz²) about frame i
    - [0.18163, 0.015193, 0.18111]
    - [0.05957, 0.13556, 0.15136]
    - [0.015148, 0.015523, 0.00207]
  a2: 0.4318                                          # m, upper-arm length
  a3: 0.0191                                          # m, elbow offset
  d3: 0.1505                                          # m, lateral shoulder offset
  d4: 0.4331                                          # m, forearm length (payload default)

motors:
  resistance: [1.6, 1.6, 1.6]                         # Ω, armature R
  inductance: [0.0048, 0.0048, 0.0048]                # H, armature L
  gear_ratio: [62.6111, 107.815, 53.7063]             # motor rad per joint rad, N
  actuator_inertia: [1.14, 4.71, 0.827]               # kg·m², Ia referred to the joint
  friction: [0.1444, 0.6437, 0.203993333333]          # N·m·s/rad, viscous H at the joint
  torque_constant: [3.7598429376, 5.1083951616, 3.63518184192]   # N·m/A, kt at the joint
  emf_constant: [0.259811968253, 0.26005586197, 0.259671497913]  # V·s/rad, ke at the motor

joint_limits:                                         # rad, [lower, upper] per joint
  - [-2.792526803190927, 2.792526803190927]           # −160°, 160°
  - [-3.9269908169872414, 0.7853981633974483]         # −225°, 45°
  - [-0.7853981633974483, 3.9269908169872414]         # −45°, 225°

voltage_limit: 40.0                                   # V, |motor voltage| (amplifier rails)
payload_position: [0.0, 0.0, 0.4331]                  # m, in link 3's frame (wrist centre)

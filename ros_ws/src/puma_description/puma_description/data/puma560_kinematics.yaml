# PUMA 560 link coordinate parameters and joint ranges.
#
# Source: J. Gibbs, "A Comprehensive Study of Robot Control Algorithms", Dublin City University,
# 1991, chapter 3, Fig. 3.1 "Establishing link coordinate systems for a PUMA robot" (the table
# "PUMA robot arm link coordinate parameters"). These are the Lee / Fu-Gonzalez-Lee link frames
# and the standard (distal) Denavit-Hartenberg convention of eq. 3.2:
#   A_i = Rot(z, theta_i) Trans(z, d_i) Trans(x, a_i) Rot(x, alpha_i).
#
# theta_drawn is the table's theta column: the pose drawn in the figure, NOT a joint offset.
# Eqs. 3.4-3.10 use the joint angles directly (theta_i = q_i), so q = 0 has the upper arm
# horizontal and the forearm pointing up, and positive q2 lowers the arm (z = -a2 sin q2).
# It is kept here for reference only and is not used by the kinematics.
#
# Loaded by puma_description.kinematics.load_model; unknown or missing keys and non-finite
# values are refused with an error naming the key.
source: "Gibbs 1991, DCU, ch. 3, Fig. 3.1 (PUMA robot arm link coordinate parameters)"
units:
  length: mm
  angle: deg
links:
  - {joint: 1, theta_drawn: 90, alpha: -90, a: 0.0, d: 0.0, range: [-160, 160]}
  - {joint: 2, theta_drawn: 0, alpha: 0, a: 431.8, d: 149.09, range: [-225, 45]}
  - {joint: 3, theta_drawn: 90, alpha: 90, a: -20.32, d: 0.0, range: [-45, 225]}
  - {joint: 4, theta_drawn: 0, alpha: -90, a: 0.0, d: 433.07, range: [-110, 170]}
  - {joint: 5, theta_drawn: 0, alpha: 90, a: 0.0, d: 0.0, range: [-100, 100]}
  - {joint: 6, theta_drawn: 0, alpha: 0, a: 0.0, d: 56.25, range: [-266, 266]}

# The arithmetic of one sample of every registered control law (puma_dsp.laws.law_names()),
# the figure the computation criterion of Table 7.2 is graded on
# (puma_tools.evaluation.grading.computation_grade_from_ops). Loaded and checked by
# puma_tools.evaluation.operations.
#
# Counted from each law's `step` as the code evaluates it (the helpers it calls included: the
# estimator, the design, the dynamics model), for the shipped presets (puma_dsp/data/gains.yaml):
#   - floating-point operations: each addition, subtraction, multiplication and division is 1,
#     and so is a square root, a power or a sine/cosine (the µPD77230 of §8 has no fused
#     multiply-add: a floating add takes it 5 cycles, a multiply 6); a sum of m terms is m - 1
#     additions;
#   - complex arithmetic (computed torque's complex step) in real operations: complex × complex
#     6, real × complex 2, complex ± complex 2, real ± complex 1, sin or cos of a complex 6
#     (sin, cos, sinh, cosh and 2 ×);
#   - as evaluated: zero-weighted terms and full matrices count (a first-order lead stepped as
#     the second-order difference equation is 10, not 6);
#   - not counted: negations, comparisons and absolute values, the output clamp, finiteness and
#     range tests of inputs and results (also the sums the estimator forms only to test them),
#     integer bookkeeping and fault messages;
#   - the sample counted is the law's heaviest regular one: the estimator updating with its
#     covariance bound acting, and the redesign succeeding; where the presets differ per joint,
#     the heaviest joint.
#
# RLS(n), one update of puma_dsp.identification.rls.Rls on n parameters (eq. 5.6-5.7):
#   P·φ n(2n - 1); φᵀPφ 2n - 1; ε = y - θᵀφ 2n; μ schedule ρμ + (1 - ρ)μ∞ 4; μ + φᵀPφ 1;
#   ε/(μ + φᵀPφ) 1; θ update 2n; w = Pφ/√(μ + φᵀPφ) n + 2; 1/μ 1; P = (P - w·wᵀ)/μ 3n²;
#   trace P n - 1; the covariance bound's scale 1 and P × scale n²
#   = 6n² + 7n + 8: 132 for n = 4, 193 for n = 5, 266 for n = 6.
#
# Fields per law:
#   operations      the count (a positive integer)
#   per             joint: one DSP's law for its own joint (every law here; computed torque
#                   evaluates the whole arm's model for its joint's row), or arm
#   section         the thesis section of the law
#   derivation      the count's terms, one line
#   matches_thesis  whether the grade of this count equals Table 7.2's computation grade
#                   (true / false; null for a law with no row); every false has its cause in
#                   disagreement_causes.yaml

laws:
  pd:
    operations: 4
    per: joint
    section: "4.1.1"
    derivation: "eq. 4.9: e = q_ref − y (1); u = b0·e(k) + b1·e(k−1) (2 ×, 1 +) = 4"
    matches_thesis: true
  pid:
    operations: 7
    per: joint
    section: "4.1.2"
    derivation: "eq. 4.14: e (1); u = u(k−1) + q0·e(k) + q1·e(k−1) + q2·e(k−2) (3 ×, 3 +) = 7"
    matches_thesis: true
  lead:
    operations: 10
    per: joint
    section: "4.2.1"
    derivation: "D(z) stepped as the second-order difference equation (b2 = a2 = 0, still
      evaluated): e (1); u = b0·e(k) + b1·e(k−1) + b2·e(k−2) − a1·u(k−1) − a2·u(k−2) (5 ×, 4 +)
      = 10"
    matches_thesis: true
  lag:
    operations: 10
    per: joint
    section: "4.2.2"
    derivation: "as lead: e (1); the second-order difference equation of D(z) (5 ×, 4 +) = 10"
    matches_thesis: true
  lag_lead:
    operations: 10
    per: joint
    section: "4.2.3"
    derivation: "e (1); u = b0·e(k) + b1·e(k−1) + b2·e(k−2) − a1·u(k−1) − a2·u(k−2) (5 ×, 4 +)
      = 10"
    matches_thesis: true
  optimal:
    operations: 10
    per: joint
    section: "4.3"
    derivation: "eq. 4.46, K(z) of second order: e (1); v = n0·e(k) + n1·e(k−1) + n2·e(k−2)
      − d1·v(k−1) − d2·v(k−2) (5 ×, 4 +) = 10"
    matches_thesis: true
  monoreg:
    operations: 14
    per: joint
    section: "4.4.1"
    derivation: "eq. 4.63 as state feedback on the 3-state observable form (C·A^H and P off
      line): u = kr·Cp − k1·y − k2·x2 − k3·x3 (4 ×, 3 +); x2 = −b2·y + x3 + a2·u (2 ×, 2 +);
      x3 = −b3·y + a3·u (2 ×, 1 +) = 14"
    matches_thesis: true
  output_feedback:
    operations: 46
    per: joint
    section: "4.4.2"
    derivation: "internal model y_m, a 3rd-order difference equation (6 ×, 5 +); ε = y − y_m
      (1); the mismatch line Σ w_m·ε(k−m) over N = 10 (10 ×, 9 +; weights 0 with compensation
      0, still evaluated); u = (ty·y + tc·Cp − line + Σ3 py·y_m + Σ2 pu·u)/gain (7 ×, 7 +, 1 ÷)
      = 46"
    matches_thesis: true
  adaptive_pd:
    operations: 218
    per: joint
    section: "5.2.1"
    derivation: "e (1); RLS on n = 5 (a1, a0, b1, b0, forcing) 193; the poles of z² + a1·z + a0
      (eq. 5.25: 9 and √, 10); Kp, Kd (eq. 5.27-5.29: 7); the PD coefficients (4);
      u = g0·e(k) + g1·e(k−1) (3) = 218"
    matches_thesis: true
  adaptive_pid:
    operations: 240
    per: joint
    section: "5.2.2"
    derivation: "e (1); regressor u(k−1) − z0·u(k−2) (2); RLS on n = 4 (a1, a0, g, forcing)
      132; b0 = −g·z0 (1); pole placement, the 4×4 Sylvester system of eq. 5.36: right side 5,
      column scaling 12 ÷, Gaussian elimination 58 (6 ÷, 26 ×, 26 +), back substitution 16,
      unscaling 3 ÷ (94); u = (1 − s1)·u(k−1) + s1·u(k−2) + r0·e(k) + r1·e(k−1) + r2·e(k−2)
      (10) = 240"
    matches_thesis: true
  adaptive_pid_frozen:
    operations: 240
    per: joint
    section: "5.2.2"
    derivation: "as adaptive_pid on the sample that ends the learning period (RLS and the one
      design) = 240; the learning samples before it 145 (no design), the frozen PID after it
      11"
    matches_thesis: null
  mrac:
    operations: 37
    per: joint
    section: "5.3"
    derivation: "e = q_m − y, Δy, Δe (3); v = d0·e + d1·Δe + d2·(Δe − e(k−1) + e(k−2)) (3 ×,
      4 +); Δ²y (2); Kp(k) = Kp·(1 + ga·v·Δ²y) (3 ×, 1 +); Kd(k) (4 ×, 2 +);
      u = Kp·(r − y) − Kd·Δy/h (3 ×, 2 +); the 2-state reference model x(k+1) = Φ·x + Γ·r
      (6 ×, 4 +) = 37"
    matches_thesis: false
  str_explicit:
    operations: 261
    per: joint
    section: "5.4.1"
    derivation: "RLS on n = 5 (a1, a2, b0, b1, h) 193; the Diophantine equation
      A·R + B·S = Am·Ao by Cramer's rule, the zero kept (|b| ≥ 0.5): B(1), the resultant and
      its scale, the right side, r1, s0, s1, t0, t1, v (58); u = −r1·u(k−1) + t0·uc(k)
      + t1·uc(k−1) − s0·y(k) − s1·y(k−1) − v (5 ×, 5 +) = 261"
    matches_thesis: true
  str_implicit:
    operations: 216
    per: joint
    section: "5.4.2"
    derivation: "filtered output y(k) + p1·y(k−1) + p2·y(k−2) (4); RLS on n = 5 (s0, s1, r0,
      r1, h) 193; the controller from θ̃, eq. 5.89 (9); u as str_explicit (10) = 216"
    matches_thesis: true
  adaptive_monoreg:
    operations: 280
    per: joint
    section: "5.5.1"
    derivation: "Δy, Δy/h (2); RLS on n = 4 (c1, g1, g2, w) 132; the plausibility gain δ(1) (1);
      σ, δ and the offset of the estimate, twice (8); C·A^H and P by H steps of the free
      response, 6H + 5 (65 at H = 10); the law's coefficients (18); the closed loop's
      characteristic (33) and its Schur test (8); u = kr·Cp − Σ3 s·y − Σ2 r·u − kh·h (7 ×, 6 +)
      = 280 (H = 10, joints 1-2; joint 3, H = 5: 250)"
    matches_thesis: true
  gain_scheduled:
    operations: 13
    per: joint
    section: "5.5.2"
    derivation: "each row of Table 5.2 is designed once, when the law is built; per sample
      u = kr·Cp − s0·y(k) − s1·y(k−1) − s2·y(k−2) − r1·u(k−1) − r2·u(k−2) − kh·0 (7 ×, 6 +)
      = 13"
    matches_thesis: false
  adaptive_output_feedback:
    operations: 429
    per: joint
    section: "5.5.3"
    derivation: "Δy, Δy/h (2); RLS on n = 6 (c1, c2, g1, g2, g3, w) 266; plausibility (3);
      σ, δ and the offset of the estimate, twice (12); the inverse model at H = 4 (eq. 5.91:
      39, 4 powers of α); the closed loop (34) and its Jury test (9); the mismatch line's
      centre (3); the internal model with the offset (12), ε (1), the line's mean and slope
      over N = 10 (32), u (7 ×, 8 +, 1 ÷) = 429"
    matches_thesis: false
  computed_torque:
    operations: 446
    per: joint
    section: "6.2.1"
    derivation: "forward differences q̇*, q̈*, q⃛* of 4 table rows × 3 joints (eq. 6.3-6.5: 37);
      the complex step of eq. 6.6's dF/dt: its arguments (8) and 6 complex sin/cos of q2, q3,
      q2 + q3 (38); Bejczy's D (92), c (221) and G (10) of all three joints, in complex
      arithmetic; the joint's row F = (D + Ia)·q̈ + c + G + H·q̇ (34); dF/dt (1);
      V = (L/kt)·dF/dt + (R/kt)·F + ke·N·q̇* (5) = 446 (joint 2; joint 1 445, joint 3 442)"
    matches_thesis: true
  computed_torque_apd:
    operations: 665
    per: joint
    section: "6.2.2"
    derivation: "computed_torque's feedforward (446); e (1); adaptive_pd's feedback layer: RLS
      on n = 5 193, poles 10, Kp and Kd 7, PD coefficients 4, PD 3 (217); u_ff + u_fb (1)
      = 665"
    matches_thesis: true

# Preset gains of the control laws, per primary joint (lists are joints 1, 2, 3).
#
# Keys are the registry names of puma_dsp.laws (law_names()); each law's keys are its gains
# class's fields. The loader (puma_dsp.laws.registry) refuses an unknown or missing law or key,
# a list that is not three numbers, and a value outside the gain's range, naming it.
#
# Sources (Gibbs 1991, chapter 4, h = 5 ms)
# - pd: §4.1.1.2, the final gains, retuned for the cubic-spline trajectory (Fig 4.5a-c; peak
#   errors 0.12, 0.19, 0.12 rad). The earlier sets were Kp = 24, 24, 24 with Kd = 0.57, 0.679,
#   0.48 and Kp = 48, 60, 48 with Kd = 1.14, 1.7, 0.96. The ratios Kp/Kd ≈ 42.1, 35.3, 50 put
#   the PD zero Kd/(Kp·h + Kd) (eq. 4.10) at 0.826, 0.850, 0.800: on the ZOH models' poles
#   0.827 (joint 1) and 0.8 (joint 3). For joint 2 the thesis says it cancels 0.90312, which
#   its ratio 35.3 does not give (that would need Kp/Kd ≈ 21.5); the printed gains are kept.
# - pid: §4.1.2.2, the "best gains" after manual tuning (Fig 4.7a-b, 4.8a-c; peak errors on the
#   cubic spline 0.006, 0.011, 0.008 rad). Ti and Td are Ziegler-Nichols from the ultimate
#   periods Tp = 0.45, 0.55, 0.3 s (Ti = Tp/2, Td = Tp/8); Kg was lowered from 0.6·Kmax =
#   1200, 1500, 1200 V/rad (Kmax = 2000, 2500, 2000).

pd:
  kp: [84.0, 84.0, 84.0]        # V/rad
  kd: [1.995, 2.38, 1.68]       # V·s/rad

pid:
  kg: [800.0, 1000.0, 800.0]    # V/rad
  ti: [0.225, 0.275, 0.15]      # s
  td: [0.05625, 0.06875, 0.0375]  # s

# lead, lag, lag_lead: design specifications, not gains (§4.2.1.2, §4.2.2.2, §4.2.3.2,
# specification a; the lag-lead has only this one). Building the law designs D(z) on the joint's
# ZOH model in the w-plane (puma_dsp.design.frequency), meeting Kv and the phase margin exactly.
# corner_ratio: the new crossover over the lag's upper corner, eq. 4.24 (the thesis: 10, "one
# decade below"). Specification b (lead, lag): kv = 25, 15, 20 1/s, phase_margin_deg = 60
# (puma_dsp.laws.compensators.SPEC_B); for joint 3 it needs no network (K alone gives 61.2°).
lead:
  kv: [50.0, 30.0, 60.0]                # 1/s
  phase_margin_deg: [45.0, 45.0, 45.0]  # deg

lag:
  kv: [50.0, 30.0, 60.0]                # 1/s
  phase_margin_deg: [45.0, 45.0, 45.0]  # deg
  corner_ratio: [10.0, 10.0, 10.0]

lag_lead:
  kv: [50.0, 30.0, 60.0]                # 1/s
  phase_margin_deg: [45.0, 45.0, 45.0]  # deg
  corner_ratio: [10.0, 10.0, 10.0]

# optimal: §4.3.4, q = 1000, r = 0.001 on every joint (only q/r = 1e6 matters to eq. 4.46).
# kscale: the thesis reduced joint 2's K(z) gain "to 695" from its design's 836.32 to stop it
# oscillating; kscale = 695/836.32 carries that reduction over to our design (which does not
# oscillate at kscale = 1: standard-move peak error on joint 2 0.060 rad instead of 0.073).
optimal:
  q: [1000.0, 1000.0, 1000.0]     # 1/rad²
  r: [0.001, 0.001, 0.001]        # 1/V²
  kscale: [1.0, 0.831022, 1.0]   # 695/836.32

# monoreg: §4.4.1.3, "the optimal tuning parameters": alpha = 0.7, H = 10 on every joint.
monoreg:
  alpha: [0.7, 0.7, 0.7]          # per sample
  horizon: [10.0, 10.0, 10.0]     # samples

# output_feedback: §4.4.2.3, "the best tuning parameters": alpha = 0.95, H = 4. window: the
# least-squares line's length, not given in the thesis. 10 samples (50 ms): the standard move's
# peak errors change < 1 % from 2 to 40; longer lines overshoot the step more (1 % at 20, 8 % at
# 40), shorter ones pass more encoder noise into the fitted slope.
output_feedback:
  alpha: [0.95, 0.95, 0.95]       # per sample
  horizon: [4.0, 4.0, 4.0]        # samples
  window: [10.0, 10.0, 10.0]      # samples

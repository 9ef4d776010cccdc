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

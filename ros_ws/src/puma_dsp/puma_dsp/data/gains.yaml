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

# output_feedback: §4.4.2.3, "the best tuning parameters": alpha = 0.95, H = 4.
# compensation: 0, eq. 4.68-4.69 as derived (proportional control u = K·(Cp − y), K = 103/122/93
# V/rad): the law whose results §4.4.2.3 and §4.4.3 report (peak errors 0.2/0.3/0.25 rad, "poor
# static accuracy", payload totals 7.36 rad on joint 2). 1 is §4.4.2.1's least-squares line
# through the open-loop internal model's mismatch y − y_m: under gravity that mismatch ramps,
# its slope integrates and the static error goes to 0, which none of the thesis's figures show.
# window: the line's length (used with compensation 1 only), not given in the thesis. 10 samples
# (50 ms): the standard move's peak errors change < 1 % from 2 to 40; longer lines overshoot the
# step more (1 % at 20, 8 % at 40), shorter ones pass more encoder noise into the fitted slope.
output_feedback:
  alpha: [0.95, 0.95, 0.95]       # per sample
  horizon: [4.0, 4.0, 4.0]        # samples
  window: [10.0, 10.0, 10.0]      # samples
  compensation: [0.0, 0.0, 0.0]   # 0 = none (§4.4.2.3's law), 1 = least-squares line

# computed_torque: §6.2.1, the inverse of the arm + motor model (eq. 6.6) fed with the forward
# differences of the downloaded table (eq. 6.3-6.5). It has no gains: the empty mapping. Its
# internal model is the plant's parameter file (puma_description/data/puma560.yaml), scaled by the
# run's model variant (the mismatch scenario: gravity × 0.5, §6.2.4).
computed_torque: {}

# computed_torque_apd: §6.2.2-6.2.3, computed torque plus the adaptive PD of §5.2.1 as feedback
# (identified on the total input u_ff + u_fb): "μ is set to 0.99, P0 at 1,000", "a velocity
# error constant Kv of 0.4" (eq. 5.28 as printed, Kv·h: 80 1/s, Kp ≈ 1300/2300/1100 V/rad on
# the nominal models). The thesis states no learning period and no forcing term: 0, 0. Its
# alternative Kv = 0.6 (Fig 6.4) raises the standard move's peak errors here with plain RLS
# (joints 1 and 2 three- to fourfold) and lowers them slightly with the forcing term on; with
# either, half gravity (mismatch) still leaves ≈ 1e-3 rad on joint 2, the PD's ΔV/Kp.
computed_torque_apd:
  kv: [0.4, 0.4, 0.4]             # (Kv·h)
  mu: [0.99, 0.99, 0.99]
  p0: [1000.0, 1000.0, 1000.0]
  learning: [0.0, 0.0, 0.0]       # s
  forcing: [0.0, 0.0, 0.0]        # 0 = RLS, 1 = MRLS

# adaptive_pd: §5.2.1. kv is eq. 5.28's velocity constant as printed, (b1 + b0)(Kp·h + Kd)/h,
# dimensionless (= Kv[1/s]·h): the unit of chapter 6's Kv = 0.4 and 0.6 for the same algorithm.
# The thesis's "If K_V = 1/5" is read as written, 0.2 (40 1/s; Kp ≈ 653/1130/561 V/rad on the
# nominal models): 0.2, 0.4, 0.6 are one progression in one unit, and 0.2 gives static errors
# of the thesis's order on joints 1 and 3. Its peak errors (0.06/0.06/0.08 rad) would fit 0.05
# better (ours scale as 1/kv: 0.044/0.044/0.044 at 0.05, 0.011/0.019/0.011 at 0.2), but they
# depend on its unstated trajectory. mu: §5.2.2's 0.995 (§5.2.1 gives none). p0: 1000 (§5.1.1).
# learning: 0.25 s (the thesis has none for §5.2.1): RLS with P0 = 1000 fits its first few
# near-collinear samples exactly, so its early estimates mean nothing; 0.25 s on the θ0 design
# removes every fallback on the standard move. forcing: MRLS (eq. 5.10) on, so gravity on
# joint 2 is absorbed by the forcing term instead of bending (a1, a0, b1, b0) (without it joint
# 2's estimate reaches b1 + b0 < 0 and, elsewhere on the move, a Kp of 1.1e4 V/rad).
adaptive_pd:
  kv: [0.2, 0.2, 0.2]             # (Kv·h)
  mu: [0.995, 0.995, 0.995]
  p0: [1000.0, 1000.0, 1000.0]
  learning: [0.25, 0.25, 0.25]    # s
  forcing: [1.0, 1.0, 1.0]        # 0 = RLS, 1 = MRLS

# adaptive_pid, adaptive_pid_frozen: §5.2.2 ("μ = 0.995, P0 = 1,000"; C with two poles,
# c3 = c4 = 0). The thesis does not place the two poles: wn = 10 rad/s, zeta = 1 (z = 0.951,
# double) puts them where the fixed PID preset's dominant pair lies on the ZOH models
# (6.7-11.8 rad/s, ζ ≈ 0.85), so both PIDs are asked for the same speed. (wn = 30 gives about
# ten times smaller errors, with r0 ≈ 2.2e4 V/rad against the fixed PID's q0 = 9800.)
# learning: 1 s, the standard move's lift-off phase, on the design on θ0. forcing: on, as
# adaptive_pd. adaptive_pid_frozen is the self-tuning variant (Fig 5.7): designed once at the
# end of the learning period, identification off afterwards.
adaptive_pid:
  wn: [10.0, 10.0, 10.0]          # rad/s
  zeta: [1.0, 1.0, 1.0]
  mu: [0.995, 0.995, 0.995]
  p0: [1000.0, 1000.0, 1000.0]
  learning: [1.0, 1.0, 1.0]       # s
  forcing: [1.0, 1.0, 1.0]        # 0 = RLS, 1 = MRLS

adaptive_pid_frozen:
  wn: [10.0, 10.0, 10.0]          # rad/s
  zeta: [1.0, 1.0, 1.0]
  mu: [0.995, 0.995, 0.995]
  p0: [1000.0, 1000.0, 1000.0]
  learning: [1.0, 1.0, 1.0]       # s
  forcing: [1.0, 1.0, 1.0]        # 0 = RLS, 1 = MRLS

# str_explicit: §5.4.1. pole: the reference model's double pole; the thesis's Hm2(z) =
# 0.36 z/(z - 0.4)^2 (§5.4.1.2, its best: peak errors 0.006, 0.008, 0.012 rad; Hm1, pole 0.7,
# gave 0.027, 0.027, 0.043). mu, p0: the thesis states none for the STR; these are its
# adaptive PID's (§5.2.2.2: mu = 0.995, P0 = 1000; the standard move changes < 5 % for mu
# 0.98-1, P0 10-10000). forcing = 1: the MRLS forcing term (§5.1.2, eq. 5.10), which
# absorbs gravity; with plain RLS the brake release on joint 2 flips the estimated gain and
# the first 0.1 s chatter between the rails. cancel_radius: the design cancels B's zero (as
# eq. 5.81 does) only when it is well damped, |b| < 0.5 (the 2nd-order fit of our joints puts
# it near -4.4, where the printed design would make R unstable, so the zero is kept with a
# dead-beat observer pole, observer_pole = 0; 0.3-0.8 change the standard move < 10 %).
str_explicit:
  pole: [0.4, 0.4, 0.4]               # per sample (Hm2)
  observer_pole: [0.0, 0.0, 0.0]      # per sample
  cancel_radius: [0.5, 0.5, 0.5]
  mu: [0.995, 0.995, 0.995]
  p0: [1000.0, 1000.0, 1000.0]
  forcing: [1.0, 1.0, 1.0]            # 1 = MRLS, 0 = RLS

# str_implicit: §5.4.2.2 uses Hm1 (pole 0.7; peak errors 0.1, 0.1, 0.013 rad) and says Hm2
# makes joint 2 lose the path (ours chatters between the rails with 0.4). mu, p0, forcing as
# str_explicit. pole_radius: an identified controller is used only if its pole -r1/r0 is
# inside 0.95 (nearer the unit circle it rings at the Nyquist rate, decaying < 5 % a sample);
# on our joints the identified R is mostly non-minimum-phase and the law keeps its last good
# controller most of the time (reported in its fault).
str_implicit:
  pole: [0.7, 0.7, 0.7]               # per sample (Hm1)
  pole_radius: [0.95, 0.95, 0.95]
  mu: [0.995, 0.995, 0.995]
  p0: [1000.0, 1000.0, 1000.0]
  forcing: [1.0, 1.0, 1.0]            # 1 = MRLS, 0 = RLS

# mrac: §5.3.3, Tests 1-2: reference model 200/((s + 10)(s + 20)) (a_m = 0.005 s², b_m = 0.15 s),
# alpha = beta = 1e-5, d0 = 1, d1 = 10, d2 = 0, and the "optimal initial values" Kp = 500, 500,
# 600 V/rad, Kd = 30, 60, 10 V·s/rad. (Test 3: pole1 = 30.) The thesis gives no units for alpha
# and beta; in ours (rad, V, s) 1e-5 moves the gains by < 0.1 % over the standard move, so the
# law behaves as its initial PD there (on a ±0.2 rad square wave beta ≈ 1e-2 s/rad² makes Kd
# converge within a minute). Not from the thesis, the range the adaptation must stay in:
# kp_min = the lowest Kp the thesis uses (§4.1.1.2's first PD set; model following needs about
# 97, 295, 73 V/rad); kp_max = its §4.1.2.2 Kmax (below our ZOH models' P-only ultimate gains
# 3027, 5192, 2607 V/rad); kd_max ≈ half the Kd at which the ZOH loop with Kp = 500 loses
# stability (129, 391, 97 V·s/rad). Kd ≥ 0 always.
mrac:
  pole1: [10.0, 10.0, 10.0]       # 1/s
  pole2: [20.0, 20.0, 20.0]       # 1/s
  alpha: [1.0e-5, 1.0e-5, 1.0e-5] # s³/rad²
  beta: [1.0e-5, 1.0e-5, 1.0e-5]  # s/rad²
  d0: [1.0, 1.0, 1.0]
  d1: [10.0, 10.0, 10.0]          # s
  d2: [0.0, 0.0, 0.0]             # s²
  kp: [500.0, 500.0, 600.0]       # V/rad, initial
  kd: [30.0, 60.0, 10.0]          # V·s/rad, initial
  kp_min: [24.0, 24.0, 24.0]        # V/rad
  kp_max: [2000.0, 2500.0, 2000.0]  # V/rad
  kd_max: [60.0, 180.0, 45.0]       # V·s/rad

# adaptive_monoreg: §5.5.1.2. The thesis ran alpha = 0.85 with H = 10, 10, 5 (peak errors 0.016,
# 0.014, 0.022 rad), then alpha = 0.1 ("a further improvement", 0.01, 0.01, 0.018, the figures its
# conclusion §5.5.4 quotes), at the price of "some oscillation in the voltage"; the latter is the
# preset. order 2: §5.5.1.1 identifies a second-order model. p0 = 1000: §5.1.1. forgetting: the
# mu that eq. 5.9's schedule rises to from 0.95; the thesis's 1 keeps the mean of the whole move,
# so the MRLS offset (gravity) lags the pose: 0.99 (a memory of ~100 samples, 0.5 s, inside
# §5.1.1's 0.95-1 range) cuts joint 2's static error on the standard move from 1.5e-4 to 8e-7 rad.
adaptive_monoreg:
  alpha: [0.1, 0.1, 0.1]          # per sample
  horizon: [10.0, 10.0, 5.0]      # samples
  order: [2.0, 2.0, 2.0]
  p0: [1000.0, 1000.0, 1000.0]
  forgetting: [0.99, 0.99, 0.99]

# gain_scheduled: §5.5.2, Table 5.2's alpha and H over the trajectory time (the rows are in
# puma_dsp/data/monoreg_schedule.yaml). duration: the trajectory time T the table's percentages
# are of, here the standard scenario's 4 s move (the thesis does not state its trajectory's).
gain_scheduled:
  duration: [4.0, 4.0, 4.0]       # s

# adaptive_output_feedback: §5.5.3.2, alpha = 0.97 ("a value for alpha = 0.97, or greater, is
# required"; at 0.95 the standard move's peak errors grow to 0.56, 0.38 rad on joints 1-2, at 0.9
# the design on joint 2's nominal model is unstable and the law refuses it: without mismatch the
# H = 4 law is u = K·(Cp − y), K = −alpha·σ(alpha)/δ(1), positive only for alpha above the model's
# slow pole, 0.827, 0.903, 0.801), H = 4 (eq. 5.91), order 3 (eq. 5.91's b1-b3, a1-a3).
# window: as output_feedback. p0, forgetting: as adaptive_monoreg.
adaptive_output_feedback:
  alpha: [0.97, 0.97, 0.97]       # per sample
  horizon: [4.0, 4.0, 4.0]        # samples
  window: [10.0, 10.0, 10.0]      # samples
  order: [3.0, 3.0, 3.0]
  p0: [1000.0, 1000.0, 1000.0]
  forgetting: [0.99, 0.99, 0.99]

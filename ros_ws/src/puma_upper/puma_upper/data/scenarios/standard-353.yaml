# As standard, with the 3-5-3 planner (same knots and times).
name: standard-353
summary: "as standard, 3-5-3 planner"
planner: "353"                # trajectory planner: 434 | 353 | 5cubic (thesis §3.2) | step
q0: [0.0, 0.0, 0.0]           # rad, joints 1-3: at rest at t = 0, brakes released at 0
qf: [1.0, -1.0, 1.0]          # rad, joints 1-3 at the end of the move
duration: 4.0                 # s, q0 -> qf
lift_off:                     # the lift-off knot:
  displacement: 0.1           #   1, fraction of each joint's displacement q0 -> qf (10 %)
  time: 0.25                  #   1, fraction of the duration (reached at 1 s)
set_down:                     # the set-down knot:
  displacement: 0.9           #   1, fraction of each joint's displacement (90 %)
  time: 0.75                  #   1, fraction of the duration (reached at 3 s)
run_length: 6.0               # s, the move then qf held for 2 s
h: 0.005                      # s, sampling step (200 Hz, thesis §2.3)
voltage_limit: 40.0           # V, motor voltage limit (±)
model_gravity_scale: 1.0      # 1, gravity factor of the law's internal model
metrics: [peak, static, rms, total]  # peak |e| rad, static |e| rad, RMS e rad, e_total rad·s

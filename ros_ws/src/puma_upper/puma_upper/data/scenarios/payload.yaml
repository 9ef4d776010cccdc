# As standard, with a point mass (the PUMA 560's rated payload) added at the wrist centre (end
# of link 3) during the run: thesis ch. 7's varying-load test. Its metric is e_total of the
# error the payload adds (run with payload minus run without), per joint. The laws' internal
# models are told of the load when it is added (computed torque, §6.2: "load variation can be
# accounted for, as long as the load variation is known"); payload-unknown.yaml is the same
# load kept from them.
name: payload
summary: "as standard, 2.5 kg at the wrist centre from t = 3 s"
planner: 5cubic               # trajectory planner: 434 | 353 | 5cubic (thesis §3.2) | step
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
payload:                      # a point mass at the wrist centre (end of link 3):
  mass: 2.5                   #   kg
  time: 3.0                   #   s after the start of the run
model_payload: true           # the law's internal model is told of the payload when it is added
metrics: [added_total]        # e_total of the added error, rad·s

# A constant setpoint from rest at q0 (a step), held for the whole run: static error at the
# end, overshoot and 2 % settling time.
name: setpoint
summary: "step to (0.5,-0.5,0.5) rad from rest at 0, 3 s"
planner: step                 # trajectory planner: 434 | 353 | 5cubic (thesis §3.2) | step
q0: [0.0, 0.0, 0.0]           # rad, joints 1-3: at rest at t = 0, brakes released at 0
qf: [0.5, -0.5, 0.5]          # rad, joints 1-3: the setpoint, from t = 0
run_length: 3.0               # s
h: 0.005                      # s, sampling step (200 Hz, thesis §2.3)
voltage_limit: 40.0           # V, motor voltage limit (±)
model_gravity_scale: 1.0      # 1, gravity factor of the law's internal model
metrics: [static, overshoot, settling_2pct]  # static |e| rad, overshoot rad, 2 % settling s

# Parameters of the DSP node (puma_dsp.nodes.dsp, console script puma_dsp), with their
# defaults (SI units); gains.* are the pid law's presets (another law brings its own keys).
# Use: puma_dsp --ros-args --params-file config/dsp.yaml -r __node:=dsp1
# Read-only parameters are fixed at startup; the others can be set while the node runs.
dsp1:
  ros__parameters:
    # pid gain kg (SI units)
    gains.kg: 800.0
    # pid gain td (SI units)
    gains.td: 0.05625
    # pid gain ti (SI units)
    gains.ti: 0.225
    # sample period (s) (read-only)
    h: 0.005
    # home at startup (else counters preset)
    homing: false
    # s of the approach to the start
    homing_approach_s: 2.0
    # s allowed for homing
    homing_budget_s: 2.0
    # search speed (motor rev/s)
    homing_speed_rev_s: 1.0
    # law output NaN from (s); <0 off (read-only)
    inject_nan_at: -1.0
    # joint 1..3 (read-only)
    joint: 1
    # control law: a registry name (puma_dsp.laws.law_names(); the README's law table)
    law: "pid"
    # answer each stamped sample as it arrives (simulated time); false: a timer every h (read-only)
    lockstep: false
    # SCHED_FIFO priority of every thread in a lockstep run (1..99; 0 = off) (read-only)
    lockstep_priority: 0
    # gravity factor of the law's internal model (mismatch: 0.5) (read-only)
    model_gravity_scale: 1.0
    # a known load (kg at the wrist centre) the law's internal model is told of (read-only)
    model_payload_kg: 0.0
    # s on the loop's clock from which the law knows model_payload_kg (< 0: never) (read-only)
    model_payload_time: -1.0
    # largest |error| in a move (rad), 0 off (read-only)
    path_tolerance: 0.0
    # roles taking part in the run
    roles: ["plant", "board", "dsp1", "dsp2", "dsp3", "upper"]
    # s on the rail before it is reported (read-only)
    saturation_s: 0.5
    # periods without counts before 0 V (wall time) (read-only)
    sensor_timeout_periods: 3
    # SCHED_FIFO priority of every thread in wall time (1..99; 0 = off) (read-only)
    thread_priority: 50
    # first reply only once a move is downloaded (false: hold where the joint is)
    wait_for_setpoints: false

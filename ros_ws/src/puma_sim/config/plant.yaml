# Parameters of the plant node (puma_sim.nodes.plant, console script puma_plant), with their
# defaults (SI units). Use: puma_plant --ros-args --params-file config/plant.yaml
# Read-only parameters are fixed at startup; the others can be set while the node runs.
plant:
  ros__parameters:
    # lockstep: /clock messages per simulated s (the step rate 1/h divided by a whole number)
    # (read-only)
    clock_hz: 50.0
    # end the process 1 s (wall) after the run has finished (read-only)
    exit_when_finished: false
    # integration and publishing step (s) (read-only)
    h: 0.005
    # steps of the run after the first brake release (0 = for as long as the node runs)
    last_step: 0
    # own /clock and step on replies
    lockstep: false
    # SCHED_FIFO priority of every thread in a lockstep run (1..99; 0 = off) (read-only)
    lockstep_priority: 0
    # scheduled payload (kg)
    payload_mass: 0.0
    # when it is added (s; <0 never)
    payload_time: -1.0
    # friction factor of the arm's model (read-only)
    plant_friction_scale: 1.0
    # gravity factor of the arm's model (read-only)
    plant_gravity_scale: 1.0
    # inertia factor of the arm's model (read-only)
    plant_inertia_scale: 1.0
    # lockstep: most simulated s per wall s (1.0 = real time; 0 = as fast as the loop goes)
    # (read-only)
    rate: 0.0
    # wall s before a wait for volts is reported
    reply_timeout_s: 2.0
    # wall s without volts before a step repeats (lockstep: a reply lost on the buses)
    retry_period_s: 0.05
    # roles taking part in the run
    roles: ["plant", "board", "dsp1", "dsp2", "dsp3", "upper"]
    # wall s before that wait is an ERROR
    stall_timeout_s: 20.0
    # arm at rest here at t = 0 (rad)
    start_q: [0.0, 0.0, 0.0]
    # SCHED_FIFO priority of every thread in wall time (1..99; 0 = off) (read-only)
    thread_priority: 60

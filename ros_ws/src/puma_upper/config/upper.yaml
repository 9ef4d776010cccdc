# Parameters of the upper-level node (puma_upper.nodes.upper, console script puma_upper), with
# their defaults. Use: puma_upper --ros-args --params-file config/upper.yaml
upper:
  ros__parameters:
    # Scenario planned and downloaded at startup: a built-in name (standard, standard-434,
    # standard-353, payload, setpoint, mismatch) or the path of a scenario file (*.yaml, read at
    # startup: a bad file refuses to start); empty = wait for goals on /upper/goal and
    # /upper/goal_pose.
    scenario: ""
    # Planner of goals: "434", "353" or "5cubic" (a scenario brings its own).
    method: "5cubic"
    # Sampling step of the setpoint table, s (> 0, a whole number of ns; the DSPs' period).
    h: 0.005
    # s (>= 0) from the node clock's now to the start of a goal stamped 0 or of the scenario.
    start_delay: 0.0
    # s (>= 0) the table holds the final knot after a goal's move (a scenario: its run length).
    hold_time: 2.0
    # Publish true on /board/brake_release (latched) once the arm is ready: every DSP listens
    # (and the recorder is ready, if the run has one); with a scenario, after its download.
    release_brakes: true
    # Largest distance, rad per joint (>= 0), of a goal's first point from the arm's position
    # on /joint_states; a goal further off is rejected. 0 = unchecked.
    start_tolerance: 0.05
    # Per-joint limits, rad/s and rad/s² (three values > 0); [] = no check. Goals that exceed
    # them are rejected; a pose goal with move time 0 is timed from them.
    max_velocity: []
    max_acceleration: []
    # What a serious fault of the plant, board or a DSP (a joint out of its path tolerance, a
    # watchdog trip) does to the arm: "hold" (an empty trajectory: every joint holds where it
    # is) or "brake" (the brakes are applied).
    abort_action: "hold"

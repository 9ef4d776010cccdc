# Parameters of the interface-board node (puma_sim.nodes.board, console script puma_board), with their
# defaults (SI units). Use: puma_board --ros-args --params-file config/board.yaml
# Read-only parameters are fixed at startup; the others can be set while the node runs.
board:
  ros__parameters:
    # pot noise, ±LSB (read-only)
    inject_adc_noise_lsb: 0
    # P(a DSP's reply is lost), joints 1-3 (read-only)
    inject_drop_dac: [0.0, 0.0, 0.0]
    # P(a joint's sample is lost), joints 1-3 (read-only)
    inject_drop_encoder: [0.0, 0.0, 0.0]
    # sample delay (s), joints 1-3 (read-only)
    inject_encoder_delay_s: [0.0, 0.0, 0.0]
    # seed of the injected faults (read-only)
    inject_seed: 0
    # reply to each stamped step
    lockstep: false
    # SCHED_FIFO priority of every thread in a lockstep run (1..99; 0 = off) (read-only)
    lockstep_priority: 0
    # counter words at power-on
    power_on_words: [0, 0, 0]
    # counters preset (count 0 at q = 0)
    preset: true
    # wall s before a DSP reply counts as missed
    reply_timeout_s: 0.5
    # roles taking part in the run
    roles: ["plant", "board", "dsp1", "dsp2", "dsp3", "upper"]
    # arm's true start (rad)
    start_q: [0.0, 0.0, 0.0]
    # SCHED_FIFO priority of every thread in wall time (1..99; 0 = off) (read-only)
    thread_priority: 60
    # missed periods before 0 V and the brakes (the card's 3; more on a host that is not real-time) (read-only)
    watchdog_periods: 3

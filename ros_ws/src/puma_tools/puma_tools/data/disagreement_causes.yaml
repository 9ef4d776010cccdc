# Why a grade of ours differs from the thesis's Table 7.2 (Gibbs 1991), by class:
#   a  our implementation: a choice of ours the thesis's text does not force
#   b  grading interpretation: how a figure becomes a grade where Table 7.1 gives no figure
#   c  a physical or model difference the text cannot settle (its trajectory, poses, start-up
#      and simulator details are not stated)
#   d  a thesis error: its grade contradicts its own printed figures or text
# `defaults` holds each criterion's class where no law-specific analysis has been made (the
# performance criteria default to c, the judged ones to b); `laws` the analysed cases, law →
# criterion → {cause, reason}, each reason naming the thesis passage it rests on.
defaults:
  design:
    cause: b
    reason: "the design grade is the thesis's own judgement, taken as printed"
  computation:
    cause: b
    reason: "the thesis judged the arithmetic by eye (§7.1); ours grades an operation count
      (law_operations.yaml) on fixed bands"
  transient:
    cause: c
    reason: "the thesis never states its standard trajectory (ch. 7), so only magnitudes compare"
  static:
    cause: c
    reason: "joint 2's gravity droop depends on the final pose, which the thesis does not state"
  payload:
    cause: c
    reason: "the payload run's error after the load depends on the trajectory, the pose and the
      moment the load is added, none stated in §7.2; its printed totals are on median about a third
      of ours, so its sum ran over another window or scale (the report gives both readings)"
  robustness:
    cause: b
    reason: "the thesis judged robustness without figures (§7.1); ours is a sweep factor of the
      tuning parameters up to instability"
laws:
  computed_torque:
    static:
      cause: d
      reason: "§6.2.3 prints static errors 4.9e-5 / 1.5e-4 / 1.2e-5 rad, grade 3 by Table 7.1's
        joint-1 band (≤ 1e-5 for grade 2), yet Table 7.2 grades 2; ours (1.0e-4 / 5.3e-3 /
        5.3e-5) starts the motor current at 0 A, not at the holding current the model assumes,
        and joint 2's open loop drifts from that start (an implementation choice, a)"
    payload:
      cause: c
      reason: "told of the load (§6.2), the open-loop feedforward still meets the step in load
        through the motor's current lag and joint 2's open loop under gravity; the thesis's
        0.0149 / 0.213 / 0.0189 rad do not say when or how its load was added"
  lead:
    robustness:
      cause: b
      reason: "the sweep scales the phase margin with the gain, and 45° × 1.5 is beyond what one
        lead section gives; the thesis calls the specifications' range wide (§7.1) without a
        figure"
  lag:
    robustness:
      cause: b
      reason: "the sweep scales the phase margin, and 45° × 2 = 90° cannot be designed for; the
        thesis's 'wide allowable range' (§7.1) has no figure"
  lag_lead:
    robustness:
      cause: b
      reason: "the sweep scales the phase margin, and 45° × 2 = 90° cannot be designed for; the
        thesis's 'wide allowable range' (§7.1) has no figure"
  gain_scheduled:
    computation:
      cause: a
      reason: "each row of Table 5.2 is designed once, when the law is built, so a sample is the
        13-operation difference equation; the thesis evaluated A^H and the schedule each sample
        (Table 7.2's reason)"
  mrac:
    computation:
      cause: b
      reason: "the thesis counts two differential equations per sample (§5.3); as difference
        equations (the 2-state reference model, the Kp and Kd updates) they are 37 operations,
        under our 100 edge and among the fixed laws (output feedback 46)"
  adaptive_output_feedback:
    computation:
      cause: b
      reason: "the thesis calls it very simple, fixed and adaptive alike (§7.2); its RLS on six
        parameters (266 operations) and a redesign each sample make 429, over our 100 edge with
        every other law that estimates"

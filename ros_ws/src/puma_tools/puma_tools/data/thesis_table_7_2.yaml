# The thesis's evaluation of its 18 control algorithms (Gibbs 1991, chapter 7), mapped to the
# law registry's names (puma_dsp.laws.law_names()). Loaded by puma_tools.evaluation.thesis.
#
# Source: Table 7.2 "Performance Table" (grades 1-4 per criterion, total points, and the
# bracketed number that orders rows on equal points), the payload totals printed in §7.2 with
# their grades, and §7.2's reasons for the design-, computation- and robustness grades. The OCR'd
# table was read cell by cell; every row's points follow from its grades by Table 7.1's key
# (tests/test_evaluation_grading.py checks all 18).
#
# Fields per row:
#   thesis_label  the row's name in Table 7.2 (section 1: fixed parameter, 2: adaptive,
#                 3: computed torque; "Pred1" of section 1 is the fixed Monoreg, §4.4.1)
#   grades        design, computation, transient, static, payload, robustness (1 = best)
#   points        Table 7.2's printed total; tiebreak: the bracketed number (null: none)
#   payload_totals  e_total per joint 1-3 of the varying-load test as printed in §7.2 (MRAC's
#                 digits are lost in the scan: null)
#   peak_rad      the standard-trajectory peak errors of chapter 4's text (fixed laws only;
#                 as quoted in docs/laws.md), null where not printed
#   design, computation, robustness   the thesis's reason for that grade (§7.2)
#
# extra: registered laws that are not rows of Table 7.2, with our design grade and reason.

rows:
  pd:
    thesis_label: "PD (fixed)"
    table_section: 1
    grades: {design: 3, computation: 3, transient: 3, static: 3, payload: 4, robustness: 2}
    points: 15
    tiebreak: null
    payload_totals: [0.829, 6.7, 0.721]
    peak_rad: [0.12, 0.19, 0.12]
    design: "relatively easily designed: only two gains to evaluate (grade 3)"
    computation: "a fixed difference equation (grade 3)"
    robustness: "the gains can be changed without instability occurring immediately (grade 2)"
  pid:
    thesis_label: "PID (fixed)"
    table_section: 1
    grades: {design: 3, computation: 3, transient: 2, static: 1, payload: 1, robustness: 2}
    points: 31
    tiebreak: null
    payload_totals: [0.066, 0.148, 0.0434]
    peak_rad: [0.006, 0.011, 0.008]
    design: "relatively easily designed: only three gains to evaluate (grade 3)"
    computation: "a fixed difference equation (grade 3)"
    robustness: "grade 2; slightly less robust than PD because of the integrator in the loop"
  lead:
    thesis_label: "Lead"
    table_section: 1
    grades: {design: 2, computation: 3, transient: 2, static: 3, payload: 3, robustness: 2}
    points: 17
    tiebreak: 1
    payload_totals: [0.347, 3.35, 0.189]
    peak_rad: [0.024, 0.042, 0.024]
    design: "a fairly complex (w-plane frequency-response) design procedure (grade 2)"
    computation: "the control equation is a simple difference equation (grade 3)"
    robustness: "medium (grade 2): the design specifications have a wide allowable range"
  lag:
    thesis_label: "Lag"
    table_section: 1
    grades: {design: 2, computation: 3, transient: 2, static: 3, payload: 3, robustness: 2}
    points: 17
    tiebreak: 3
    payload_totals: [0.287, 1.77, 0.273]
    peak_rad: [0.03, 0.06, 0.03]
    design: "a fairly complex (w-plane frequency-response) design procedure (grade 2)"
    computation: "the control equation is a simple difference equation (grade 3)"
    robustness: "medium (grade 2): the design specifications have a wide allowable range"
  lag_lead:
    thesis_label: "Lag-Lead"
    table_section: 1
    grades: {design: 2, computation: 3, transient: 2, static: 3, payload: 3, robustness: 2}
    points: 17
    tiebreak: 2
    payload_totals: [0.182, 2.45, 0.199]
    peak_rad: [0.035, 0.075, 0.03]
    design: "a fairly complex (w-plane frequency-response) design procedure (grade 2)"
    computation: "the control equation is a simple difference equation (grade 3)"
    robustness: "medium (grade 2): the design specifications have a wide allowable range"
  optimal:
    thesis_label: "Optimal"
    table_section: 1
    grades: {design: 1, computation: 3, transient: 3, static: 3, payload: 4, robustness: 1}
    points: 13
    tiebreak: 1
    payload_totals: [0.84, 7.36, 1.149]
    peak_rad: [0.2, 0.12, 0.1]
    design: "complex (grade 1): the controller comes from minimising a cost function"
    computation: "only a difference equation, very simple to implement (grade 3)"
    robustness: "very robust (grade 1): the choice of the weights r and q is wide"
  monoreg:
    thesis_label: "Pred1 (fixed Monoreg)"
    table_section: 1
    grades: {design: 2, computation: 3, transient: 2, static: 2, payload: 1, robustness: 1}
    points: 28
    tiebreak: null
    payload_totals: [0.212, 0.317, 0.329]
    peak_rad: [0.03, 0.03, 0.05]
    design: "medium complexity (grade 2): a state-space prediction over a horizon"
    computation: "A^H is calculated off-line once, before the loop runs (grade 3)"
    robustness: "robust (grade 1): almost all values of the tuning parameters are stable"
  output_feedback:
    thesis_label: "Pred2 (fixed output feedback)"
    table_section: 1
    grades: {design: 3, computation: 3, transient: 3, static: 3, payload: 4, robustness: 3}
    points: 13
    tiebreak: 3
    payload_totals: [1.582, 7.36, 1.566]
    peak_rad: [0.2, 0.3, 0.25]
    design: "a very simple design procedure (grade 3): inverse models and alpha, H"
    computation: "very simple to implement (grade 3)"
    robustness: "not very robust (grade 3): alpha must stay above 0.97 or it goes unstable"
  adaptive_pd:
    thesis_label: "PD (adaptive)"
    table_section: 2
    grades: {design: 3, computation: 2, transient: 2, static: 2, payload: 2, robustness: 2}
    points: 23
    tiebreak: 2
    payload_totals: [0.0868, 0.735, 0.11]
    peak_rad: null
    design: "relatively easily designed: only two gains to evaluate (grade 3)"
    computation: "more complex than the fixed PD: parameter estimation each sample (grade 2)"
    robustness: "grade 2, as long as constraints are placed on the parameter estimates"
  adaptive_pid:
    thesis_label: "PID (adaptive)"
    table_section: 2
    grades: {design: 3, computation: 2, transient: 2, static: 1, payload: 1, robustness: 2}
    points: 29
    tiebreak: 2
    payload_totals: [0.107, 0.285, 0.35]
    peak_rad: null
    design: "relatively easily designed: only three gains to evaluate (grade 3)"
    computation: "more complex than the fixed PID: parameter estimation each sample (grade 2)"
    robustness: "grade 2, as long as constraints are placed on the parameter estimates"
  mrac:
    thesis_label: "MRAC"
    table_section: 2
    grades: {design: 1, computation: 2, transient: 3, static: 2, payload: 2, robustness: 1}
    points: 18
    tiebreak: null
    payload_totals: null
    peak_rad: null
    design: "a very complicated design procedure (grade 1): hyperstability, Popov's inequality"
    computation: "the loop solves two differential equations each sample (grade 2)"
    robustness: "very robust (grade 1): the adaptation constants can be widely varied"
  str_explicit:
    thesis_label: "STR1 (explicit)"
    table_section: 2
    grades: {design: 2, computation: 2, transient: 2, static: 2, payload: 1, robustness: 2}
    points: 24
    tiebreak: null
    payload_totals: [0.0576, 0.209, 0.1136]
    peak_rad: null
    design: "a diophantine equation and five controller parameters to evaluate (grade 2)"
    computation: "estimation and the controller design each sample (grade 2)"
    robustness: "fairly robust (grade 2): faster reference models do not cause instability"
  str_implicit:
    thesis_label: "STR2 (implicit)"
    table_section: 2
    grades: {design: 2, computation: 2, transient: 3, static: 2, payload: 3, robustness: 3}
    points: 13
    tiebreak: 2
    payload_totals: [0.287, 2.86, 0.441]
    peak_rad: null
    design: "a diophantine equation and five controller parameters to evaluate (grade 2)"
    computation: "estimation of the controller parameters each sample (grade 2)"
    robustness: "not very flexible (grade 3): a faster reference model gives bad results"
  adaptive_monoreg:
    thesis_label: "Pred1 (adaptive Monoreg)"
    table_section: 2
    grades: {design: 2, computation: 2, transient: 2, static: 2, payload: 2, robustness: 1}
    points: 23
    tiebreak: 1
    payload_totals: [0.444, 0.81, 0.702]
    peak_rad: null
    design: "the same design complexity as the fixed Monoreg (grade 2)"
    computation: "A^H evaluated each sample, as well as the parameter estimation (grade 2)"
    robustness: "robust (grade 1): almost all values of the tuning parameters are stable"
  gain_scheduled:
    thesis_label: "Pred2 (adaptive: gain-scheduled)"
    table_section: 2
    grades: {design: 2, computation: 2, transient: 2, static: 2, payload: 1, robustness: 1}
    points: 26
    tiebreak: null
    payload_totals: [0.125, 0.35, 0.103]
    peak_rad: null
    design: "a Monoreg law with a schedule of tuning parameters (grade 2, Table 7.2)"
    computation: "A^H and the schedule evaluated each sample (grade 2)"
    robustness: "robust (grade 1): almost all values of the tuning parameters are stable"
  adaptive_output_feedback:
    thesis_label: "Pred3 (adaptive output feedback)"
    table_section: 2
    grades: {design: 3, computation: 3, transient: 3, static: 3, payload: 4, robustness: 3}
    points: 13
    tiebreak: 4
    payload_totals: [31.6, 11.3, 3.9]
    peak_rad: null
    design: "the same very simple design as the fixed output feedback (grade 3)"
    computation: "very simple to implement, fixed and adaptive alike (grade 3)"
    robustness: "not very robust (grade 3): alpha must stay above 0.97 or it goes unstable"
  computed_torque:
    thesis_label: "Com-Tor1 (feedforward)"
    table_section: 3
    grades: {design: 2, computation: 2, transient: 1, static: 2, payload: 1, robustness: 1}
    points: 29
    tiebreak: 1
    payload_totals: [0.0149, 0.213, 0.0189]
    peak_rad: null
    design: "an inverse model of the arm and motors (grade 2)"
    computation: "the inverse dynamics each sample (grade 2)"
    robustness: "very robust (grade 1): Euler approximations of the derivatives suffice"
  computed_torque_apd:
    thesis_label: "Com-Tor2 (with adaptive PD)"
    table_section: 3
    grades: {design: 2, computation: 2, transient: 1, static: 1, payload: 1, robustness: 1}
    points: 32
    tiebreak: null
    payload_totals: [0.0413, 0.0497, 0.0836]
    peak_rad: null
    design: "an inverse model of the arm and motors plus the adaptive PD layer (grade 2)"
    computation: "the inverse dynamics and the estimation each sample (grade 2)"
    robustness: "very robust (grade 1): Euler approximations of the derivatives suffice"

extra:
  adaptive_pid_frozen:
    design_grade: 3
    design: "as the adaptive PID (grade 3): three gains from the learnt model, then frozen"

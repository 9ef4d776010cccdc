# The gain-scheduled Monoreg law's tuning over the trajectory time (law gain_scheduled).
#
# Source: Gibbs 1991, §5.5.2.1, Table 5.2 "The Tuning Parameter Variations": "First 32%" of the
# trajectory time alpha = 0.1, H = 3; "Next 18%" 0.25, 5; "Next 14%" 0.4, 7; "Next 16%" 0.6, 10;
# "Next 16%" 0.75, 15; "Final 4%" 0.9, 20 (the OCR reads 0 1, 0 25, 04, 06, 0 75, 09). The
# fastest tuning comes first, for a low peak error; it is slowed as the set-down point nears.
#
# share: the fraction of the trajectory time the row lasts, in order (the shares add up to 1);
# alpha: the reference trajectory's decay per sample; horizon: H in samples. The law turns the
# shares into sample counts with its `duration` gain (puma_dsp.laws.adaptive_predictive).
source: Gibbs 1991, Table 5.2 (§5.5.2.1)
rows:
  - {share: 0.32, alpha: 0.1, horizon: 3}
  - {share: 0.18, alpha: 0.25, horizon: 5}
  - {share: 0.14, alpha: 0.4, horizon: 7}
  - {share: 0.16, alpha: 0.6, horizon: 10}
  - {share: 0.16, alpha: 0.75, horizon: 15}
  - {share: 0.04, alpha: 0.9, horizon: 20}

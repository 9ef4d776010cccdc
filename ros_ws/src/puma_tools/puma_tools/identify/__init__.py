"""Identifying the arm (thesis §5.1.5, §8.4-8.5): plain modules, no rclpy.

- :mod:`~puma_tools.identify.experiment`: the PRBS excitation experiment on the plant (small
  and large motions, hardware words or ideal sensors) → per-joint samples (y, u).
- :mod:`~puma_tools.identify.from_recording`: the same samples from a recording's counter and
  DAC words, or from the offline loop in memory.
- :mod:`~puma_tools.identify.estimate`: RLS with the variable forgetting factor per joint,
  the parameter histories, poles and zeros, and their dependence on position.
- :mod:`~puma_tools.identify.reference`: what the identification should find (eq. 2.33's
  linear models and the plant linearised at a configuration).
- :mod:`~puma_tools.identify.model`: the time-varying identified model as a plant for the
  offline loop (§8.5), :func:`~puma_tools.identify.model.run_on_identified`.
- :mod:`~puma_tools.identify.report`: figures (Figs 8.6-8.13), Markdown summary, JSON.
"""

from puma_tools.identify.errors import IdentifyError
from puma_tools.identify.estimate import EstimateSettings, JointEstimate, estimate
from puma_tools.identify.experiment import Experiment, JointSamples, experiment, run_experiment
from puma_tools.identify.from_recording import recording_samples, run_samples
from puma_tools.identify.model import (
    IdentifiedModel,
    IdentifiedPlant,
    identified_model,
    run_on_identified,
)

__all__ = [
    "EstimateSettings", "Experiment", "IdentifiedModel", "IdentifiedPlant", "IdentifyError",
    "JointEstimate", "JointSamples", "estimate", "experiment", "identified_model",
    "recording_samples",
    "run_experiment", "run_on_identified", "run_samples",
]

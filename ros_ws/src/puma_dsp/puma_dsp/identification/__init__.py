"""Recursive identification of the joints' discrete models (thesis §5.1): no ROS, no clock.

:mod:`~puma_dsp.identification.rls` holds the estimator every adaptive law runs on;
:mod:`~puma_dsp.identification.models` the model structures of §5.1.1-5.1.4 (RLS, MRLS, ELS,
NLS) as estimators fed raw samples, and the poles/zero/gain of a 2nd-order estimate;
:mod:`~puma_dsp.identification.prbs` the excitation signal of §5.1.5.
"""

from puma_dsp.identification.models import ArxEstimator, SecondOrder, second_order
from puma_dsp.identification.prbs import Prbs
from puma_dsp.identification.rls import Forgetting, Rls, RlsHealth, RlsSettings

__all__ = [
    "ArxEstimator", "Forgetting", "Prbs", "Rls", "RlsHealth", "RlsSettings", "SecondOrder",
    "second_order",
]

"""Recursive identification of the joints' discrete models (thesis §5.1): no ROS, no clock.

:mod:`~puma_dsp.identification.rls` holds the estimator every adaptive law runs on.
"""

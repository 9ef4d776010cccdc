"""Design procedures for the fixed control laws (thesis chapter 4): plain Python, no ROS.

Each module designs one family on the linear joint models (:mod:`puma_description.linear`), e.g.
:mod:`puma_dsp.design.frequency`: the lead, lag and lag-lead compensators of §4.2 by Bode
design in the w-plane, returned as z-domain coefficients.
"""

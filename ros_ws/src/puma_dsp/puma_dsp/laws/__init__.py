"""Per-joint control laws (thesis chapters 4-6): plain Python, no ROS, no clock, no logging.

Every law follows :class:`ControlLaw`: built from validated gains with a fixed sampling interval
h, ``reset()`` to the zero state, ``step(measurement, reference) -> volts``. Build one by name
with :func:`make_law` (preset gains per joint from ``puma_dsp/data/gains.yaml``)::

    from puma_dsp.laws import Reference, make_law

    law = make_law("pid", joint=1)           # thesis §4.1.2 best gains, h = 5 ms, ±40 V
    volts = law.step(0.0, Reference(q=0.1))  # measurement 0 rad, setpoint 0.1 rad
"""

from __future__ import annotations

from puma_dsp.gains import GainError, Gains, GainSpec, LawError
from puma_dsp.laws.base import ControlLaw, Reference, Supervised, UnknownLawError, law_condition
from puma_dsp.laws.pid import (
    PdGains,
    PdLaw,
    PidGains,
    PidLaw,
    pd_coefficients,
    pid_coefficients,
)
from puma_dsp.laws.registry import (
    JOINTS,
    LawInfo,
    law_info,
    law_names,
    make_law,
    parse_presets,
    preset_gains,
)

__all__ = [
    "JOINTS",
    "ControlLaw",
    "GainError",
    "GainSpec",
    "Gains",
    "LawError",
    "LawInfo",
    "PdGains",
    "PdLaw",
    "PidGains",
    "PidLaw",
    "Reference",
    "Supervised",
    "UnknownLawError",
    "law_condition",
    "law_info",
    "law_names",
    "make_law",
    "parse_presets",
    "pd_coefficients",
    "pid_coefficients",
    "preset_gains",
]

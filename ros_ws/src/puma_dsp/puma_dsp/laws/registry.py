"""The control-law registry: names, thesis sections, gains classes, presets and a factory.

Each law of the thesis's comparison (Table 7.2) is one :class:`LawInfo` in ``_REGISTERED``;
adding a law means adding its entry there and its presets to ``puma_dsp/data/gains.yaml``.
The presets are loaded once, strictly: every registered law must have an entry, every entry a
list of three values (joints 1-3) per gain, and every value must pass the gains class's checks.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Mapping
from importlib import resources
from typing import Any

import yaml

from puma_description.dynamics import NOMINAL, ModelVariant
from puma_dsp.gains import DEFAULT_H, DEFAULT_U_LIMIT, GainError, Gains, LawError
from puma_dsp.laws.adaptive_monoreg import (
    AdaptiveMonoregGains,
    AdaptiveMonoregLaw,
    GainScheduledGains,
    GainScheduledLaw,
)
from puma_dsp.laws.adaptive_output_feedback import (
    AdaptiveOutputFeedbackGains,
    AdaptiveOutputFeedbackLaw,
)
from puma_dsp.laws.adaptive_pd import AdaptivePdGains, AdaptivePdLaw
from puma_dsp.laws.adaptive_pid import AdaptivePidFrozenGains, AdaptivePidGains, AdaptivePidLaw
from puma_dsp.laws.base import ControlLaw, LawInfo, UnknownLawError
from puma_dsp.laws.compensators import CompensatorLaw, LagGains, LagLeadGains, LeadGains
from puma_dsp.laws.computed_torque import (
    ComputedTorqueApdGains,
    ComputedTorqueApdLaw,
    ComputedTorqueGains,
    ComputedTorqueLaw,
)
from puma_dsp.laws.model_gains import ModelGains
from puma_dsp.laws.mrac import MracGains, MracLaw
from puma_dsp.laws.optimal import OptimalGains, OptimalLaw
from puma_dsp.laws.pid import PdGains, PdLaw, PidGains, PidLaw
from puma_dsp.laws.predictive import (
    MonoregGains,
    MonoregLaw,
    OutputFeedbackGains,
    OutputFeedbackLaw,
)
from puma_dsp.laws.self_tuning import (
    ExplicitStrGains,
    ExplicitStrLaw,
    ImplicitStrGains,
    ImplicitStrLaw,
)
from puma_msgs_py.yamlfmt import safe_load

JOINTS = (1, 2, 3)
"""The primary joints a law can be built for."""

_REGISTERED: tuple[LawInfo[Any], ...] = (
    LawInfo("pd", "Fixed-gain PD", "4.1.1", PdGains, PdLaw),
    LawInfo("pid", "Fixed-gain PID (velocity form)", "4.1.2", PidGains, PidLaw),
    LawInfo("lead", "Lead compensator (w-plane Bode design)", "4.2.1", LeadGains, CompensatorLaw),
    LawInfo("lag", "Lag compensator (w-plane Bode design)", "4.2.2", LagGains, CompensatorLaw),
    LawInfo(
        "lag_lead", "Lag-lead compensator (w-plane Bode design)", "4.2.3", LagLeadGains,
        CompensatorLaw,
    ),
    LawInfo("optimal", "Optimal control (spectral factorisation)", "4.3", OptimalGains, OptimalLaw),
    LawInfo("monoreg", "Predictive: adapted Monoreg", "4.4.1", MonoregGains, MonoregLaw),
    LawInfo(
        "output_feedback", "Predictive: output feedback (inverse model)", "4.4.2",
        OutputFeedbackGains, OutputFeedbackLaw,
    ),
    # -- chapter 5: adaptive laws ------------------------------------------------------------
    LawInfo("adaptive_pd", "Adaptive PD (RLS + pole cancellation)", "5.2.1", AdaptivePdGains,
            AdaptivePdLaw),
    LawInfo("adaptive_pid", "Adaptive PID (RLS + pole placement)", "5.2.2", AdaptivePidGains,
            AdaptivePidLaw),
    LawInfo(
        "adaptive_pid_frozen", "Self-tuning PID (pole placement, frozen after learning)",
        "5.2.2", AdaptivePidFrozenGains, AdaptivePidLaw,
    ),
    LawInfo("mrac", "Model reference adaptive PD (hyperstability)", "5.3", MracGains, MracLaw),
    LawInfo("str_explicit", "Explicit self-tuning regulator (pole placement)", "5.4.1",
            ExplicitStrGains, ExplicitStrLaw),
    LawInfo("str_implicit", "Implicit self-tuning regulator", "5.4.2", ImplicitStrGains,
            ImplicitStrLaw),
    LawInfo("adaptive_monoreg", "Adaptive Monoreg predictive control (RLS)", "5.5.1",
            AdaptiveMonoregGains, AdaptiveMonoregLaw),
    LawInfo("gain_scheduled", "Gain-scheduled Monoreg predictive control (Table 5.2)", "5.5.2",
            GainScheduledGains, GainScheduledLaw),
    LawInfo("adaptive_output_feedback", "Adaptive output-feedback predictive control (RLS)",
            "5.5.3", AdaptiveOutputFeedbackGains, AdaptiveOutputFeedbackLaw),
    # -- chapter 6: computed torque -------------------------------------------------------------
    LawInfo(
        "computed_torque", "Computed torque (inverse-model feedforward)", "6.2.1",
        ComputedTorqueGains, ComputedTorqueLaw, internal_model=True, feedforward_only=True,
    ),
    LawInfo(
        "computed_torque_apd", "Computed torque with an adaptive PD feedback layer", "6.2.2",
        ComputedTorqueApdGains, ComputedTorqueApdLaw, internal_model=True,
    ),
)
_LAWS: dict[str, LawInfo[Any]] = {info.name: info for info in _REGISTERED}


def law_names() -> tuple[str, ...]:
    """The registered law names, in registration order."""
    return tuple(_LAWS)


def law_info(name: str) -> LawInfo[Any]:
    """The registry entry of ``name``; :class:`UnknownLawError` lists the valid names."""
    try:
        return _LAWS[name]
    except (KeyError, TypeError):
        raise UnknownLawError(
            f"unknown control law {name!r}; the valid names are {', '.join(_LAWS)}"
        ) from None


def _check_joint(joint: object) -> int:
    if isinstance(joint, bool) or not isinstance(joint, int) or joint not in JOINTS:
        raise LawError(f"joint {joint!r} is not a primary joint; it must be 1, 2 or 3")
    return joint


def parse_presets(text: str) -> dict[str, tuple[Gains, ...]]:
    """Parse and validate a presets document (YAML text) into law → gains of joints 1-3.

    Raises
    ------
    GainError
        Invalid YAML, an unknown or missing law or gain key, a list that is not three values,
        or a value outside the gain's range; the message names it (and the joint).
    """
    try:
        document = safe_load(text)
    except yaml.YAMLError as error:
        raise GainError(f"gain presets are not valid YAML: {error}") from None
    if not isinstance(document, dict):
        raise GainError(f"gain presets must be a mapping of law names, got {document!r}")
    for law in document:
        if law not in _LAWS:
            raise GainError(
                f"gain presets name unknown control law {law!r}; "
                f"the valid names are {', '.join(_LAWS)}"
            )
    presets: dict[str, tuple[Gains, ...]] = {}
    for name, info in _LAWS.items():
        if name not in document:
            raise GainError(f"gain presets have no entry for control law {name!r}")
        entry = document[name]
        if not isinstance(entry, dict):
            raise GainError(f"{name} presets must be a mapping of gains, got {entry!r}")
        info.gains.check_keys(entry)
        for key, values in entry.items():
            if not isinstance(values, list) or len(values) != len(JOINTS):
                raise GainError(
                    f"{name} preset {key} must be a list of {len(JOINTS)} numbers "
                    f"(joints 1-3), got {values!r}"
                )
        presets[name] = tuple(
            info.gains.from_mapping({key: values[j - 1] for key, values in entry.items()}, j)
            for j in JOINTS
        )
    return presets


@functools.cache
def _shipped_presets() -> dict[str, tuple[Gains, ...]]:
    text = resources.files("puma_dsp").joinpath("data/gains.yaml").read_text("utf-8")
    return parse_presets(text)


def preset_gains(name: str, joint: int) -> dict[str, float]:
    """The shipped preset gains of law ``name`` for ``joint`` (1-3), as a fresh dict."""
    law_info(name)
    return _shipped_presets()[name][_check_joint(joint) - 1].as_dict()


def make_law(
    name: str,
    joint: int,
    h: float = DEFAULT_H,
    gains: Mapping[str, float] | None = None,
    u_limit: float = DEFAULT_U_LIMIT,
    model: ModelVariant = NOMINAL,
) -> ControlLaw:
    """Build law ``name`` for ``joint`` (1-3), in its zero state.

    Parameters
    ----------
    name : str
        A registry name (:func:`law_names`).
    joint : int
        The primary joint, 1, 2 or 3: selects the preset gains.
    h : float
        Sampling interval (s), > 0; the thesis's 5 ms by default.
    gains : Mapping[str, float] or None
        Gains overriding the joint's preset, key by key (units as the gains class states);
        None uses the preset unchanged.
    u_limit : float
        Output clamp (V), > 0; the amplifier's ±40 V by default.
    model : ModelVariant
        Scale factors of the law's internal nonlinear model (the ``mismatch`` scenario);
        used by the laws with ``internal_model`` (their gains are :class:`ModelGains`),
        ignored by the others.

    Raises
    ------
    UnknownLawError
        ``name`` is not registered.
    LawError
        ``joint`` is not 1, 2 or 3.
    GainError
        An unknown gain key (the message lists the valid ones) or a bad gain, h or u_limit.
    """
    info = law_info(name)
    values = preset_gains(name, joint)
    if gains is not None:
        values.update(gains)  # an unknown key is refused by from_mapping, naming it
    built = info.gains.from_mapping(values, joint)
    if isinstance(built, ModelGains) and model != NOMINAL:
        built = dataclasses.replace(built, variant=model)
    return info.factory(built, h, u_limit)


__all__ = [
    "JOINTS",
    "LawInfo",
    "law_info",
    "law_names",
    "make_law",
    "parse_presets",
    "preset_gains",
]

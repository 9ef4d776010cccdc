"""The card's description: per-joint sensor calibration and ``data/board.yaml`` (thesis §8.1-8.2).

:class:`JointCalibration` holds what the DSP software also knows about one joint (encoder, pot
scale, index phase); :class:`BoardSpec` adds the analog channels and the emulated robot's own
facts (pot error, watchdog). :func:`load_board_spec` reads the YAML strictly and takes the gear
ratios and joint ranges from the plant's parameters, so those are stated once.

Sensor geometry (joint angle q in rad, gear ratio N motor rad per joint rad)
---------------------------------------------------------------------------
* Index pulses, one per motor revolution (§8.2), at q = offset + n·P with P = 2π/N and
  ``offset`` = f·P for the file's ``index_offset_motor_revs`` f ∈ [0, 1). The index number of
  an angle is n(q) = floor((q − offset)/P).
* Potentiometer (§8.2.1), linear in q: v(q) = pot_volts_at_zero + pot_volts_per_rad·q (V), with
  the two constants fixed by the volts at the lower and upper joint limit given in the file.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from puma_description.parameters import PlantParameters, load_parameters
from puma_msgs_py.codecs.dac_adc import AdcSpec, DacSpec
from puma_msgs_py.codecs.encoder import EncoderSpec
from puma_msgs_py.errors import SpecError
from puma_msgs_py.yamlfmt import safe_load


class BoardSpecError(ValueError):
    """The card's description (``data/board.yaml``) is malformed; names the key and the value."""

JOINTS = 3


@dataclass(frozen=True, slots=True)
class JointCalibration:
    """One joint's sensors as the DSP software knows them (thesis §8.2, §8.2.1).

    Parameters
    ----------
    encoder
        States per motor revolution, gear ratio N and counter width.
    pot_volts_at_zero
        Potentiometer volts at q = 0 (V).
    pot_volts_per_rad
        Potentiometer volts per joint radian (V/rad, non-zero).
    index_offset_rad
        The joint angle (rad) of one index pulse; the others follow every 2π/N joint rad.

    Derived: ``index_period_rad`` = 2π/N, the joint angle between index pulses (one motor
    revolution, rad).
    """

    encoder: EncoderSpec
    pot_volts_at_zero: float
    pot_volts_per_rad: float
    index_offset_rad: float
    index_period_rad: float = field(init=False, repr=False)

    def __post_init__(self) -> None:
        for name in ("pot_volts_at_zero", "pot_volts_per_rad", "index_offset_rad"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise BoardSpecError(f"{name} {value!r} is not a number")
            if not math.isfinite(value):
                raise BoardSpecError(f"{name} {value!r} is not finite")
        if self.pot_volts_per_rad == 0.0:
            raise BoardSpecError("pot_volts_per_rad 0.0 V/rad makes the pot blind")
        object.__setattr__(self, "index_period_rad", 2.0 * math.pi / self.encoder.gear_ratio)

    def index_number(self, q: float) -> int:
        """The index number of joint angle ``q`` (rad): floor((q − offset)/(2π/N))."""
        return math.floor((q - self.index_offset_rad) / self.index_period_rad)

    def index_angle(self, n: int) -> float:
        """Joint angle (rad) of index pulse ``n``: offset + n·2π/N."""
        return self.index_offset_rad + n * self.index_period_rad

    def nearest_index_angle(self, q: float) -> float:
        """The index pulse angle offset + n·2π/N nearest to ``q`` (rad); halves round up.

        This is homing's rounding (§8.2): at an index, the pot angle rounded to the nearest
        index is the absolute joint angle, if the pot error is below half a motor revolution.
        """
        period = self.index_period_rad
        n = math.floor((q - self.index_offset_rad) / period + 0.5)
        return self.index_offset_rad + n * period

    def pot_volts(self, q: float) -> float:
        """Ideal potentiometer volts at joint angle ``q`` (rad): v0 + k·q (V)."""
        return self.pot_volts_at_zero + self.pot_volts_per_rad * q

    def pot_angle(self, volts: float) -> float:
        """Joint angle (rad) of a potentiometer reading ``volts`` (V): (v − v0)/k."""
        return (volts - self.pot_volts_at_zero) / self.pot_volts_per_rad


@dataclass(frozen=True, slots=True)
class BoardSpec:
    """Everything :class:`~puma_sim.board.Board` needs; load with :func:`load_board_spec`.

    Parameters
    ----------
    joints
        Calibration of joints 1-3.
    dac, adc
        The analog card's output (DAC + ×4 amplifier) and input (pot) channels (§8.1.2).
    pot_error_volts
        Fixed error of each joint's pot (V), added before the ADC; unknown to the DSP.
    watchdog_periods
        Consecutive periods without a fresh command after which the joint's output is 0 V and
        the brake line drops (≥ 1).
    """

    joints: tuple[JointCalibration, JointCalibration, JointCalibration]
    dac: DacSpec
    adc: AdcSpec
    pot_error_volts: tuple[float, ...]
    watchdog_periods: int

    def __post_init__(self) -> None:
        if len(self.joints) != JOINTS:
            raise BoardSpecError(f"joints has {len(self.joints)} calibrations, expected 3")
        if len(self.pot_error_volts) != JOINTS:
            raise BoardSpecError(f"pot_error_volts {self.pot_error_volts!r} needs 3 values")
        for j, error in enumerate(self.pot_error_volts):
            if isinstance(error, bool) or not isinstance(error, int | float):
                raise BoardSpecError(f"pot_error_volts[{j}] {error!r} is not a number")
            if not math.isfinite(error):
                raise BoardSpecError(f"pot_error_volts[{j}] {error!r} is not finite")
        w = self.watchdog_periods
        if isinstance(w, bool) or not isinstance(w, int) or w < 1:
            raise BoardSpecError(f"watchdog_periods {w!r} is not an integer >= 1")


# --- the YAML file --------------------------------------------------------------------------

_SCHEMA: dict[str, tuple[str, ...]] = {
    "encoders": ("states_per_rev", "counter_bits"),
    "dac": ("bits", "full_scale_volts", "amplifier_gain", "amplifier_limit_volts"),
    "adc": ("bits", "low_volts", "high_volts"),
    "calibration": ("pot_volts_at_limits", "index_offset_motor_revs"),
    "emulation": ("pot_error_volts", "watchdog_periods"),
}


def _check_keys(key: str, mapping: Any, expected: tuple[str, ...]) -> dict[str, Any]:
    if not isinstance(mapping, dict):
        raise BoardSpecError(f"{key or 'board file'} must be a mapping, got {mapping!r}")
    where = f"{key}." if key else ""
    unknown = sorted(str(k) for k in set(mapping) - set(expected))
    missing = sorted(set(expected) - set(mapping))
    if unknown:
        raise BoardSpecError(f"unknown board key {where}{unknown[0]}")
    if missing:
        raise BoardSpecError(f"missing board key {where}{missing[0]}")
    return mapping


def _number(key: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise BoardSpecError(f"{key} must be a number, got {value!r}")
    if not math.isfinite(value):
        raise BoardSpecError(f"{key} must be finite, got {value!r}")
    return float(value)


def _integer(key: str, value: Any, low: int, high: int | None = None) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        ok = False
    else:
        ok = value >= low and (high is None or value <= high)
    if not ok:
        span = f">= {low}" if high is None else f"in {low}..{high}"
        raise BoardSpecError(f"{key} must be an integer {span}, got {value!r}")
    return int(value)


def _list(key: str, value: Any) -> list[Any]:
    if not isinstance(value, list) or len(value) != JOINTS:
        raise BoardSpecError(f"{key} must be a list of 3 values (joints 1-3), got {value!r}")
    return value


def _hardware(key: str, build: Any, **values: Any) -> Any:
    """Build a codec spec, turning its :class:`SpecError` into one naming the file's key."""
    try:
        return build(**values)
    except SpecError as error:
        raise BoardSpecError(f"{key}: {error}") from None


def _calibration(
    j: int,
    limits: tuple[float, float],
    volts: Any,
    offset_revs: Any,
    encoder: EncoderSpec,
    adc: AdcSpec,
) -> JointCalibration:
    key = f"calibration.pot_volts_at_limits[{j}]"
    if not isinstance(volts, list) or len(volts) != 2:
        raise BoardSpecError(f"{key} must be [volts at lower, volts at upper limit], got {volts!r}")
    v_low, v_high = (_number(f"{key}[{i}]", v) for i, v in enumerate(volts))
    for i, v in enumerate((v_low, v_high)):
        if not adc.low_volts <= v <= adc.high_volts:
            raise BoardSpecError(
                f"{key}[{i}] {v!r} V is outside the ADC range {adc.low_volts}..{adc.high_volts} V"
            )
    if v_low == v_high:
        raise BoardSpecError(f"{key} {volts!r} gives the pot no slope")
    f_key = f"calibration.index_offset_motor_revs[{j}]"
    f = _number(f_key, offset_revs)
    if not 0.0 <= f < 1.0:
        raise BoardSpecError(f"{f_key} must be in [0, 1) motor revolutions, got {offset_revs!r}")
    lower, upper = limits
    slope = (v_high - v_low) / (upper - lower)
    return JointCalibration(
        encoder=encoder,
        pot_volts_at_zero=v_low - slope * lower,
        pot_volts_per_rad=slope,
        index_offset_rad=f * 2.0 * math.pi / encoder.gear_ratio,
    )


def _parse(document: Any, parameters: PlantParameters) -> BoardSpec:
    doc = _check_keys("", document, tuple(_SCHEMA))
    sections = {name: _check_keys(name, doc[name], keys) for name, keys in _SCHEMA.items()}
    enc, dac_s, adc_s = sections["encoders"], sections["dac"], sections["adc"]
    cal, emu = sections["calibration"], sections["emulation"]

    bits = _integer("encoders.counter_bits", enc["counter_bits"], 2, 32)
    states = _list("encoders.states_per_rev", enc["states_per_rev"])
    encoders = [
        _hardware(
            f"encoders.states_per_rev[{j}]",
            EncoderSpec,
            states_per_rev=_integer(f"encoders.states_per_rev[{j}]", s, 1),
            gear_ratio=parameters.motors.gear_ratio[j],
            bits=bits,
        )
        for j, s in enumerate(states)
    ]
    dac = _hardware(
        "dac",
        DacSpec,
        bits=_integer("dac.bits", dac_s["bits"], 2, 24),
        **{k: _number(f"dac.{k}", dac_s[k]) for k in _SCHEMA["dac"][1:]},
    )
    adc = _hardware(
        "adc",
        AdcSpec,
        bits=_integer("adc.bits", adc_s["bits"], 2, 24),
        **{k: _number(f"adc.{k}", adc_s[k]) for k in _SCHEMA["adc"][1:]},
    )
    volts = _list("calibration.pot_volts_at_limits", cal["pot_volts_at_limits"])
    offsets = _list("calibration.index_offset_motor_revs", cal["index_offset_motor_revs"])
    joints = tuple(
        _calibration(j, parameters.joint_limits[j], volts[j], offsets[j], encoders[j], adc)
        for j in range(JOINTS)
    )
    errors = _list("emulation.pot_error_volts", emu["pot_error_volts"])
    return BoardSpec(
        joints=(joints[0], joints[1], joints[2]),
        dac=dac,
        adc=adc,
        pot_error_volts=tuple(
            _number(f"emulation.pot_error_volts[{j}]", e) for j, e in enumerate(errors)
        ),
        watchdog_periods=_integer("emulation.watchdog_periods", emu["watchdog_periods"], 1),
    )


def parse_board_spec(text: str, parameters: PlantParameters | None = None) -> BoardSpec:
    """Parse and validate a board description given as YAML text.

    ``parameters``: the plant's (gear ratios, joint ranges); ``None`` loads the shipped ones.
    Raises :class:`BoardSpecError` naming the key and the value.
    """
    try:
        document = safe_load(text)
    except yaml.YAMLError as error:
        raise BoardSpecError(f"board file is not valid YAML: {error}") from None
    return _parse(document, load_parameters() if parameters is None else parameters)


def load_board_spec(
    path: str | Path | None = None, parameters: PlantParameters | None = None
) -> BoardSpec:
    """Load the board description; ``None`` loads the shipped ``puma_description/data/board.yaml``.

    ``parameters``: the plant's (gear ratios, joint ranges); ``None`` loads the shipped ones.
    """
    if path is None and parameters is None:
        return _shipped_board_spec()
    if path is None:
        text = resources.files("puma_description").joinpath("data/board.yaml").read_text("utf-8")
    else:
        text = Path(path).read_text("utf-8")
    return parse_board_spec(text, parameters)


@functools.cache
def _shipped_board_spec() -> BoardSpec:
    """The shipped board with the shipped plant, parsed once per process (frozen)."""
    text = resources.files("puma_description").joinpath("data/board.yaml").read_text("utf-8")
    return parse_board_spec(text, None)


__all__ = [
    "BoardSpec",
    "JointCalibration",
    "load_board_spec",
    "parse_board_spec",
]

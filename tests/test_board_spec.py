"""The card's description: shipped values, calibration geometry, strict loading."""

from __future__ import annotations

import math
from importlib import resources
from pathlib import Path
from typing import Any

import pytest
import yaml

from puma_description.board import (
    BoardSpec,
    BoardSpecError,
    JointCalibration,
    load_board_spec,
    parse_board_spec,
)
from puma_description.parameters import load_parameters
from puma_msgs_py.codecs.encoder import EncoderSpec

TEXT = resources.files("puma_description").joinpath("data/board.yaml").read_text("utf-8")
PLANT = load_parameters()
SPEC = load_board_spec()


def test_encoders_are_the_thesis_counters_on_the_plant_gear_ratios() -> None:
    # §8.2.1: 1000 states per motor rev (joint 2: 800), 16-bit counters; N from puma560.yaml.
    for j, cal in enumerate(SPEC.joints):
        assert cal.encoder.states_per_rev == (1000, 800, 1000)[j]
        assert cal.encoder.gear_ratio == PLANT.motors.gear_ratio[j]
        assert cal.encoder.modulus == 65536
    # S·N/(2π) = 1000·62.6111/(2π) = 9964.87 counts per joint rad.
    assert SPEC.joints[0].encoder.counts_per_rad == pytest.approx(9964.866, abs=1e-3)


def test_analog_channels_are_12_bit() -> None:
    # §8.1.2, §4.3.4: ±10 V DAC into a ×4 amplifier saturating at ±40 V; ADC over 0..5 V.
    assert (SPEC.dac.bits, SPEC.dac.full_scale_volts) == (12, 10.0)
    assert (SPEC.dac.amplifier_gain, SPEC.dac.amplifier_limit_volts) == (4.0, 40.0)
    assert (SPEC.adc.bits, SPEC.adc.low_volts, SPEC.adc.high_volts) == (12, 0.0, 5.0)
    assert SPEC.watchdog_periods == 3
    assert SPEC.pot_error_volts == (0.010, -0.012, 0.008)


@pytest.mark.parametrize("j", [0, 1, 2])
def test_each_joint_range_maps_onto_a_quarter_volt_inside_the_pot(j: int) -> None:
    lower, upper = PLANT.joint_limits[j]
    cal = SPEC.joints[j]
    assert cal.pot_volts(lower) == pytest.approx(0.25, abs=1e-12)
    assert cal.pot_volts(upper) == pytest.approx(4.75, abs=1e-12)
    # v(0) = 0.25 − lower·4.5/(upper − lower): 0.25 + 160/320·4.5 = 2.5 V; 0.25 + 225/270·4.5
    # = 4.0 V; 0.25 + 45/270·4.5 = 1.0 V.
    assert cal.pot_volts_at_zero == pytest.approx((2.5, 4.0, 1.0)[j], abs=1e-12)
    assert cal.pot_angle(cal.pot_volts(0.7)) == pytest.approx(0.7, abs=1e-12)


@pytest.mark.parametrize("j", [0, 1, 2])
def test_index_pulses_repeat_every_motor_revolution_at_the_assumed_phase(j: int) -> None:
    cal = SPEC.joints[j]
    period = cal.index_period_rad
    assert period == pytest.approx(2.0 * math.pi / PLANT.motors.gear_ratio[j], rel=1e-15)
    # The file's phases, 0.3, 0.55, 0.8 of a motor revolution.
    assert cal.index_offset_rad == pytest.approx((0.3, 0.55, 0.8)[j] * period, rel=1e-15)
    assert cal.index_angle(0) == cal.index_offset_rad
    assert cal.index_number(cal.index_offset_rad + 5.5 * period) == 5
    assert cal.index_number(cal.index_offset_rad - 0.25 * period) == -1
    # Nearest index: 0.4 of a period above index 7 rounds down to it, 0.6 rounds up to 8.
    assert cal.nearest_index_angle(cal.index_angle(7) + 0.4 * period) == cal.index_angle(7)
    assert cal.nearest_index_angle(cal.index_angle(7) + 0.6 * period) == cal.index_angle(8)
    assert cal.nearest_index_angle(cal.index_angle(-3) - 0.4 * period) == cal.index_angle(-3)


@pytest.mark.parametrize("j", [0, 1, 2])
def test_pot_error_is_well_below_half_a_motor_revolution(j: int) -> None:
    # §8.2: homing rounds the pot angle to the nearest index, which needs the pot's whole
    # error (calibration error + ½ ADC LSB of quantisation) below ½ motor revolution:
    # ½·k·2π/N = 0.0404, 0.0278, 0.0559 V against 0.0106, 0.0126, 0.0086 V.
    cal = SPEC.joints[j]
    half_rev_volts = 0.5 * abs(cal.pot_volts_per_rad) * cal.index_period_rad
    worst = abs(SPEC.pot_error_volts[j]) + 0.5 * SPEC.adc.lsb_volts
    assert worst < 0.5 * half_rev_volts


def test_a_file_path_loads_the_same_spec(tmp_path: Path) -> None:
    path = tmp_path / "board.yaml"
    path.write_text(TEXT, "utf-8")
    assert load_board_spec(path) == SPEC
    assert load_board_spec(str(path), PLANT) == SPEC


def edited(section: str | None, change: dict[str, Any]) -> str:
    document = yaml.safe_load(TEXT)
    (document[section] if section else document).update(change)
    return yaml.safe_dump(document)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (edited(None, {"colour": 1}), "unknown board key colour"),
        (edited("dac", {"offset": 1}), r"unknown board key dac\.offset"),
        (
            edited("encoders", {"states_per_rev": [1000, 0, 1000]}),
            r"encoders\.states_per_rev\[1\] must be an integer >= 1, got 0",
        ),
        (
            edited("encoders", {"states_per_rev": [1000, 800]}),
            r"encoders\.states_per_rev must be a list of 3",
        ),
        (
            edited("encoders", {"states_per_rev": [1000, 800.0, 1000]}),
            r"encoders\.states_per_rev\[1\] must be an integer >= 1, got 800\.0",
        ),
        (edited("encoders", {"counter_bits": True}), r"encoders\.counter_bits .* got True"),
        (
            edited("encoders", {"counter_bits": 40}),
            r"encoders\.counter_bits must be an integer in 2\.\.32, got 40",
        ),
        (edited("dac", {"bits": 10.5}), r"dac\.bits must be an integer in 2\.\.24, got 10\.5"),
        (edited("dac", {"amplifier_gain": "four"}), r"dac\.amplifier_gain must be a number"),
        (edited("dac", {"full_scale_volts": -10.0}), r"dac: DAC full scale \(V\) -10\.0"),
        (edited("adc", {"high_volts": 0.0}), r"adc: ADC range 0\.0\.\.0\.0 V is empty"),
        (
            edited("calibration", {"pot_volts_at_limits": [[0.25, 4.75], [0.25, 5.5], [0, 5]]}),
            r"calibration\.pot_volts_at_limits\[1\]\[1\] 5\.5 V is outside the ADC range",
        ),
        (
            edited("calibration", {"pot_volts_at_limits": [[0.25, 4.75], [1, 1], [0, 5]]}),
            r"calibration\.pot_volts_at_limits\[1\] \[1, 1\] gives the pot no slope",
        ),
        (
            edited("calibration", {"pot_volts_at_limits": [[0.25, 4.75], [1], [0, 5]]}),
            r"calibration\.pot_volts_at_limits\[1\] must be \[volts at lower",
        ),
        (
            edited("calibration", {"index_offset_motor_revs": [0.3, 1.0, 0.8]}),
            r"calibration\.index_offset_motor_revs\[1\] must be in \[0, 1\) .* got 1\.0",
        ),
        (
            edited("emulation", {"pot_error_volts": [0.01, ".nan", 0.0]}),
            r"emulation\.pot_error_volts\[1\] must be a number, got '\.nan'",
        ),
        (
            edited("emulation", {"watchdog_periods": 0}),
            r"emulation\.watchdog_periods must be an integer >= 1, got 0",
        ),
        (edited(None, {"emulation": [1, 2]}), r"emulation must be a mapping, got \[1, 2\]"),
        ("- just\n- a list\n", r"board file must be a mapping"),
        ("encoders: [unclosed\n", "board file is not valid YAML"),
    ],
)
def test_bad_board_files_are_refused_naming_the_key(text: str, message: str) -> None:
    with pytest.raises(BoardSpecError, match=message):
        parse_board_spec(text, PLANT)


def test_a_missing_key_is_named() -> None:
    document = yaml.safe_load(TEXT)
    del document["emulation"]["watchdog_periods"]
    with pytest.raises(BoardSpecError, match=r"missing board key emulation\.watchdog_periods"):
        parse_board_spec(yaml.safe_dump(document), PLANT)
    del document["adc"]
    with pytest.raises(BoardSpecError, match=r"missing board key adc$"):
        parse_board_spec(yaml.safe_dump(document), PLANT)


def test_a_nan_in_the_file_is_refused_naming_its_index() -> None:
    text = TEXT.replace("pot_error_volts: [0.010,", "pot_error_volts: [.nan,")
    with pytest.raises(BoardSpecError, match=r"emulation\.pot_error_volts\[0\] must be finite"):
        parse_board_spec(text, PLANT)


def test_spec_errors_are_value_errors() -> None:
    with pytest.raises(ValueError, match="unknown board key"):
        parse_board_spec(edited(None, {"x": 0}), PLANT)


def test_calibrations_and_specs_check_their_values() -> None:
    encoder = EncoderSpec(1000, 62.6111)
    with pytest.raises(BoardSpecError, match=r"pot_volts_per_rad 0\.0 V/rad"):
        JointCalibration(encoder, 2.5, 0.0, 0.03)
    with pytest.raises(BoardSpecError, match="index_offset_rad nan is not finite"):
        JointCalibration(encoder, 2.5, 0.8, math.nan)
    with pytest.raises(BoardSpecError, match="watchdog_periods 0 is not an integer >= 1"):
        BoardSpec(SPEC.joints, SPEC.dac, SPEC.adc, SPEC.pot_error_volts, 0)
    with pytest.raises(BoardSpecError, match=r"pot_error_volts \(0\.0,\) needs 3 values"):
        BoardSpec(SPEC.joints, SPEC.dac, SPEC.adc, (0.0,), 3)

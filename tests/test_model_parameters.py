"""The parameter file loader: SI values as documented, strict about keys and numbers."""

from __future__ import annotations

from importlib import resources

import pytest
import yaml

from puma_description.parameters import ParameterError, load_parameters, parse_parameters

TEXT = resources.files("puma_description").joinpath("data/puma560.yaml").read_text("utf-8")


def test_bejczy_masses_are_converted_from_g_s2_per_cm_to_kg() -> None:
    # 13.21, 22.8, 5.11 g·s²/cm × 0.980665 kg per g·s²/cm.
    params = load_parameters()
    assert params.links.mass == pytest.approx((12.9546, 22.3592, 5.0112), abs=1e-4)
    assert params.links.d3 == 0.1505  # the formulas' d3 is the table's "d2"


def edited(change: dict[str, object], top: str | None = None) -> str:
    document = yaml.safe_load(TEXT)
    (document[top] if top else document).update(change)
    return yaml.safe_dump(document)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (edited({"colour": 1}), "unknown parameter key colour"),
        (edited({"spring": 1}, "motors"), "unknown parameter key motors.spring"),
        (edited({"friction": [0.1, "x", 0.2]}, "motors"), r"motors.friction\[1\] must be a num"),
        (edited({"mass": [1.0, 2.0]}, "links"), r"links.mass must be a list of 3 numbers"),
        (edited({"resistance": [1.6, -1.0, 1.6]}, "motors"), r"motors.resistance must be > 0"),
        (edited({"gravity": "high"}), "gravity must be a number"),
        (edited({"joint_limits": [[1.0, -1.0], [0, 1], [0, 1]]}), r"joint_limits\[0\] lower"),
    ],
)
def test_bad_parameter_files_are_refused_naming_the_key(text: str, message: str) -> None:
    with pytest.raises(ParameterError, match=message):
        parse_parameters(text)


def test_a_missing_key_is_named() -> None:
    document = yaml.safe_load(TEXT)
    del document["links"]["a3"]
    with pytest.raises(ParameterError, match=r"missing parameter key links\.a3"):
        parse_parameters(yaml.safe_dump(document))


def test_a_nan_in_the_file_is_refused_naming_its_index() -> None:
    text = TEXT.replace("friction: [0.1444,", "friction: [.nan,")
    with pytest.raises(ParameterError, match=r"motors.friction\[0\] must be finite"):
        parse_parameters(text)

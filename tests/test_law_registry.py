"""The law registry: names, presets per joint from data/gains.yaml, overrides and refusals."""

from __future__ import annotations

from importlib import resources
from typing import Any

import pytest
import yaml
from numpy.testing import assert_allclose

from puma_description.dynamics import ModelVariant
from puma_dsp.build import check_homing, joint_controller
from puma_dsp.homing import HomingSettings
from puma_dsp.identification.rls import RlsHealth
from puma_dsp.laws import (
    ControlLaw,
    GainError,
    LawError,
    PdGains,
    PdLaw,
    PidGains,
    PidLaw,
    UnknownLawError,
    law_condition,
    law_info,
    law_names,
    make_law,
    parse_presets,
    pid_coefficients,
    preset_gains,
)
from puma_dsp.laws.model_gains import ModelGains

TEXT = resources.files("puma_dsp").joinpath("data/gains.yaml").read_text("utf-8")
#: The fixed-parameter laws of thesis chapter 4, in the order the registry lists them.
CHAPTER_4 = ("pd", "pid", "lead", "lag", "lag_lead", "optimal", "monoreg", "output_feedback")
VALID = ", ".join(law_names())


#: The adaptive laws of chapter 5 and computed torque of chapter 6, in Table 7.2's order
#: (adaptive_pid_frozen: the self-tuning variant of §5.2.2, beside the full adaptive PID).
CHAPTER_5 = (
    "adaptive_pd", "adaptive_pid", "adaptive_pid_frozen", "mrac", "str_explicit",
    "str_implicit", "adaptive_monoreg", "gain_scheduled", "adaptive_output_feedback",
)
CHAPTER_6 = ("computed_torque", "computed_torque_apd")


def test_the_registered_laws_are_the_theses_in_table_7_2s_order() -> None:
    assert law_names() == CHAPTER_4 + CHAPTER_5 + CHAPTER_6
    pd, pid = law_info("pd"), law_info("pid")
    assert (pd.section, pd.gains, pd.factory) == ("4.1.1", PdGains, PdLaw)
    assert (pid.section, pid.gains, pid.factory) == ("4.1.2", PidGains, PidLaw)
    assert "PID" in pid.title


@pytest.mark.parametrize(
    ("name", "joint", "expected"),
    [
        # §4.1.1, the gains retuned for the cubic spline
        ("pd", 1, {"kp": 84.0, "kd": 1.995}),
        ("pd", 2, {"kp": 84.0, "kd": 2.38}),
        ("pd", 3, {"kp": 84.0, "kd": 1.68}),
        # §4.1.2, the "best gains"
        ("pid", 1, {"kg": 800.0, "ti": 0.225, "td": 0.05625}),
        ("pid", 2, {"kg": 1000.0, "ti": 0.275, "td": 0.06875}),
        ("pid", 3, {"kg": 800.0, "ti": 0.15, "td": 0.0375}),
    ],
)
def test_presets_per_joint_are_the_thesis_gains(
    name: str, joint: int, expected: dict[str, float]
) -> None:
    assert preset_gains(name, joint) == expected
    law = make_law(name, joint)
    assert isinstance(law, PdLaw | PidLaw)
    assert law.gains.as_dict() == expected
    assert (law.name, law.h, law.u_limit) == (name, 0.005, 40.0)


def test_pid_presets_are_ziegler_nichols_times_from_the_ultimate_periods() -> None:
    # §4.1.2.2: Tp = 0.45, 0.55, 0.3 s; Ti = Tp/2, Td = Tp/8.
    for joint, period in zip((1, 2, 3), (0.45, 0.55, 0.3), strict=True):
        gains = preset_gains("pid", joint)
        assert_allclose((gains["ti"], gains["td"]), (period / 2, period / 8), rtol=1e-12)


def test_make_law_builds_the_registered_class_in_its_zero_state() -> None:
    law = make_law("pid", 1, h=0.01, u_limit=10.0)
    assert isinstance(law, PidLaw) and isinstance(law, ControlLaw)
    assert (law.h, law.u_limit) == (0.01, 10.0)
    # q0 at h = 10 ms: 800·(1 + 0.05625/0.01) = 5300
    assert_allclose(law.coefficients, pid_coefficients(law.gains, 0.01), rtol=0)
    assert law.coefficients[0] == pytest.approx(5300.0)
    assert isinstance(make_law("pd", 3), PdLaw)


def test_given_gains_override_the_preset_key_by_key() -> None:
    law = make_law("pid", 2, gains={"kg": 500.0})
    assert isinstance(law, PidLaw)
    assert law.gains == PidGains(kg=500.0, ti=0.275, td=0.06875)  # ti, td from the preset
    law = make_law("pd", 1, gains={"kp": 10.0, "kd": 0.0})
    assert isinstance(law, PdLaw)
    assert law.gains == PdGains(kp=10.0, kd=0.0)


def test_preset_gains_returns_a_fresh_dict() -> None:
    preset_gains("pd", 1)["kp"] = -5.0
    assert preset_gains("pd", 1)["kp"] == 84.0


@pytest.mark.parametrize(
    "call",
    [lambda: make_law("lqr", 1), lambda: law_info("PID"), lambda: preset_gains("", 1)],
)
def test_an_unknown_law_is_refused_listing_the_valid_names(call: Any) -> None:
    message = rf"^unknown control law '.*'; the valid names are {VALID}$"
    with pytest.raises(UnknownLawError, match=message):
        call()


def test_unknown_law_error_names_the_law_and_is_a_law_error() -> None:
    with pytest.raises(LawError, match=r"^unknown control law 'lqr'"):
        make_law("lqr", 1)


@pytest.mark.parametrize("joint", [0, 4, -1, True, 1.0, "1"])
def test_a_joint_other_than_1_2_3_is_refused_naming_it(joint: Any) -> None:
    message = rf"^joint {joint!r} is not a primary joint; it must be 1, 2 or 3$"
    with pytest.raises(LawError, match=message):
        make_law("pd", joint)
    with pytest.raises(LawError, match=rf"^joint {joint!r} is not"):
        preset_gains("pid", joint)


@pytest.mark.parametrize(
    ("name", "gains", "message"),
    [
        ("pd", {"ki": 1.0}, r"^unknown pd gain ki; the pd gains are kp, kd$"),
        (
            "pid",
            {"kp": 1.0, "kd": 2.0},
            r"^unknown pid gains kd, kp; the pid gains are kg, ti, td$",
        ),
        ("pid", {"ti": -0.1}, r"^pid gain ti of joint 2 is -0\.1 s; it must be a finite positive"),
        ("pd", {"kd": float("nan")}, r"^pd gain kd of joint 2 is nan V·s/rad; it must be a finite"),
    ],
)
def test_bad_given_gains_are_refused_naming_them(
    name: str, gains: dict[str, float], message: str
) -> None:
    with pytest.raises(GainError, match=message):
        make_law(name, 2, gains=gains)


@pytest.mark.parametrize(
    ("h", "u_limit", "message"),
    [
        (0.0, 40.0, r"^pid sampling interval h is 0\.0 s; it must be a finite positive number$"),
        (0.005, 0.0, r"^pid output limit u_limit is 0\.0 V; it must be a finite positive number$"),
    ],
)
def test_bad_h_or_limit_is_refused(h: float, u_limit: float, message: str) -> None:
    with pytest.raises(GainError, match=message):
        make_law("pid", 1, h=h, u_limit=u_limit)


# --- the presets file is parsed strictly --------------------------------------------------


def test_the_shipped_presets_parse_to_the_gains_classes() -> None:
    presets = parse_presets(TEXT)
    assert tuple(presets) == law_names()  # every registered law, chapter 4 first
    assert tuple(presets)[: len(CHAPTER_4)] == CHAPTER_4
    assert presets["pd"][0] == PdGains(kp=84.0, kd=1.995)
    assert presets["pid"][1] == PidGains(kg=1000.0, ti=0.275, td=0.06875)


def edited(change: dict[str, Any], law: str | None = None) -> str:
    document = yaml.safe_load(TEXT)
    (document[law] if law else document).update(change)
    return yaml.safe_dump(document)


def without(law: str, key: str | None = None) -> str:
    document = yaml.safe_load(TEXT)
    del (document[law] if key else document)[key or law]
    return yaml.safe_dump(document)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (edited({"lqr": {"q": [1, 2, 3]}}), r"^gain presets name unknown control law 'lqr'; the "),
        (without("pid"), r"^gain presets have no entry for control law 'pid'$"),
        (edited({"ki": [1, 2, 3]}, "pd"), r"^unknown pd gain ki; the pd gains are kp, kd$"),
        (without("pid", "td"), r"^missing pid gain td$"),
        (edited({"kp": [84, 84]}, "pd"), r"^pd preset kp must be a list of 3 numbers \(joints"),
        (edited({"kp": 84}, "pd"), r"^pd preset kp must be a list of 3 numbers"),
        (edited({"kd": [1, 2, -1]}, "pd"), r"^pd gain kd of joint 3 is -1\.0 V·s/rad; it must"),
        (edited({"ti": [0.2, "x", 0.1]}, "pid"), r"^pid gain ti of joint 2 is 'x'; it must be"),
        (TEXT.replace("ti: [0.225,", "ti: [.nan,"), r"^pid gain ti of joint 1 is nan s; it must"),
        (edited({"pd": [84, 2]}), r"^pd presets must be a mapping of gains"),
        ("- pd\n- pid\n", r"^gain presets must be a mapping of law names"),
        ("pd: [", r"^gain presets are not valid YAML"),
    ],
)
def test_bad_presets_are_refused_naming_law_key_and_joint(text: str, message: str) -> None:
    with pytest.raises(GainError, match=message):
        parse_presets(text)


def test_only_computed_torque_holds_an_internal_model_of_the_arm() -> None:
    # The mismatch scenario (gravity × 0.5 in the law's model) applies to these two only.
    assert [n for n in law_names() if law_info(n).internal_model] == list(CHAPTER_6)


def test_the_model_variant_reaches_a_model_based_laws_gains_only() -> None:
    # The mismatch scenario's gravity × 0.5 is carried by ModelGains; PdGains has no model.
    half = ModelVariant(gravity=0.5)
    optimal = make_law("optimal", 2, model=half)
    assert isinstance(optimal.gains, ModelGains)  # type: ignore[attr-defined]
    assert optimal.gains.variant == half  # type: ignore[attr-defined]
    assert make_law("pd", 2, model=half).gains == PdGains(84.0, 2.38)  # type: ignore[attr-defined]


class _Estimator:
    health = RlsHealth(updates=7, bounded=1, last_event="covariance scaled back")


class _FallingBack:
    fault = "design on estimate gave an unstable controller; keeping the last good gains"
    estimator = _Estimator()


def test_law_condition_reports_a_laws_fallback_and_its_estimators_health() -> None:
    values = law_condition(_FallingBack())
    assert values["law_fault"] == _FallingBack.fault
    assert (values["estimator_updates"], values["estimator_bounded"]) == ("7", "1")
    assert values["estimator_event"] == "covariance scaled back"
    assert law_condition(make_law("pid", 1)) == {}  # a fixed law reports nothing extra


def test_only_pure_computed_torque_is_feedforward_only_and_cannot_home() -> None:
    assert [n for n in law_names() if law_info(n).feedforward_only] == ["computed_torque"]
    with pytest.raises(LawError, match="computed_torque is feedforward only"):
        joint_controller(2, "computed_torque", homing=HomingSettings())
    check_homing("computed_torque_apd")  # its feedback layer can follow the search

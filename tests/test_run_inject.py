"""``puma run --inject`` specs (puma_bringup.inject): what each becomes, what is refused."""

from __future__ import annotations

import re

import pytest

from puma_bringup.inject import InjectionError, Injections, ProcessFault, parse_injections
from puma_sim.board import LinkFaults


def test_each_kind_of_spec_becomes_its_fault() -> None:
    injections = parse_injections([
        "kill:dsp2@2.0", "stall:board@1.5+0.1", "drop:dac3=0.2", "delay:encoder1=2ms",
        "noise:adc=3lsb", "nan:law1@2.5",
    ], seed=4)
    assert injections == Injections(
        processes=(ProcessFault("kill", "dsp2", 2.0), ProcessFault("stall", "board", 1.5, 0.1)),
        link=LinkFaults(drop_dac=(0.0, 0.0, 0.2), adc_noise_lsb=3, seed=4),
        encoder_delay_s=(0.002, 0.0, 0.0),  # 2 ms
        nan_at_s=(2.5, None, None),
    )
    assert injections.any


def test_no_spec_injects_nothing() -> None:
    assert not parse_injections([]).any


def test_a_second_spec_for_the_same_link_is_refused_naming_both() -> None:
    # Before, the later one silently replaced the earlier; now neither is guessed at.
    with pytest.raises(InjectionError, match=r"'drop:encoder2=0\.1' sets the same fault"):
        parse_injections(["drop:encoder2=0.1", "drop:encoder2=0.3"])
    assert parse_injections(["drop:encoder2=0.1", "drop:encoder3=0.3"]).link.drop_encoder == (
        0.0, 0.1, 0.3
    )


@pytest.mark.parametrize(
    ("spec", "why"),
    [
        ("kill:dsp4@1", "no node 'dsp4'"),
        ("kill:dsp2", "not a fault this run can inject"),  # no time
        ("stall:board@1.5", "not a fault this run can inject"),  # no duration
        ("drop:dac4=0.1", "not a fault this run can inject"),  # no joint 4
        ("drop:dac1=1.5", "probability 1.5 is above 1"),
        ("drop:dac1=-0.1", "not a fault this run can inject"),
        ("delay:encoder1=2s", "not a fault this run can inject"),  # ms only
        ("noise:adc=1.5lsb", "not a fault this run can inject"),
        ("nan:law1@soon", "not a fault this run can inject"),
        ("gremlins", "not a fault this run can inject"),
    ],
)
def test_a_bad_spec_is_refused_naming_it_and_the_forms(spec: str, why: str) -> None:
    with pytest.raises(InjectionError, match=re.escape(f"--inject {spec!r}: {why}")) as caught:
        parse_injections([spec])
    assert "the forms are kill:NODE@T, stall:NODE@T+D" in str(caught.value)

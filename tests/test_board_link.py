"""Injected link faults on the emulated card (puma_sim.board.link): lost words, pot noise."""

from __future__ import annotations

import re
from collections.abc import Sequence
from typing import NamedTuple

import pytest

from puma_description.board import load_board_spec
from puma_msgs_py.codecs.messages import CommandWords
from puma_sim.board import Board, BoardInputError, LinkFaults

SPEC = load_board_spec()
H_NS = 5_000_000
Q = (0.1, -0.2, 0.3)


def board(faults: LinkFaults | None = None) -> Board:
    b = Board(SPEC, Q, preset=True, link=faults)
    b.set_brake_enable(True)
    return b


class Step(NamedTuple):
    """What one step showed."""

    delivered: tuple[bool, ...]
    pots: tuple[int, ...]
    words: tuple[int, int, int]
    tripped: bool


def run(b: Board, steps: int, order: Sequence[int] = (1, 2, 3)) -> list[Step]:
    """Every step of ``b``, the DSPs replying 100·j in ``order``."""
    trace = []
    for k in range(steps):
        sensors = b.sense(k * H_NS, Q)
        for j in order:
            b.command(j, CommandWords(k * H_NS, 100 * j, False))
        out = b.actuate()
        pots = tuple(s.pot_adc for s in sensors)
        trace.append(Step(b.delivered, pots, out.dac_words, out.tripped))
    return trace


def test_a_healthy_link_changes_nothing() -> None:
    assert not LinkFaults().active
    assert run(board(LinkFaults()), 20) == run(board(None), 20)


def test_a_joint_whose_every_reply_is_lost_reads_0_and_is_never_watched() -> None:
    # drop_dac = 1 on joint 2: its words never reach the DAC. The watchdog arms on a joint's
    # first fresh word, so joint 2 counts as a DSP still starting up, never as a silent one.
    trace = run(board(LinkFaults(drop_dac=(0.0, 1.0, 0.0))), 5)
    assert all(s.words[1] == 0 for s in trace)  # never taken: the DAC reads 0
    assert [s.tripped for s in trace] == [False] * 5  # never armed: not "silent"


def test_a_watched_joint_whose_replies_are_lost_trips_after_three_periods() -> None:
    faults = LinkFaults(drop_dac=(0.0, 0.5, 0.0), seed=3)
    trace = run(board(faults), 400)
    # p = 0.5 per step: three losses in a row come within 400 steps (P(none) < 1e-20).
    assert any(s.tripped for s in trace)


def test_lost_samples_are_flagged_undelivered_with_the_given_probability() -> None:
    trace = run(board(LinkFaults(drop_encoder=(1.0, 0.0, 0.25), seed=1)), 2000)
    delivered = [s.delivered for s in trace]
    assert all(not d[0] and d[1] for d in delivered)  # p = 1 and p = 0 exactly
    share = sum(not d[2] for d in delivered) / len(delivered)
    assert 0.2 < share < 0.3  # p = 0.25; binomial sd √(0.25·0.75/2000) ≈ 0.01


def test_pot_noise_stays_within_its_lsb_and_is_deterministic() -> None:
    clean = run(board(), 1)[0].pots
    noisy = run(board(LinkFaults(adc_noise_lsb=3, seed=7)), 300)
    offsets = {p - c for s in noisy for p, c in zip(s.pots, clean, strict=True)}
    assert offsets == {-3, -2, -1, 0, 1, 2, 3}  # uniform on [−3, 3]: all 7 appear in 900 draws
    assert run(board(LinkFaults(adc_noise_lsb=3, seed=7)), 300) == noisy
    assert run(board(LinkFaults(adc_noise_lsb=3, seed=8)), 300) != noisy


def test_the_decisions_do_not_depend_on_the_order_the_replies_arrive_in() -> None:
    # The graph's board gets the DSPs' replies in any order; its draws must not follow them.
    faults = LinkFaults(drop_encoder=(0.3, 0.3, 0.3), drop_dac=(0.3, 0.3, 0.3), seed=5)
    assert run(board(faults), 200, (1, 2, 3)) == run(board(faults), 200, (3, 1, 2))


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"drop_dac": (0.0, 1.5, 0.0)}, "drop_dac of joint 2 is 1.5; it must lie in [0, 1]"),
        ({"drop_encoder": (0.1, 0.2)}, "drop_encoder needs 3 probabilities"),
        ({"adc_noise_lsb": -1}, "adc_noise_lsb is -1; it must be an integer >= 0"),
        ({"adc_noise_lsb": 2.5}, "adc_noise_lsb is 2.5"),
    ],
)
def test_bad_link_faults_are_refused_naming_the_value(
    kwargs: dict[str, object], message: str
) -> None:
    with pytest.raises(BoardInputError, match=re.escape(message)):
        LinkFaults(**kwargs)  # type: ignore[arg-type]

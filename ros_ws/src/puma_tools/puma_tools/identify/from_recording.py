"""Identification data from a run: its recorded counter and DAC words (thesis §8.4).

The thesis identified the robot from what its new hardware captured while the joints tracked a
trajectory: the control commands and the counters. A recording holds exactly those, per joint:
``/board/joint{j}/sensors`` (the counter word, pot word and ARMED STATUS of step k, stamped
k·h) and ``/board/joint{j}/command`` (the DSP's DAC word for step k, stamped with the same
k·h). :func:`read_words` lines them up on the steps every joint's sensors were recorded for;
:func:`recording_samples` converts them (:mod:`~puma_tools.identify.words`).

* A step with no command of a joint takes the previous word, as the card holds it (counted in
  :attr:`RecordedWords.held`); a repeated answer is ignored (the first one counts).
* The steps must follow one another: a gap of more than 1.5 periods in the sensors is refused
  (a lost step would shift every later sample by one period). Wall-clock recordings are stamped
  with the ROS time of each step; their jitter is accepted and the period is the median.

:func:`run_samples` takes the same words from the offline loop in memory
(:class:`~puma_bringup.offline.StepTrace`), so a run and its recording give the same samples.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from puma_analysis.arm_view import arm_view
from puma_analysis.baginfo import open_recording
from puma_bag import deserialize
from puma_bringup.offline import StepTrace, run_offline
from puma_bringup.options import RunOptions
from puma_description.board import load_board_spec
from puma_description.parameters import load_parameters
from puma_msgs_py import topics
from puma_msgs_py.codecs import stamp_to_ns
from puma_tools.identify.errors import IdentifyError
from puma_tools.identify.experiment import JOINTS, JointSamples
from puma_tools.identify.words import hardware_series

IntArray = npt.NDArray[np.int64]
GAP = 1.5
"""A sensor interval longer than this many periods is a lost step (refused)."""


@dataclass(frozen=True)
class RecordedWords:
    """A run's words per step (n, 3): counter, pot, ARMED STATUS, DAC; stamps (n,) ns;
    ``truncation``: the reader's sentence when the file is cut short (only what it recovered
    is here), else ``""``."""

    name: str
    h: float
    stamp_ns: IntArray
    encoder: IntArray
    pot: IntArray
    armed: npt.NDArray[np.bool_]
    dac: IntArray
    held: int = 0
    truncation: str = ""


def read_words(path: str | Path) -> RecordedWords:
    """The sensor and command words of the recording at ``path``; see the module."""
    sensors: list[dict[int, tuple[int, int, bool]]] = [{} for _ in JOINTS]
    commands: list[dict[int, int]] = [{} for _ in JOINTS]
    by_topic = {topics.sensors_topic(j): j for j in JOINTS}
    by_topic.update({topics.command_topic(j): -j for j in JOINTS})
    with open_recording(path) as recorded:
        bag = arm_view(recorded)  # a namespaced arm's under the root's names
        truncation = bag.status if bag.truncated else ""
        for message in bag.messages(tuple(by_topic)):
            j = by_topic[message.topic]
            msg = deserialize(message.data, message.type)
            p, stamp = msg.position, stamp_to_ns(msg.header.stamp)
            if j > 0 and len(p) >= 4:
                sensors[j - 1].setdefault(stamp, (round(p[0]), round(p[1]), p[3] != 0.0))
            elif j < 0 and len(p) >= 1:
                commands[-j - 1].setdefault(stamp, round(p[0]))
    name = Path(path).name
    for j in JOINTS:
        if not sensors[j - 1]:
            raise IdentifyError(f"{name} has no message on {topics.sensors_topic(j)}")
        if not commands[j - 1]:
            raise IdentifyError(f"{name} has no message on {topics.command_topic(j)}")
    common = sorted(set(sensors[0]) & set(sensors[1]) & set(sensors[2]))
    if len(common) < 3:
        raise IdentifyError(f"{name} has {len(common)} steps with all three joints' sensors")
    stamps = np.asarray(common, dtype=np.int64)
    steps = np.diff(stamps)
    h_ns = float(np.median(steps))
    gaps = np.flatnonzero(steps > GAP * h_ns)
    if gaps.size:
        k = int(gaps[0])
        raise IdentifyError(
            f"{name}: the sensors skip from t = {stamps[k] / 1e9:.3f} s to "
            f"{stamps[k + 1] / 1e9:.3f} s ({gaps.size} gap(s)); identification needs every step"
        )
    n = len(common)
    encoder = np.empty((n, 3), dtype=np.int64)
    pot = np.empty((n, 3), dtype=np.int64)
    armed = np.empty((n, 3), dtype=bool)
    dac = np.empty((n, 3), dtype=np.int64)
    held = 0
    for j in range(3):
        word = 0
        for k, stamp in enumerate(common):
            encoder[k, j], pot[k, j], armed[k, j] = sensors[j][stamp]
            if stamp in commands[j]:
                word = commands[j][stamp]
            else:
                held += 1
            dac[k, j] = word
    return RecordedWords(name, h_ns / 1e9, stamps, encoder, pot, armed, dac, held, truncation)


def samples_of(
    words: RecordedWords, joints: Sequence[int] = JOINTS, source: str | None = None
) -> dict[int, JointSamples]:
    """The joints' samples of ``words`` (angles from the counters, volts from the DAC words)."""
    series = hardware_series(
        words.encoder, words.dac, load_board_spec(), load_parameters(), words.armed, words.pot
    )
    label = source if source is not None else f"recording {words.name}"
    return {
        j: JointSamples(j, words.h, series.q[:, j - 1].copy(), series.u[:, j - 1].copy(),
                        series.q, label)
        for j in joints
    }


def recording_samples(
    path: str | Path, joints: Sequence[int] = JOINTS
) -> dict[int, JointSamples]:
    """The identification samples of the recording at ``path``, for ``joints``."""
    return samples_of(read_words(path), joints)


def run_samples(
    options: RunOptions, joints: Sequence[int] = JOINTS
) -> tuple[dict[int, JointSamples], RecordedWords]:
    """Run ``options`` offline (hardware sensors) and take the samples from its words in
    memory, as a recording of the run would give them; also the words."""
    if options.sensors != "hardware":
        raise IdentifyError(f"sensors {options.sensors!r}: only a hardware-word run has words")
    rows: list[tuple[int, list[int]]] = []
    last = [0, 0, 0]
    held = 0

    def observe(trace: StepTrace) -> None:
        nonlocal held
        for j, command in enumerate(trace.commands):
            if command is None:  # a lost sample: no reply, the card holds the last word
                held += 1
            else:
                last[j] = command.dac_word
        rows.append((trace.now_ns, [
            *(s.encoder_count for s in trace.sensors), *(s.pot_adc for s in trace.sensors),
            *(int(s.armed) for s in trace.sensors), *last,
        ]))

    record = run_offline(options, observe)
    table = np.asarray([row for _, row in rows], dtype=np.int64)
    words = RecordedWords(
        f"offline {options.scenario} {options.law}", float(record.plan.scenario.h),
        np.asarray([stamp for stamp, _ in rows], dtype=np.int64), table[:, 0:3],
        table[:, 3:6], table[:, 6:9] != 0, table[:, 9:12], held,
    )
    return samples_of(words, joints, f"offline run {options.scenario} {options.law}"), words


__all__ = ["GAP", "RecordedWords", "read_words", "recording_samples", "run_samples", "samples_of"]

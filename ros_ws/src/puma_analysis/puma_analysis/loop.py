"""The control loop as a recording shows it: ticks, unanswered / repeated / late steps, timing.

Every message of the loop carries the step it belongs to in ``header.stamp`` (k·h), and the
recorder stores each message's receive time on the clock in use as its log time (simulated
time in lockstep runs, so there its timing figures are exact zeros by construction). From those:

* **ticks**: ``/board/joint{j}/command`` messages, one per DSP answer (``puma run``'s ticks);
* **steps**: distinct ``/joint_states`` stamps (the plant's recorded steps); **lost steps**:
  stamps missing between the first and the last one, when the stamps lie on the k·h grid
  (lockstep runs; wall-clock runs stamp the ROS time of each step);
* **missed steps** of a joint: plant steps between its first and last answer that no command
  answers (stamp k·h never seen); **repeated**: answers to a step already answered;
* **late** answers: received by the recorder one period h or more after their step began
  (log time − stamp ≥ h), too late to be applied in their own step; **latency** = log time −
  stamp (ms, p99 and max, "p99" as :mod:`puma_dsp.loopstats` takes it: the ⌈0.99·n⌉-th value);
* **interval jitter**: |Δ receive time of successive ``/joint_states`` − h| (ms);
* **control volts**: each DAC word through the ×4 amplifier (:func:`puma_msgs_py.codecs.
  dac_words_to_volts` with the board's :class:`~puma_msgs_py.codecs.DacSpec`), peak |V| and the
  words at either rail;
* **reported**: the DSPs' own last ``/diagnostics`` figures (ticks, missed periods, jitter).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any, Final

import numpy as np
import numpy.typing as npt

from puma_bag import BagMessage, deserialize
from puma_msgs_py import topics
from puma_msgs_py.codecs import DacSpec, dac_words_to_volts, stamp_to_ns

IntArray = npt.NDArray[np.int64]
FloatArray = npt.NDArray[np.float64]
_NS_PER_MS: Final = 1e6
_COMMANDS: Final = {topics.command_topic(j): j for j in topics.JOINTS}
_DSP_NAMES: Final = tuple(f"dsp{j}" for j in topics.JOINTS)


@dataclass(frozen=True)
class CommandSeries:
    """One joint's DSP answers in log-time order: the step each answers (ns), its receive time
    at the recorder (ns), the DAC word (−2048 … 2047) and ARM RESET."""

    joint: int
    stamp_ns: IntArray
    log_ns: IntArray
    dac_word: IntArray
    arm_reset: npt.NDArray[np.bool_]


@dataclass(frozen=True)
class LoopRecording:
    """The loop's messages, decoded: ``/joint_states`` stamps and receive times (ns), the three
    joints' commands, ``/plant/motor_volts`` (stamps ns, volts (n, 3) V), the DSPs' last
    reported ``/diagnostics`` values, and whether ``/clock`` was recorded (simulated time)."""

    state_stamp_ns: IntArray
    state_log_ns: IntArray
    commands: tuple[CommandSeries, ...]
    volts_stamp_ns: IntArray
    volts: FloatArray
    dsp_reports: Mapping[str, Mapping[str, str]]
    sim_clock: bool


class LoopCollector:
    """Collects the loop's messages (:attr:`topics`, fed in log-time order) into a
    :class:`LoopRecording`. ``/joint_states`` gives only its receive time here: its stamps
    are decoded once, by :class:`puma_analysis.recording.RunCollector`, and passed to
    :meth:`recording`. ``volts``: take ``/plant/motor_volts`` too (only the figures use it).
    ``/clock`` is not read: whether the recording has it is enough (the bag's counts tell)."""

    def __init__(self, *, volts: bool = True) -> None:
        self._decode_volts = volts
        #: The topics to feed to :meth:`add`.
        self.topics: tuple[str, ...] = (
            topics.JOINT_STATES, topics.DIAGNOSTICS, *_COMMANDS,
            *((topics.MOTOR_VOLTS,) if volts else ()),
        )
        self._state_log: list[int] = []
        self._commands: dict[int, tuple[list[int], list[int], list[float], list[float]]] = {
            j: ([], [], [], []) for j in topics.JOINTS
        }
        self._volts_stamp: list[int] = []
        self._volts: list[list[float]] = []
        self._reports: dict[str, dict[str, str]] = {}

    def add(self, message: BagMessage) -> None:
        """Take one recorded message (topics other than :attr:`topics` are ignored).

        A command without its two words (a layout fault the board refuses) still counts as a
        tick, with word 0.
        """
        topic = message.topic
        joint = _COMMANDS.get(topic)
        if joint is not None:
            msg = deserialize(message.data, message.type)
            stamps, logs, words, resets = self._commands[joint]
            stamps.append(stamp_to_ns(msg.header.stamp))
            logs.append(message.log_time)
            position = msg.position
            words.append(position[0] if len(position) else 0.0)
            resets.append(position[1] if len(position) > 1 else 0.0)
        elif topic == topics.JOINT_STATES:
            self._state_log.append(message.log_time)
        elif topic == topics.MOTOR_VOLTS and self._decode_volts:
            msg = deserialize(message.data, message.type)
            if len(msg.effort) == len(topics.JOINTS):
                self._volts_stamp.append(stamp_to_ns(msg.header.stamp))
                self._volts.append(msg.effort.tolist())
        elif topic == topics.DIAGNOSTICS:
            for status in deserialize(message.data, message.type).status:
                if status.name in _DSP_NAMES:
                    self._reports[status.name] = {kv.key: kv.value for kv in status.values}

    def recording(self, state_stamp_ns: Sequence[int], *, sim_clock: bool) -> LoopRecording:
        """The collected loop, with the ``/joint_states`` stamps (ns) in arrival order;
        ``sim_clock``: the recording has ``/clock`` messages (simulated time)."""
        if len(state_stamp_ns) != len(self._state_log):
            raise ValueError(
                f"{len(state_stamp_ns)} /joint_states stamps given for "
                f"{len(self._state_log)} received messages"
            )
        commands = []
        for joint, (stamps, logs, words, resets) in self._commands.items():
            commands.append(CommandSeries(
                joint,
                np.asarray(stamps, dtype=np.int64),
                np.asarray(logs, dtype=np.int64),
                np.rint(np.asarray(words, dtype=np.float64)).astype(np.int64),
                np.asarray(resets, dtype=np.float64) != 0.0,
            ))
        return LoopRecording(
            np.asarray(state_stamp_ns, dtype=np.int64),
            np.asarray(self._state_log, dtype=np.int64),
            tuple(commands),
            np.asarray(self._volts_stamp, dtype=np.int64),
            np.asarray(self._volts, dtype=np.float64).reshape(-1, len(topics.JOINTS)),
            self._reports,
            sim_clock,
        )


def _p99_max_ms(values_ns: npt.ArrayLike) -> tuple[float | None, float | None]:
    values = np.asarray(values_ns, dtype=np.float64)
    if values.size == 0:
        return None, None
    p99 = float(np.percentile(values, 99.0, method="inverted_cdf"))
    return p99 / _NS_PER_MS, float(values.max()) / _NS_PER_MS


@dataclass(frozen=True, slots=True)
class JointLoop:
    """One joint's answers: counts, latency (ms) and the commanded volts (V) of its DAC words.

    ``ticks`` counts every answer; ``idle_ticks`` those received while the plant was not
    stepping (after its last state, e.g. a wall-clock DSP re-answering the last sample until it
    is stopped), which the other counts and the latency leave out.
    """

    joint: int
    ticks: int
    idle_ticks: int
    missed_steps: int
    repeated_steps: int
    late_steps: int | None
    latency_p99_ms: float | None
    latency_max_ms: float | None
    peak_volts: float | None
    saturated_words: int

    def as_dict(self) -> dict[str, Any]:
        """JSON form."""
        return asdict(self)


@dataclass(frozen=True)
class LoopFigures:
    """The loop's figures (see the module docstring): totals over the joints, then per joint.

    ``clock``: ``"sim"`` when ``/clock`` was recorded (lockstep, simulated time), ``"wall"``
    otherwise, ``None`` with no loop message at all. ``h_s`` is the sampling period the figures
    use (s), ``None`` when the recording shows none; the figures that need it are then ``None``.
    ``reported`` sums the DSPs' last reports (ticks, missed periods; worst jitter, ms), ``None``
    without any.
    """

    clock: str | None
    h_s: float | None
    steps: int
    lost_steps: int | None
    ticks: int
    idle_ticks: int
    missed_steps: int
    repeated_steps: int
    late_steps: int | None
    latency_p99_ms: float | None
    latency_max_ms: float | None
    interval_jitter_p99_ms: float | None
    interval_jitter_max_ms: float | None
    joints: tuple[JointLoop, ...]
    reported: dict[str, Any] | None = field(default=None)

    def as_dict(self) -> dict[str, Any]:
        """JSON form (the ``loop`` object of ``puma report --json``)."""
        return {**asdict(self), "joints": [j.as_dict() for j in self.joints]}


def period_ns(stamp_ns: npt.ArrayLike) -> int | None:
    """The median step between sorted distinct stamps (ns, rounded), ``None`` if fewer than 2.

    On a k·h grid with a few steps missing that is h exactly; for wall-clock stamps, about h.
    """
    steps = np.diff(np.unique(np.asarray(stamp_ns, dtype=np.int64)))
    if steps.size == 0:
        return None
    return round(float(np.median(steps)))


def _joint_loop(
    series: CommandSeries, steps: IntArray, running: npt.NDArray[np.bool_],
    h_ns: int | None, dac: DacSpec,
) -> JointLoop:
    """``steps``: the plant's distinct stamps; ``running``: per answer, received while the
    plant was stepping."""
    stamps = series.stamp_ns[running]
    answered = np.unique(stamps)
    missed = 0
    if answered.size:
        window = steps[(steps >= answered[0]) & (steps <= answered[-1])]
        missed = int(np.count_nonzero(~np.isin(window, answered, assume_unique=True)))
    latency = series.log_ns[running] - stamps
    p99, worst = _p99_max_ms(latency)
    late = None if h_ns is None else int(np.count_nonzero(latency >= h_ns))
    # Out-of-range words (which the board refuses) would be drawn at the rail.
    words = np.clip(series.dac_word, dac.word_min, dac.word_max)
    volts = dac_words_to_volts(words, dac)
    saturated = int(np.count_nonzero((words == dac.word_min) | (words == dac.word_max)))
    ticks = int(series.stamp_ns.size)
    return JointLoop(
        series.joint, ticks, ticks - int(stamps.size), missed, int(stamps.size - answered.size),
        late, p99, worst, float(np.max(np.abs(volts))) if volts.size else None, saturated,
    )


def dsp_report_totals(reports: Mapping[str, Mapping[str, str]]) -> dict[str, Any] | None:
    """Sum the DSPs' own ``/diagnostics`` values (name → values): ``dsps``, ``ticks``,
    ``missed`` (periods), and the worst ``jitter_p99_ms`` / ``jitter_max_ms``; None if none."""
    if not reports:
        return None

    def number(values: Mapping[str, str], key: str) -> float | None:
        try:
            return float(values[key])
        except (KeyError, ValueError):
            return None

    jitters = {
        key: [v for r in reports.values() if (v := number(r, key)) is not None]
        for key in ("jitter_p99_ms", "jitter_max_ms")
    }
    return {
        "dsps": sorted(reports),
        "ticks": int(sum(number(r, "ticks") or 0.0 for r in reports.values())),
        "missed": int(sum(number(r, "missed") or 0.0 for r in reports.values())),
        **{key: max(values) if values else None for key, values in jitters.items()},
    }


def _has_loop(recording: LoopRecording) -> bool:
    return bool(recording.state_log_ns.size or any(c.stamp_ns.size for c in recording.commands))


def running_answers(
    recording: LoopRecording, h_ns: int | None
) -> list[npt.NDArray[np.bool_]]:
    """Per joint's :class:`CommandSeries`, which answers were received while the plant was
    stepping: from the receive time of its first recorded state to that of its last plus
    ``h_ns`` (plus nothing without h); all of them without a recorded state. The others are
    idle ticks, left out of every count, the latency and the figures."""
    logs = recording.state_log_ns
    if not logs.size:
        return [np.ones(c.log_ns.size, dtype=np.bool_) for c in recording.commands]
    first, end = logs.min(), logs.max() + (h_ns or 1)
    return [(c.log_ns >= first) & (c.log_ns < end) for c in recording.commands]


def loop_figures(
    recording: LoopRecording, h_ns: int | None = None, dac: DacSpec | None = None
) -> LoopFigures:
    """The figures of ``recording``; ``h_ns``: the sampling period (ns), ``None`` = the most
    common step of the ``/joint_states`` stamps; ``dac``: the DAC and amplifier the words
    drove (``None`` = the shipped board's, ``puma_description/data/board.yaml``).

    The plant is stepping from the receive time of its first recorded state to that of its
    last plus h (plus nothing without h); answers received outside that window are idle ticks.
    """
    if dac is None:
        from puma_description.board import load_board_spec  # noqa: PLC0415 - parses YAML; only here

        dac = load_board_spec().dac
    steps = np.unique(recording.state_stamp_ns)
    h = period_ns(steps) if h_ns is None else h_ns
    lost: int | None = None  # only on a k·h grid (lockstep stamps; wall runs stamp ROS time)
    if h is not None and steps.size and not np.any((steps - steps[0]) % h):
        lost = int((steps[-1] - steps[0]) // h) + 1 - int(steps.size)
    logs = recording.state_log_ns
    masks = running_answers(recording, h)
    joints = tuple(
        _joint_loop(c, steps, m, h, dac) for c, m in zip(recording.commands, masks, strict=True)
    )
    latency = np.concatenate([
        np.zeros(0, dtype=np.int64),
        *(c.log_ns[m] - c.stamp_ns[m] for c, m in zip(recording.commands, masks, strict=True)),
    ])
    p99, worst = _p99_max_ms(latency)
    jitter_p99 = jitter_max = None
    if h is not None and logs.size > 1:
        jitter_p99, jitter_max = _p99_max_ms(np.abs(np.diff(logs) - h))
    return LoopFigures(
        clock="sim" if recording.sim_clock else "wall" if _has_loop(recording) else None,
        h_s=None if h is None else h / 1e9,
        steps=int(steps.size),
        lost_steps=lost,
        ticks=sum(j.ticks for j in joints),
        idle_ticks=sum(j.idle_ticks for j in joints),
        missed_steps=sum(j.missed_steps for j in joints),
        repeated_steps=sum(j.repeated_steps for j in joints),
        late_steps=None if h is None else sum(j.late_steps or 0 for j in joints),
        latency_p99_ms=p99,
        latency_max_ms=worst,
        interval_jitter_p99_ms=jitter_p99,
        interval_jitter_max_ms=jitter_max,
        joints=joints,
        reported=dsp_report_totals(recording.dsp_reports),
    )


__all__ = [
    "CommandSeries",
    "JointLoop",
    "LoopCollector",
    "LoopFigures",
    "LoopRecording",
    "dsp_report_totals",
    "loop_figures",
    "period_ns",
    "running_answers",
]

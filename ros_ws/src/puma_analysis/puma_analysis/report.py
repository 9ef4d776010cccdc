"""A recorded run's report: ``puma run``'s tracking metrics and what the recording tells of the
loop, from one pass over the file (no rclpy; messages decoded by :func:`puma_bag.deserialize`).

The metrics are :meth:`puma_analysis.recording.RecordedRun.metrics` of the run built by
:class:`~puma_analysis.recording.RunCollector`, the very code ``puma run`` prints its figures
with, so a report and the run that made the recording agree to the last bit. The loop figures
are :func:`puma_analysis.loop.loop_figures`. Every time it gives is s from the recording's
:func:`~puma_analysis.timeorigin.time_origin`, the first move's start.

A file a killed run left behind is reported as far as it was recovered: the notes say that it
is truncated, how much was read, and what that means for the figures (a move cut short has no
settled static error; a recording that lost its setpoint table has no metrics). A complete file
that lacks the setpoints or the joint states is not a run's recording: :class:`RecordingError`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from puma_analysis.loop import LoopCollector, LoopFigures, LoopRecording, loop_figures
from puma_analysis.metrics import JointMetrics
from puma_analysis.recording import RecordedRun, RecordingError, RunCollector
from puma_analysis.timeorigin import OriginCollector, TimeOrigin, time_origin
from puma_bag import BagReader
from puma_msgs_py import topics
from puma_msgs_py.codecs import DacSpec

_NS_PER_S = 1_000_000_000


@dataclass(frozen=True)
class RunReport:
    """What ``puma report`` prints: the file's status, the move, the metrics, the loop, notes.

    ``run`` is ``None`` (and ``metrics`` empty) when a truncated file lost what the metrics
    need; ``loop_recording`` holds the decoded loop for the figures; ``origin`` is the instant
    (on the run's clock) every time of the report and the figures counts from.
    """

    path: str
    status: str
    truncated: bool
    duration_s: float
    run: RecordedRun | None
    metrics: tuple[JointMetrics, ...]
    loop: LoopFigures
    loop_recording: LoopRecording
    notes: tuple[str, ...]
    origin: TimeOrigin

    def move_summary(self) -> dict[str, Any] | None:
        """The measured move: start and end (s from :attr:`origin`), setpoints, h (s), states
        recorded inside it."""
        if self.run is None:
            return None
        move = self.run.move
        h_ns = int(move.t_ns[1] - move.t_ns[0]) if len(move.t_ns) > 1 else None
        _, measured = self.run.move_samples()
        return {
            "start_s": self.origin.second(move.start_ns),
            "end_s": self.origin.second(move.start_ns + int(move.t_ns[-1])),
            "setpoints": len(move.t_ns),
            "h_s": None if h_ns is None else h_ns / _NS_PER_S,
            "recorded_states": len(measured),
        }

    def as_dict(self) -> dict[str, Any]:
        """The JSON form of ``puma report --json``; ``joints`` as in ``puma run --json``."""
        return {
            "recording": self.path,
            "status": self.status,
            "truncated": self.truncated,
            "duration_s": self.duration_s,
            "time_origin": self.origin.as_dict(),
            "move": self.move_summary(),
            "joints": [m.as_dict() for m in self.metrics],
            "loop": self.loop.as_dict(),
            "notes": list(self.notes),
        }


def _move_notes(run: RecordedRun, origin: TimeOrigin) -> list[str]:
    move = run.move
    end_ns = move.start_ns + int(move.t_ns[-1])
    last_ns = int(run.stamp_ns[-1])
    if last_ns >= end_ns:
        return []
    return [
        f"the recording stops at {origin.second(last_ns):.3f} s, before the move ends at "
        f"{origin.second(end_ns):.3f} s: static |e| is the error of the last recovered state, "
        "not the settled error"
    ]


def build_report(
    bag: BagReader, dac: DacSpec | None = None, *, motor_volts: bool = True
) -> RunReport:
    """Read ``bag`` once and report it; ``dac``: the board's DAC (``None`` = the shipped one);
    ``motor_volts``: decode ``/plant/motor_volts`` in full for the figures (else only stamps).

    Raises :class:`RecordingError` for a complete file without setpoints or joint states, and
    :class:`puma_bag.DecodeError` for a message that does not decode.
    """
    run_collector, loop_collector = RunCollector(), LoopCollector(volts=motor_volts)
    origin_collector = OriginCollector()
    wanted = {*RunCollector.TOPICS, *loop_collector.topics, *OriginCollector.TOPICS}
    for message in bag.messages(wanted):
        run_collector.add(message)
        loop_collector.add(message)
        origin_collector.add(message)
    origin = time_origin(origin_collector.move_start_ns, run_collector.stamp_ns)
    notes: list[str] = []
    run: RecordedRun | None = None
    metrics: tuple[JointMetrics, ...] = ()
    try:
        run = run_collector.run(bag.name)
        metrics = tuple(run.metrics())
    except RecordingError as error:
        if not bag.truncated:
            raise
        notes.append(f"no tracking metrics ({error})")
        run = None
    if bag.truncated:
        notes.insert(0, "the file is truncated: every figure covers the recovered part only")
    if run is not None and metrics:
        notes.extend(_move_notes(run, origin))
    move = run_collector.move
    h_ns = int(move.t_ns[1] - move.t_ns[0]) if move is not None and len(move.t_ns) > 1 else None
    clock = bag.topics.get(topics.CLOCK)
    loop_recording = loop_collector.recording(
        run_collector.stamp_ns, sim_clock=clock is not None and clock.message_count > 0
    )
    return RunReport(
        path=bag.name,
        status=bag.status,
        truncated=bag.truncated,
        duration_s=bag.duration_ns / _NS_PER_S,
        run=run,
        metrics=metrics,
        loop=loop_figures(loop_recording, h_ns, dac),
        loop_recording=loop_recording,
        notes=tuple(notes),
        origin=origin,
    )


def _ms(value: float | None) -> str:
    return "—" if value is None else f"{value:.3f} ms"


def _loop_lines(loop: LoopFigures) -> list[str]:
    per_joint = " ".join(str(j.ticks) for j in loop.joints)
    late = "—" if loop.late_steps is None else str(loop.late_steps)
    volts = " / ".join("—" if j.peak_volts is None else f"{j.peak_volts:.2f}" for j in loop.joints)
    saturated = " / ".join(str(j.saturated_words) for j in loop.joints)
    return [
        f"loop: {loop.ticks} ticks ({per_joint}; {loop.idle_ticks} while the plant was idle), "
        f"{loop.steps} steps ({'—' if loop.lost_steps is None else loop.lost_steps} lost), "
        f"{loop.missed_steps} missed, "
        f"{loop.repeated_steps} repeated, {late} late",
        "timing: none in simulated time (every answer is logged at its step's stamp)"
        if loop.clock == "sim" else
        f"timing (wall time): answer latency p99 {_ms(loop.latency_p99_ms)}, max "
        f"{_ms(loop.latency_max_ms)}; /joint_states interval jitter p99 "
        f"{_ms(loop.interval_jitter_p99_ms)}, max {_ms(loop.interval_jitter_max_ms)}",
        f"control: peak |V| {volts} V, {saturated} words at a rail",
    ]


def format_report(report: RunReport) -> str:
    """The text of ``puma report``: status, move, the metrics table of ``puma run``, loop."""
    lines = [report.status, f"t = 0 s: {report.origin.sentence}, "
             f"{report.origin.as_dict()['clock']} s on the run's clock"]
    move = report.move_summary()
    if move is not None:
        h = "—" if move["h_s"] is None else f"{move['h_s'] * 1e3:g} ms"
        lines.append(
            f"move: {move['setpoints']} setpoints from {move['start_s']:.3f} s to "
            f"{move['end_s']:.3f} s (h = {h}), {move['recorded_states']} recorded states in it"
        )
    if report.metrics:
        lines.append(f"{'joint':>5}  {'peak |e| rad':>13}  {'static |e| rad':>14}  "
                     f"{'RMS e rad':>10}  {'e_total rad·s':>13}")
        lines.extend(
            f"{m.joint:>5}  {m.peak_error_rad:>13.6f}  {m.static_error_rad:>14.3e}  "
            f"{m.rms_error_rad:>10.6f}  {m.total_error_rad_s:>13.6f}"
            for m in report.metrics
        )
    loop = report.loop
    if loop.clock is None:
        lines.append("loop: no loop message in the recording")
    else:
        lines.extend(_loop_lines(loop))
    reported = loop.reported
    if reported is not None:
        lines.append(
            f"DSPs reported ({', '.join(reported['dsps'])}): {reported['ticks']} ticks, "
            f"{reported['missed']} missed periods, jitter p99 {_ms(reported['jitter_p99_ms'])}"
        )
    lines.extend(f"note: {note}" for note in report.notes)
    return "\n".join(lines)


__all__ = ["RunReport", "build_report", "format_report"]

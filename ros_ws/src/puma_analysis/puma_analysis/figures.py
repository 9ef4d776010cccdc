"""Thesis-style figures of a recorded run (PNG): positions against setpoints, errors, control
volts, loop timing. The time axis is s from the recording's time origin, the first move's start
(:func:`puma_analysis.timeorigin.time_origin`), in either clock.

* ``positions.png``: one panel per joint, q (rad) measured and the setpoint r (dashed);
* ``errors.png``: e = r − q (rad) during the move, the three joints;
* ``volts.png``: one panel per joint (V), the DSP's command (its DAC words through the board's
  DAC and ×4 amplifier, :func:`puma_msgs_py.codecs.dac_words_to_volts`) and the amplifier
  output the board sent the plant (``/plant/motor_volts``, dashed);
* ``timing.png`` (wall-clock runs only): receive interval of successive ``/joint_states`` (ms)
  and each answer's latency, receive time − stamp (ms). A simulated-time run receives every
  message at its own stamp, so there the figure is left out, and :attr:`FigureSet.left_out`
  says so.

Answers the DSPs gave while the plant was not stepping (idle ticks,
:func:`puma_analysis.loop.running_answers`) are left out of every figure.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, NamedTuple

import numpy as np
import numpy.typing as npt

from puma_analysis.loop import running_answers
from puma_analysis.report import RunReport
from puma_msgs_py.codecs import DacSpec, dac_words_to_volts

if TYPE_CHECKING:
    from matplotlib.figure import Figure

FloatArray = npt.NDArray[np.float64]

#: The sentence of a simulated-time run's left-out timing figure.
NO_WALL_TIMING = "timing figure left out: a simulated-time run has no wall-clock timing"


class Line(NamedTuple):
    """One curve: legend label, t (s), values, matplotlib format (``"C0-"``, ``"--"``, ``"."``),
    line width (points)."""

    label: str
    t: FloatArray
    y: FloatArray
    style: str = "-"
    width: float = 1.0


class Panel(NamedTuple):
    """One panel: y label and its curves."""

    ylabel: str
    lines: Sequence[Line]


@dataclass(frozen=True)
class FigureSpec:
    """What one figure draws: file name, title, x label, panels top to bottom (one shared t
    axis)."""

    name: str
    title: str
    xlabel: str
    panels: Sequence[Panel]


@dataclass(frozen=True)
class FigureSet:
    """What :func:`write_figures` wrote (paths, in order) and, one sentence each, what it left
    out and why."""

    paths: tuple[Path, ...]
    left_out: tuple[str, ...]


def draw(spec: FigureSpec) -> Figure:
    """The matplotlib figure of ``spec`` (Agg backend; close it with ``plt.close``)."""
    import matplotlib  # noqa: PLC0415 - plotting is optional and slow to import

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    n = len(spec.panels)
    figure, axes = plt.subplots(n, 1, sharex=True, figsize=(8, 2.6 * n), squeeze=False)
    for axis, panel in zip(axes[:, 0], spec.panels, strict=True):
        for line in panel.lines:
            size = {"markersize": 2.5} if line.style.endswith(".") else {}
            axis.plot(line.t, line.y, line.style, label=line.label, linewidth=line.width,
                      **size)
        axis.set_ylabel(panel.ylabel)
        axis.grid(True, alpha=0.3)
        axis.ticklabel_format(axis="x", useOffset=False, style="plain")
        if panel.lines:
            axis.legend(loc="best", fontsize="small", markerscale=3.0)
    axes[-1, 0].set_xlabel(spec.xlabel)
    figure.suptitle(spec.title)
    figure.tight_layout()
    return figure


def save(spec: FigureSpec, directory: Path) -> Path:
    """Draw ``spec`` into ``directory/spec.name`` (PNG, the directory created); its path."""
    import matplotlib.pyplot as plt  # noqa: PLC0415

    figure = draw(spec)
    path = directory / spec.name
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=100)
    plt.close(figure)
    return path


def plot_panels(
    path: Path, title: str, panels: Sequence[tuple[str, Sequence[Line]]],
    xlabel: str = "time (s)",
) -> Path:
    """Write a PNG at ``path`` with one panel per ``(y label, lines)``, sharing the x axis."""
    spec = FigureSpec(path.name, title, xlabel, [Panel(label, lines) for label, lines in panels])
    return save(spec, path.parent)


def figure_specs(report: RunReport, dac: DacSpec) -> tuple[list[FigureSpec], list[str]]:
    """The figures of ``report`` and the sentences of those left out: positions and errors
    need the move (a truncated recording may have lost it), volts and timing a loop message,
    timing the wall clock.

    ``dac``: the DAC and amplifier the words drove.
    """
    name = Path(report.path).name
    origin = report.origin
    xlabel = origin.label
    specs: list[FigureSpec] = []
    left_out: list[str] = []
    run = report.run
    if run is None:
        left_out.append("positions and errors figures left out: the recording lost the move")
    else:
        move = run.move
        t_move = origin.seconds(move.start_ns + move.t_ns)
        t_state = origin.seconds(run.stamp_ns)
        specs.append(FigureSpec("positions.png", f"{name}: joint positions", xlabel, [
            Panel(f"q{j + 1} (rad)", [
                Line("measured", t_state, run.q[:, j], "C0-"),
                Line("setpoint", t_move, move.q[:, j], "C1--"),
            ])
            for j in range(run.q.shape[1])
        ]))
        reference, measured = run.move_samples()
        end_ns = move.start_ns + int(move.t_ns[-1])
        inside = (run.stamp_ns >= move.start_ns) & (run.stamp_ns <= end_ns)
        error = reference - measured
        specs.append(FigureSpec("errors.png", f"{name}: tracking error", xlabel, [
            Panel("e = r − q (rad)", [
                Line(f"joint {j + 1}", t_state[inside], error[:, j])
                for j in range(error.shape[1])
            ]),
        ]))
    if report.loop.clock is None:
        left_out.append("volts and timing figures left out: the recording has no loop message")
        return specs, left_out
    loop = report.loop_recording
    h_ns = None if report.loop.h_s is None else round(report.loop.h_s * 1e9)
    running = running_answers(loop, h_ns)
    panels = []
    for j, (series, keep) in enumerate(zip(loop.commands, running, strict=True)):
        words = np.clip(series.dac_word[keep], dac.word_min, dac.word_max)
        lines = [Line("DSP command (DAC word → V)", origin.seconds(series.stamp_ns[keep]),
                      dac_words_to_volts(words, dac), "C0-", 2.5)]
        if j < loop.volts.shape[1]:
            lines.append(Line("amplifier output (V)", origin.seconds(loop.volts_stamp_ns),
                              loop.volts[:, j], "C1--"))
        panels.append(Panel(f"joint {series.joint} (V)", lines))
    specs.append(FigureSpec("volts.png", f"{name}: control voltages", xlabel, panels))
    if report.loop.clock == "wall":
        intervals = np.diff(loop.state_log_ns).astype(np.float64) / 1e6
        specs.append(FigureSpec("timing.png", f"{name}: loop timing (wall clock)", xlabel, [
            Panel("/joint_states interval (ms)", [
                Line("receive interval", origin.seconds(loop.state_log_ns[1:]), intervals, "C0.")
            ]),
            Panel("answer latency (ms)", [
                Line(f"joint {c.joint}", origin.seconds(c.stamp_ns[keep]),
                     (c.log_ns[keep] - c.stamp_ns[keep]).astype(np.float64) / 1e6, f"C{i}.")
                for i, (c, keep) in enumerate(zip(loop.commands, running, strict=True))
            ]),
        ]))
    else:
        left_out.append(NO_WALL_TIMING)
    return specs, left_out


def write_figures(report: RunReport, directory: str | Path, dac: DacSpec) -> FigureSet:
    """Write the figures of ``report`` (:func:`figure_specs`) into ``directory`` (created)."""
    specs, left_out = figure_specs(report, dac)
    out = Path(directory)
    return FigureSet(tuple(save(spec, out) for spec in specs), tuple(left_out))


__all__ = [
    "NO_WALL_TIMING",
    "FigureSet",
    "FigureSpec",
    "Line",
    "Panel",
    "draw",
    "figure_specs",
    "plot_panels",
    "save",
    "write_figures",
]

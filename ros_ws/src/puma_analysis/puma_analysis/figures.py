"""Thesis-style figures of a recorded run (PNG): positions against setpoints, errors, control
volts, loop timing. Time on the x axis is the recording's clock (s; simulated time in lockstep
runs), the same axis as the stamps.

* ``positions.png``: one panel per joint, q (rad) measured and the setpoint r (dashed);
* ``errors.png``: e = r − q (rad) during the move, the three joints;
* ``volts.png``: the DSPs' DAC words through the ×4 amplifier (V) and the amplifier output the
  board sent the plant (``/plant/motor_volts``, V);
* ``timing.png``: receive interval of successive ``/joint_states`` (ms) and each answer's
  latency, receive time − stamp (ms).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from puma_analysis.report import RunReport
from puma_msgs_py.codecs import DacSpec, dac_words_to_volts

FloatArray = npt.NDArray[np.float64]
_NS_PER_S = 1e9


class Line(NamedTuple):
    """One curve: legend label, t (s), values, matplotlib line style."""

    label: str
    t: FloatArray
    y: FloatArray
    style: str = "-"


def plot_panels(
    path: Path, title: str, panels: Sequence[tuple[str, Sequence[Line]]]
) -> Path:
    """Write a PNG with one panel per ``(y label, lines)``, sharing the time axis (s)."""
    import matplotlib  # noqa: PLC0415 - plotting is optional and slow to import

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    figure, axes = plt.subplots(len(panels), 1, sharex=True, figsize=(8, 2.6 * len(panels)))
    for axis, (label, lines) in zip(np.atleast_1d(axes), panels, strict=True):
        for line in lines:
            axis.plot(line.t, line.y, line.style, label=line.label, linewidth=1.0)
        axis.set_ylabel(label)
        axis.grid(True, alpha=0.3)
        if lines:
            axis.legend(loc="best", fontsize="small")
    np.atleast_1d(axes)[-1].set_xlabel("time (s)")
    figure.suptitle(title)
    figure.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=100)
    plt.close(figure)
    return path


def _seconds(ns: npt.ArrayLike) -> FloatArray:
    return np.asarray(ns, dtype=np.float64) / _NS_PER_S


def write_figures(report: RunReport, directory: str | Path, dac: DacSpec) -> list[Path]:
    """Write the figures of ``report`` into ``directory`` (created); return their paths.

    ``dac``: the DAC and amplifier the words drove. The position and error figures need the
    move and are left out when the recording lost it.
    """
    out = Path(directory)
    name = Path(report.path).name
    written: list[Path] = []
    run = report.run
    if run is not None:
        move = run.move
        t_move = _seconds(move.start_ns + move.t_ns)
        t_state = _seconds(run.stamp_ns)
        written.append(plot_panels(out / "positions.png", f"{name}: joint positions", [
            (f"q{j + 1} (rad)", [
                Line("measured", t_state, run.q[:, j]),
                Line("setpoint", t_move, move.q[:, j], "--"),
            ])
            for j in range(run.q.shape[1])
        ]))
        reference, measured = run.move_samples()
        inside = (run.stamp_ns >= move.start_ns) & (run.stamp_ns <= move.start_ns + move.t_ns[-1])
        t_inside = t_state[inside]
        error = reference - measured
        written.append(plot_panels(out / "errors.png", f"{name}: tracking error", [
            ("e = r − q (rad)", [
                Line(f"joint {j + 1}", t_inside, error[:, j]) for j in range(error.shape[1])
            ]),
        ]))
    loop = report.loop_recording
    commanded = []
    for series in loop.commands:
        words = np.clip(series.dac_word, dac.word_min, dac.word_max)
        commanded.append(Line(
            f"joint {series.joint}", _seconds(series.stamp_ns), dac_words_to_volts(words, dac)
        ))
    applied = [
        Line(f"joint {j + 1}", _seconds(loop.volts_stamp_ns), loop.volts[:, j])
        for j in range(loop.volts.shape[1])
    ]
    written.append(plot_panels(out / "volts.png", f"{name}: control voltages", [
        (f"DAC word × {dac.amplifier_gain:g} (V)", commanded),
        ("/plant/motor_volts (V)", applied),
    ]))
    intervals = np.diff(loop.state_log_ns).astype(np.float64) / 1e6
    written.append(plot_panels(out / "timing.png", f"{name}: loop timing", [
        ("/joint_states interval (ms)", [
            Line("receive interval", _seconds(loop.state_log_ns[1:]), intervals, ".")
        ]),
        ("answer latency (ms)", [
            Line(f"joint {c.joint}", _seconds(c.stamp_ns),
                 (c.log_ns - c.stamp_ns).astype(np.float64) / 1e6, ".")
            for c in loop.commands
        ]),
    ]))
    return written


__all__ = ["Line", "plot_panels", "write_figures"]

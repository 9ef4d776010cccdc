"""``puma identify``'s output: thesis-style figures (PNG), a Markdown summary, the JSON form.

Figures, one file each (the thesis's numbering, §8.4):

* ``fig8.6-inputs.png`` and ``fig8.7-positions.png``: the volts u and the angles y per joint;
* ``fig8.8-joint1-denominator.png``, ``fig8.9-joint1-numerator.png``, … ``fig8.13-joint3-
  numerator.png``: a1, a2 and b1, b2 against time, scaled to the settled estimates (the
  start-up transient from θ = 0 is off scale);
* ``position.png`` (two position bins or more): the poles, the zero and b1 + b2 of each bin
  against the joint's angle, with the local linear model's poles.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from puma_analysis.figures import Line, plot_panels
from puma_tools.identify.estimate import PARAMETERS, JointEstimate, PositionBin

THESIS = (
    "thesis §8.4 (the real arm): a pole at 1.0 and the other at 0.9, hardly varying with "
    "position; the zeros vary widely with position"
)


def _number(value: float) -> float | None:
    return float(value) if math.isfinite(value) else None


def _complex(z: complex) -> list[float | None]:
    return [_number(z.real), _number(z.imag)]


def _bin_dict(b: PositionBin) -> dict[str, Any]:
    return {
        "low": b.low, "high": b.high, "position": b.position,
        "configuration": list(b.configuration), "samples": b.samples,
        **{name: _number(v) for name, v in zip(("a1", "a2", "b1", "b2", "c"), b.theta,
                                                strict=True)},
        "poles": [_complex(b.model.p1), _complex(b.model.p2)], "zero": _number(b.model.zero),
        "gain": _number(b.theta[2] + b.theta[3]),
        "holding_volts": _number(b.holding_volts),
        "local_poles": [_complex(p) for p in b.local.dominant],
        "local_holding_volts": b.local.holding_volts,
    }


def joint_dict(e: JointEstimate) -> dict[str, Any]:
    """One joint's JSON: the last estimate, its poles and zero, the references, the bins."""
    model, local = e.model, e.local_model()
    variation = e.variation()
    return {
        "joint": e.joint,
        "samples": len(e.t),
        "final": {k: _number(v) for k, v in e.final.items()},
        "poles": [_complex(model.p1), _complex(model.p2)],
        "zero": _number(model.zero),
        "gain": _number(model.b1 + model.b2),
        "reference": {
            "linear_poles": [_complex(p) for p in e.linear_poles()],
            "local_poles": [_complex(p) for p in local.dominant],
            "local_at": list(local.q), "inertia": local.inertia, "stiffness": local.stiffness,
        },
        "position": [_bin_dict(b) for b in e.bins],
        "variation": None if variation is None else {
            "bins": variation.bins, "p1_spread": _number(variation.p1_spread),
            "p2_spread": _number(variation.p2_spread),
            "zero_spread": _number(variation.zero_spread),
            "gain_ratio": _number(variation.gain_ratio),
        },
    }


def as_dict(estimates: Mapping[int, JointEstimate], context: Mapping[str, Any]) -> dict[str, Any]:
    """The JSON document: ``context`` (source, motion, sensors, …), the settings, the joints."""
    first = next(iter(estimates.values()))
    s = first.settings
    return {
        **context,
        "h": first.samples.h,
        "settings": {"p0": s.p0, "mu_initial": s.mu_initial, "mu_final": s.mu_final,
                     "forcing": s.forcing, "settled_mu": s.settled_mu},
        "joints": [joint_dict(e) for _, e in sorted(estimates.items())],
    }


def _pyplot() -> Any:
    import matplotlib  # noqa: PLC0415 - plotting is optional and slow to import

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    return plt


def _settled_limits(e: JointEstimate, column: int) -> tuple[float, float] | None:
    """y limits that show θ once μ has settled: the start-up transient (θ from 0, μ = 0.8)
    spans orders of magnitude more and would flatten the rest to a line."""
    values = e.theta[e.mu >= e.settings.settled_mu, column]
    values = values[np.isfinite(values)]
    if values.size == 0:
        return None
    low, high = float(values.min()), float(values.max())
    margin = 0.25 * (high - low) or 0.05 * abs(high) or 1e-9
    return low - margin, high + margin


def _parameter_figure(path: Path, e: JointEstimate, title: str, columns: Sequence[int],
                      units: str) -> Path:
    plt = _pyplot()
    figure, axes = plt.subplots(len(columns), 1, sharex=True, figsize=(8, 2.6 * len(columns)))
    for axis, column in zip(np.atleast_1d(axes), columns, strict=True):
        name = PARAMETERS[column]
        axis.plot(e.t, e.theta[:, column], linewidth=1.0, label=name)
        limits = _settled_limits(e, column)
        if limits is not None:
            axis.set_ylim(*limits)
        axis.set_ylabel(f"{name}{units}")
        axis.grid(True, alpha=0.3)
    np.atleast_1d(axes)[-1].set_xlabel("time (s)")
    figure.suptitle(f"{title} (start-up transient off scale)")
    figure.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=100)
    plt.close(figure)
    return path


def write_figures(estimates: Mapping[int, JointEstimate], directory: str | Path) -> list[Path]:
    """Write the figures (see the module) into ``directory`` (created); return their paths."""
    out = Path(directory)
    ordered = [e for _, e in sorted(estimates.items())]
    written = [
        plot_panels(out / "fig8.6-inputs.png", "control inputs", [
            (f"u{e.joint} (V)", [Line(f"joint {e.joint}", e.t, e.samples.u)]) for e in ordered
        ]),
        plot_panels(out / "fig8.7-positions.png", "joint positions", [
            (f"q{e.joint} (rad)", [Line(f"joint {e.joint}", e.t, e.samples.y)]) for e in ordered
        ]),
    ]
    for e in ordered:
        number = 8 + 2 * (e.joint - 1)
        written.append(_parameter_figure(
            out / f"fig8.{number}-joint{e.joint}-denominator.png", e,
            f"joint {e.joint} denominator parameters", (0, 1), ""))
        written.append(_parameter_figure(
            out / f"fig8.{number + 1}-joint{e.joint}-numerator.png", e,
            f"joint {e.joint} numerator parameters", (2, 3), " (rad/V)"))
    if any(len(e.bins) > 1 for e in ordered):
        written.append(_position_figure(out / "position.png", ordered))
    return written


def _position_figure(path: Path, estimates: Sequence[JointEstimate]) -> Path:
    plt = _pyplot()
    rows = ("p1", "p2", "zero", "b1 + b2 (rad/V)")
    figure, axes = plt.subplots(len(rows), len(estimates), squeeze=False,
                                figsize=(3.6 * len(estimates), 8.5))
    for c, e in enumerate(estimates):
        x = [b.position for b in e.bins]
        values = (
            ([b.model.p1.real for b in e.bins], [b.local.dominant[0].real for b in e.bins]),
            ([b.model.p2.real for b in e.bins], [b.local.dominant[1].real for b in e.bins]),
            ([b.model.zero for b in e.bins], None),
            ([b.theta[2] + b.theta[3] for b in e.bins], None),
        )
        for r, (identified, local) in enumerate(values):
            axis = axes[r][c]
            axis.plot(x, identified, "o-", label="identified", linewidth=1.0)
            if local is not None:
                axis.plot(x, local, "s--", label="local linear model", linewidth=1.0)
                axis.legend(loc="best", fontsize="small")
            axis.grid(True, alpha=0.3)
            axis.set_ylabel(rows[r])
        axes[0][c].set_title(f"joint {e.joint}")
        axes[-1][c].set_xlabel(f"q{e.joint} (rad)")
    figure.suptitle("identified model against position")
    figure.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=100)
    plt.close(figure)
    return path


def _fmt(z: complex) -> str:
    if abs(z.imag) < 1e-12:
        return f"{z.real:.4f}"
    return f"{z.real:.4f}{z.imag:+.4f}j"


def markdown(
    estimates: Mapping[int, JointEstimate], context: Mapping[str, Any],
    figures: Sequence[Path] = (),
) -> str:
    """The summary: the final models against the references, the position bins, the thesis."""
    first = next(iter(estimates.values()))
    s = first.settings
    lines = [
        "# Identification (`puma identify`)", "",
        f"Source: {context.get('source', first.samples.source)}; h = {first.samples.h:g} s, "
        f"{len(first.t)} samples ({first.t[-1]:.2f} s).",
        *([f"The recording is cut short: {context['truncated']}"]
          if context.get("truncated") else []),
        f"RLS, 2nd order (b1 z + b2)/(z² + a1 z + a2){' + forcing c' if s.forcing else ''}; "
        f"P0 = {s.p0:g}; μ from {s.mu_initial:g} towards {s.mu_final:g} over the test.", "",
        "## Final estimates", "",
        "| joint | a1 | a2 | b1 | b2 | c | poles | zero | eq. 2.33 poles | local poles (at q) |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for _, e in sorted(estimates.items()):
        f, m, local = e.final, e.model, e.local_model()
        where = ", ".join(f"{0.0 if abs(v) < 0.005 else v:.2f}" for v in local.q)
        lines.append(
            f"| {e.joint} | {f['a1']:.5f} | {f['a2']:.5f} | {f['b1']:.3e} | {f['b2']:.3e} | "
            f"{f['c']:.2e} | {_fmt(m.p1)}, {_fmt(m.p2)} | {m.zero:.3f} | "
            f"{', '.join(_fmt(p) for p in e.linear_poles())} | "
            f"{', '.join(_fmt(p) for p in local.dominant)} ({where}) |"
        )
    lines += ["", "eq. 2.33: the thesis's decoupled model (actuator inertia only); local: the "
              "plant linearised at the mean configuration (Ia + D_jj(q), gravity stiffness).", ""]
    binned = [e for _, e in sorted(estimates.items()) if len(e.bins) > 1]
    if binned:
        lines += ["## Position dependence", "",
                  "| joint | q (rad) | samples | p1 | p2 | zero | b1 + b2 | holding V "
                  "| local p1, p2 | local holding V |",
                  "|---|---|---|---|---|---|---|---|---|---|"]
        for e in binned:
            for b in e.bins:
                lines.append(
                    f"| {e.joint} | {b.position:+.3f} | {b.samples} | {_fmt(b.model.p1)} | "
                    f"{_fmt(b.model.p2)} | {b.model.zero:.3f} | {b.theta[2] + b.theta[3]:.3e} | "
                    f"{b.holding_volts:+.2f} | {_fmt(b.local.dominant[0])}, "
                    f"{_fmt(b.local.dominant[1])} | {b.local.holding_volts:+.2f} |"
                )
        lines += ["", "holding V: the volts that hold the joint still there, by the identified "
                  "model ((1 + a1 + a2)·q − c)/(b1 + b2) and by the plant (R·G(q)/kt).", "",
                  "| joint | p1 spread | p2 spread | zero spread | b1 + b2 max/min |",
                  "|---|---|---|---|---|"]
        for e in binned:
            v = e.variation()
            if v is not None:
                lines.append(f"| {e.joint} | {v.p1_spread:.4f} | {v.p2_spread:.4f} | "
                             f"{v.zero_spread:.3f} | {v.gain_ratio:.3f} |")
        lines.append("")
    lines += [f"Against the {THESIS}.", ""]
    if figures:
        lines += ["## Figures", ""] + [f"- `{Path(p).name}`" for p in figures] + [""]
    return "\n".join(lines)


__all__ = ["THESIS", "as_dict", "joint_dict", "markdown", "write_figures"]

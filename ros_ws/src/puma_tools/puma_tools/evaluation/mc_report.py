"""A Monte-Carlo campaign's outputs: its report section (Markdown) and its box-plot figure.

The section lists, per law and sampled criterion, the nominal figure and grade beside the
median, 5 % and 95 % points over the arms and the failure rate
(:class:`~puma_tools.evaluation.montecarlo.CriterionSpread`); the figure has one panel per
criterion, one box per law (the arms' figures), the nominal figure marked on it.
"""

from __future__ import annotations

from pathlib import Path

from puma_tools.evaluation.montecarlo import MonteCarlo

UNITS = {"transient": "worst peak error (rad)", "static": "static error (rad, joints 2-3 scale)",
         "payload": "worst total after the load (rad)", "robustness": "sweep factor s"}
"""Each criterion's figure, as the axis and the table name it."""


def _value(value: float | None) -> str:
    return "—" if value is None else f"{value:.3g}"


def monte_carlo_lines(mc: MonteCarlo) -> list[str]:
    """The report's Monte-Carlo section (without its heading)."""
    spreads = ", ".join(s.text() for s in mc.spreads)
    lines = [
        f"{len(mc.arms)} arms sampled with seed {mc.seed} (relative spreads: {spreads}); the "
        "laws keep the nominal model. Per criterion: the nominal figure and grade, the median "
        "and the 5 % / 95 % points over the arms, and the failure rate (the share of arms "
        "whose grade is worse than the nominal one, or whose run faulted). "
        f"{mc.cases} cases ({mc.computed} computed), {mc.wall_s:.1f} s.",
        "",
        "| law | criterion | figure | nominal (grade) | median | 5 % | 95 % | failure rate |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for law, criteria in mc.laws.items():
        for criterion, s in criteria.items():
            nominal = f"{_value(s.nominal_value)} ({s.nominal_grade or '—'})"
            lines.append(
                f"| `{law}` | {criterion} | {UNITS[criterion]} | {nominal} | "
                f"{_value(s.quantile(0.5))} | {_value(s.quantile(0.05))} | "
                f"{_value(s.quantile(0.95))} | {s.failure_rate:.0%} |"
            )
    lines += [
        "",
        "Points on the arms: each law's Table 7.1 total with its sampled grades (design, "
        "computation and any criterion not sampled as nominal), and its rank among these laws "
        "on each arm.",
        "",
        "| law | nominal points (rank) | median | 5 % | 95 % | median rank | first or tied first |",
        "|---|---|---|---|---|---|---|",
    ]
    order = sorted(mc.points.items(), key=lambda item: (item[1].nominal_rank is None,
                                                        item[1].nominal_rank or 0, item[0]))
    for law, p in order:
        d = p.as_dict()
        first = "—" if d["first_share"] is None else f"{d['first_share']:.0%}"
        lines.append(f"| `{law}` | {p.nominal or '—'} ({p.nominal_rank or '—'}) | "
                     f"{_value(d['median'])} | {_value(d['p5'])} | {_value(d['p95'])} | "
                     f"{_value(d['median_rank'])} | {first} |")
    return lines


def write_monte_carlo_figure(mc: MonteCarlo, directory: Path) -> Path:
    """One panel per criterion, one box per law over the arms, the nominal as a red dot."""
    import matplotlib  # noqa: PLC0415 - plotting is optional and slow to import

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    laws = list(mc.laws)
    figure, axes = plt.subplots(len(mc.criteria), 1, squeeze=False,
                                figsize=(max(6.0, 0.55 * len(laws) + 2.0),
                                         2.6 * len(mc.criteria)))
    for ax, criterion in zip(axes[:, 0], mc.criteria, strict=True):
        data = []
        for i, law in enumerate(laws, start=1):
            s = mc.laws[law][criterion]
            data.append([v for v in s.values if v is not None and v != float("inf")])
            if not data[-1]:  # no finite figure: no sweep (no tuning parameter), or all failed
                ax.annotate("—", (i, 0.5), xycoords=("data", "axes fraction"), ha="center")
        ax.boxplot(data, whis=(5, 95), showfliers=True)
        nominal = [mc.laws[law][criterion].nominal_value for law in laws]
        ax.plot([i + 1 for i, v in enumerate(nominal) if v is not None and v != float("inf")],
                [v for v in nominal if v is not None and v != float("inf")], "o", color="red",
                label="nominal arm")
        if criterion != "robustness":
            ax.set_yscale("log")
        ax.set_ylabel(UNITS[criterion], fontsize=8)
        ax.set_xticks(range(1, len(laws) + 1), laws, rotation=40, ha="right", fontsize=7)
        ax.legend(fontsize=7, loc="best")
    axes[0, 0].set_title(f"{len(mc.arms)} sampled arms, seed {mc.seed} (box: quartiles, "
                         "whiskers: 5-95 %)", fontsize=9)
    figure.tight_layout()
    directory.mkdir(parents=True, exist_ok=True)
    path = directory / "monte-carlo.png"
    figure.savefig(path, dpi=100)
    plt.close(figure)
    return path


__all__ = ["UNITS", "monte_carlo_lines", "write_monte_carlo_figure"]

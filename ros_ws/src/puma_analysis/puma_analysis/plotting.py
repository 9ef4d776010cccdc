"""Thesis-style figures: one panel per quantity, the three joints against time (PNG)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from numpy.typing import NDArray


def plot_joint_series(
    path: str | Path,
    t: NDArray[np.float64],
    panels: Sequence[tuple[str, NDArray[np.float64]]],
    title: str,
) -> Path:
    """Write a PNG with one panel per ``(y label, values (K, n))`` against ``t`` (s)."""
    import matplotlib  # noqa: PLC0415  (plotting is optional and slow to import)

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    figure, axes = plt.subplots(len(panels), 1, sharex=True, figsize=(8, 2.6 * len(panels)))
    for axis, (label, values) in zip(np.atleast_1d(axes), panels, strict=True):
        for joint in range(values.shape[1]):
            axis.plot(t, values[:, joint], label=f"joint {joint + 1}")
        axis.set_ylabel(label)
        axis.grid(True, alpha=0.3)
        axis.legend(loc="best", fontsize="small")
    np.atleast_1d(axes)[-1].set_xlabel("time (s)")
    figure.suptitle(title)
    figure.tight_layout()
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(out, dpi=100)
    plt.close(figure)
    return out

"""Injected faults on the card's links: lost samples, lost DAC words, pot noise (``--inject``).

A real cable drops words and a real ADC is noisy; the emulation injects both on purpose, to
show what the safety chain does. Every decision comes from a seeded generator of its own per
(link, joint), drawn once per step in step order, so the board node and the offline loop make
the same decisions whatever order the DSPs' replies arrive in: a lockstep run with injected
faults still equals its offline twin.

* ``drop_encoder[j]``: probability that joint j's sample of a step never reaches its DSP;
* ``drop_dac[j]``: probability that DSP j's reply of a step never reaches the DAC (the
  watchdog counts the period as missed);
* ``adc_noise_lsb``: the pot words get a uniform integer error in [−n, n] LSB.
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass

from puma_sim.board.errors import BoardInputError

JOINTS = 3


def _probabilities(name: str, values: tuple[float, ...]) -> tuple[float, float, float]:
    if len(values) != JOINTS:
        raise BoardInputError(f"{name} needs 3 probabilities (joints 1-3), got {list(values)!r}")
    for j, p in enumerate(values, start=1):
        if not (isinstance(p, int | float) and math.isfinite(p) and 0.0 <= p <= 1.0):
            raise BoardInputError(f"{name} of joint {j} is {p!r}; it must lie in [0, 1]")
    return float(values[0]), float(values[1]), float(values[2])


@dataclass(frozen=True, slots=True)
class LinkFaults:
    """What to inject on the links (all zero: a healthy card)."""

    drop_encoder: tuple[float, float, float] = (0.0, 0.0, 0.0)
    drop_dac: tuple[float, float, float] = (0.0, 0.0, 0.0)
    adc_noise_lsb: int = 0
    seed: int = 0

    def __post_init__(self) -> None:
        object.__setattr__(self, "drop_encoder", _probabilities("drop_encoder", self.drop_encoder))
        object.__setattr__(self, "drop_dac", _probabilities("drop_dac", self.drop_dac))
        noise = self.adc_noise_lsb
        if isinstance(noise, bool) or not isinstance(noise, int) or noise < 0:
            raise BoardInputError(f"adc_noise_lsb is {noise!r}; it must be an integer >= 0")

    @property
    def active(self) -> bool:
        """True if anything is injected."""
        return any(self.drop_encoder) or any(self.drop_dac) or self.adc_noise_lsb > 0


class Link:
    """The per-step draws of :class:`LinkFaults` (one generator per link and joint)."""

    def __init__(self, faults: LinkFaults) -> None:
        self.faults = faults
        self._encoder = [random.Random(f"{faults.seed}:encoder:{j}") for j in range(JOINTS)]
        self._dac = [random.Random(f"{faults.seed}:dac:{j}") for j in range(JOINTS)]
        self._adc = [random.Random(f"{faults.seed}:adc:{j}") for j in range(JOINTS)]

    def step(self) -> tuple[tuple[bool, ...], tuple[bool, ...], tuple[int, ...]]:
        """This step's draws: (sample delivered, reply delivered, pot error in LSB) per joint."""
        f = self.faults
        delivered = tuple(
            r.random() >= p for r, p in zip(self._encoder, f.drop_encoder, strict=True)
        )
        taken = tuple(r.random() >= p for r, p in zip(self._dac, f.drop_dac, strict=True))
        n = f.adc_noise_lsb
        noise = tuple(r.randint(-n, n) if n else 0 for r in self._adc)
        return delivered, taken, noise


__all__ = ["Link", "LinkFaults"]

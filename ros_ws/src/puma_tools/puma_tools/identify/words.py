"""Hardware words → the identification's samples: counter words → angle, DAC words → volts.

What the thesis captured (§8.4): the joint positions from the interface card's counters and the
control commands the DSPs sent the amplifiers. Per joint and step k (all arrays (n, 3)):

* angle: the 16-bit counter words unwrapped (:func:`puma_msgs_py.codecs.unwrap_words`) and
  scaled by 2π/(S·N) rad per count. Preset counters (no homing) read 0 at q = 0; the first
  word is placed as the DSP places it (:func:`puma_dsp.controller.preset_count`: the count ≡
  word mod 2¹⁶ inside the joint's range). After homing's index reset (ARMED STATUS true → false)
  the counter is 0 at an index angle, the one nearest (pot angle − count·rad) as homing takes
  it (§8.2): the series then starts at the last joint's reset and is absolute from there.
* volts: each DAC word through the ×4 amplifier (:func:`puma_msgs_py.codecs.dac_words_to_volts`),
  the volts held from k·h to (k + 1)·h.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from puma_description.board import BoardSpec
from puma_description.parameters import PlantParameters
from puma_dsp.controller import preset_count
from puma_msgs_py.codecs import adc_word_to_volts, dac_words_to_volts, unwrap_words
from puma_tools.identify.errors import IdentifyError

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]


class HardwareSeries(NamedTuple):
    """Angles q (n, 3) rad and volts u (n, 3) V from step ``start`` of the words on."""

    start: int
    q: FloatArray
    u: FloatArray


def _last_reset(armed: npt.NDArray[np.bool_]) -> int | None:
    """Index of the first sample after the last ARMED true → false edge, or None."""
    edges = np.flatnonzero(armed[:-1] & ~armed[1:])
    return int(edges[-1]) + 1 if edges.size else None


def hardware_series(
    encoder_words: npt.ArrayLike,
    dac_words: npt.ArrayLike,
    spec: BoardSpec,
    params: PlantParameters,
    armed: npt.ArrayLike | None = None,
    pot_words: npt.ArrayLike | None = None,
) -> HardwareSeries:
    """The angles and volts of a run's words (each (n, 3), one row per step); see the module.

    ``armed`` and ``pot_words`` (n, 3): ARMED STATUS and the pot ADC words, needed only for a
    run that homed (the angle after the index reset); ``None``: preset counters.
    """
    counters = np.asarray(encoder_words, dtype=np.int64)
    commands = np.asarray(dac_words, dtype=np.int64)
    if counters.ndim != 2 or counters.shape[1] != 3 or commands.shape != counters.shape:
        raise IdentifyError(
            f"encoder words {counters.shape} and DAC words {commands.shape} must both be (n, 3)"
        )
    if len(counters) == 0:
        raise IdentifyError("there are no samples (no counter words)")
    flags = np.zeros(counters.shape, dtype=bool) if armed is None else np.asarray(armed, bool)
    resets = [_last_reset(flags[:, j]) for j in range(3)]
    for j in range(3):
        if flags[-1, j]:
            raise IdentifyError(
                f"joint {j + 1}'s reset circuit is still armed at the last sample: its counter "
                "never found the index, so its angle is unknown"
            )
    start = max((r for r in resets if r is not None), default=0)
    if start >= len(counters):
        raise IdentifyError("no sample is left after the index resets")
    if any(r is not None for r in resets) and pot_words is None:
        raise IdentifyError("the run homed (an index reset) but no pot words were given")
    q = np.empty((len(counters) - start, 3))
    for j, cal in enumerate(spec.joints):
        words = counters[start:, j]
        rad = cal.encoder.rad_per_count
        if resets[j] is None:
            limits = params.joint_limits[j]
            first = preset_count(int(words[0]), cal.encoder.counts_per_rad,
                                 (float(limits[0]), float(limits[1])))
            q[:, j] = unwrap_words(words, first) * rad
        else:
            counts = unwrap_words(words, 0)
            pot = np.asarray(pot_words, dtype=np.int64)[start, j]
            coarse = cal.pot_angle(adc_word_to_volts(int(pot), spec.adc))
            q[:, j] = cal.nearest_index_angle(coarse - counts[0] * rad) + counts * rad
    words = np.clip(commands[start:], spec.dac.word_min, spec.dac.word_max)
    return HardwareSeries(start, q, dac_words_to_volts(words, spec.dac))


__all__ = ["HardwareSeries", "hardware_series"]

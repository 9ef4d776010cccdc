"""Shared helpers of the word codecs: integer-word checks and round-half-away-from-zero."""

from __future__ import annotations

import math
import operator

import numpy as np
import numpy.typing as npt

from puma_msgs_py.errors import WordRangeError


def as_word(value: object, low: int, high: int, what: str) -> int:
    """``value`` as an ``int`` in ``low..high``; an integral float (a JointState entry) is fine.

    Raises :class:`WordRangeError` naming ``what`` and the value otherwise (bools included).
    """
    if type(value) is int:  # fast path
        word = value
    elif isinstance(value, float):
        if not value.is_integer():
            raise WordRangeError(f"{what} {value!r} is not an integer")
        word = int(value)
    elif isinstance(value, bool | np.bool_):
        raise WordRangeError(f"{what} {value!r} is a bool, not an integer word")
    else:
        try:
            word = operator.index(value)  # type: ignore[arg-type]
        except TypeError:
            if isinstance(value, np.floating) and float(value).is_integer():
                word = int(value)
            else:
                raise WordRangeError(f"{what} {value!r} is not an integer") from None
    if not low <= word <= high:
        raise WordRangeError(f"{what} {value!r} is outside {low}..{high}")
    return word


def as_word_array(values: npt.ArrayLike, low: int, high: int, what: str) -> npt.NDArray[np.int64]:
    """Array form of :func:`as_word`: int64 array, every entry an integer in ``low..high``."""
    raw = np.asarray(values)
    if raw.dtype.kind == "f":
        integral = np.isfinite(raw) & (raw == np.floor(raw))
        if not np.all(integral):
            raise WordRangeError(f"{what} {raw[~integral].ravel()[0].item()!r} is not an integer")
    elif raw.dtype.kind not in "iu" and raw.size:
        raise WordRangeError(f"{what} array of dtype {raw.dtype} is not integer")
    words = raw.astype(np.int64)
    outside = (words < low) | (words > high)
    if np.any(outside):
        raise WordRangeError(f"{what} {int(words[outside].ravel()[0])} is outside {low}..{high}")
    return words


def round_half_away(x: float) -> int:
    """Nearest integer to ``x``, ties away from zero (2.5 → 3, −2.5 → −3); exact at ties."""
    a = abs(x)
    r = math.floor(a)
    if a - r >= 0.5:  # a − floor(a) is exact in binary floating point
        r += 1
    return r if x >= 0.0 else -r


def round_half_away_array(x: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """Array form of :func:`round_half_away` (float result, integral values)."""
    a = np.abs(x)
    r = np.floor(a)
    r += a - r >= 0.5
    return np.copysign(r, x)

"""Arm configurations (thesis §3.1.2): the ARM, ELBOW and wrist indicators as three letters.

A configuration is written as three letters, one from each pair, in this order (the letters of
the Robotics Toolbox's ``ikine_a``):

==========  ===========================================  =====================================
letter      meaning                                      indicator (Fu-Gonzalez-Lee / thesis)
==========  ===========================================  =====================================
``l`` /     left / right arm: ARM = sign(-u), where      ARM = -1 / +1
``r``       u = a2 C2 + a3 C23 + d4 S23 is the wrist     (right: a positive q2 raises the
            centre's reach along x1 (eq. 3.12)           wrist, u < 0)
``u`` /     elbow above / below the shoulder-to-wrist    ELBOW = +1 / -1,
``d``       line: ELBOW = ARM · sign(d4 C3 - a3 S3)      Table 3.1 and 3.2
``n`` /     wrist not flipped / flipped: sin q5 >= 0 /   M = +1 / -1 in eqs. 3.24-3.25
``f``       < 0, i.e. joint 5's axis z4 = ±(z3 × a)
==========  ===========================================  =====================================

The thesis writes the wrist choice as M = WRIST · sign(Ω) with WRIST = +1 "down" / -1 "up"
defined by the sign of s·y5 (eq. 3.23). That indicator depends on the hand's roll (s·y5 =
cos q6), so holding WRIST fixed along a move can flip the wrist half-way; the letters hold M
fixed instead, as the Robotics Toolbox does. :func:`wrist_indicator` gives the thesis's WRIST.

At a boundary (u = 0: wrist centre on the shoulder cylinder; the arm stretched; q5 = 0) two
configurations coincide and :func:`configuration_of` reports ``r``, ``u`` or ``n``.
"""

from __future__ import annotations

import math

from numpy.typing import ArrayLike

from puma_description.kinematics import KinematicModel, default_model
from puma_upper.kinematics._validate import joint_vector
from puma_upper.kinematics.errors import ConfigurationError

ARM_LETTERS = {"l": -1, "r": +1}
ELBOW_LETTERS = {"u": +1, "d": -1}
WRIST_LETTERS = {"n": +1, "f": -1}
CONFIGURATIONS = tuple(
    arm + elbow + wrist for arm in "lr" for elbow in "ud" for wrist in "nf"
)
CONFIG_HELP = (
    "three letters: l/r = left/right arm, u/d = elbow up (above) / down (below), "
    "n/f = wrist not flipped (q5 >= 0) / flipped (q5 < 0)"
)


def parse_configuration(text: str, wrist: bool = True) -> str:
    """The canonical configuration word for ``text`` (letters in any order, e.g. ``"nul"``).

    With ``wrist=False`` the word has only the arm and elbow letters (e.g. ``"lu"``) and a wrist
    letter in ``text`` is refused. Raises :class:`ConfigurationError` naming the bad string.
    """
    if not isinstance(text, str):
        raise ConfigurationError(f"configuration must be a string, got {text!r}")
    groups = (ARM_LETTERS, ELBOW_LETTERS, WRIST_LETTERS) if wrist else (ARM_LETTERS, ELBOW_LETTERS)
    picked = [[letter for letter in text if letter in group] for group in groups]
    if len(text) != len(groups) or any(len(p) != 1 for p in picked):
        expected = CONFIG_HELP if wrist else "two letters: l/r arm, u/d elbow"
        raise ConfigurationError(f"bad configuration {text!r}: expected {expected}")
    return "".join(p[0] for p in picked)


def arm_elbow_indicators(
    q1: float, q2: float, q3: float, model: KinematicModel | None = None
) -> tuple[int, int]:
    """ARM and ELBOW (±1) of the primary joint angles (rad), ties to +1 (right, above).

    ARM = sign(-(a2 C2 + a3 C23 + d4 S23)); ELBOW = ARM · sign(d4 C3 - a3 S3) (Fu-Gonzalez-Lee
    §3.1.2, the indicators behind Tables 3.1 and 3.2). ``q1`` does not enter.
    """
    g = (model or default_model()).geometry
    q23 = q2 + q3
    u = g.a2 * math.cos(q2) + g.a3 * math.cos(q23) + g.d4 * math.sin(q23)
    arm = -1 if u > 0.0 else 1
    elbow_sign = 1 if g.d4 * math.cos(q3) - g.a3 * math.sin(q3) >= 0.0 else -1
    return arm, arm * elbow_sign


def configuration_of(q: ArrayLike, model: KinematicModel | None = None) -> str:
    """The configuration word (``"lun"`` …) that the joint vector ``q`` (rad) is in."""
    values = joint_vector(q)
    arm, elbow = arm_elbow_indicators(values[0], values[1], values[2], model)
    letters = (
        "r" if arm > 0 else "l",
        "u" if elbow > 0 else "d",
        "n" if math.sin(values[4]) >= 0.0 else "f",
    )
    return "".join(letters)


def wrist_indicator(q: ArrayLike) -> int:
    """The thesis's WRIST indicator of eq. 3.23: +1 "down" when s·y5 > 0, -1 "up" when < 0.

    With frame 6 = frame 5 · Rot(z, q6): s·y5 = cos q6 and n·y5 = sin q6, so WRIST =
    sign(cos q6), or sign(sin q6) when cos q6 = 0 (the eq. 3.23 fallback to n·y5).
    """
    q6 = joint_vector(q)[5]
    value = math.cos(q6)
    if value == 0.0:
        value = math.sin(q6)
    return 1 if value > 0.0 else -1

"""Errors of the interface-card emulation: one small hierarchy rooted at a ``ValueError``."""

from __future__ import annotations


class BoardError(ValueError):
    """Base class of every error raised by :mod:`puma_sim.board`."""


class BoardInputError(BoardError):
    """A call into :class:`~puma_sim.board.Board` is invalid (non-finite angle, bad word, order).

    The message names the joint and the value. A node catches it, drops the sample and reports.
    """


__all__ = ["BoardError", "BoardInputError"]

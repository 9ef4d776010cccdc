"""RLS on the second-order joint model of eq. (5.24), from the measured angle and the volts.

y(k) = −a1·y(k−1) − a0·y(k−2) + b1·u(k−1) + b0·u(k−2) (y: joint angle in rad, u: applied
volts), estimated by RLS (eq. 5.6-5.7, :class:`~puma_dsp.identification.rls.Rls`), optionally
with MRLS's forcing term (eq. 5.10-5.12): the identifier of the adaptive PD and PID of §5.2.
"""

from __future__ import annotations

from collections.abc import Sequence
from math import isfinite

from puma_dsp.gains import GainError
from puma_dsp.identification.rls import Forgetting, Rls, RlsSettings


class SecondOrderIdentifier:
    """RLS on eq. (5.24)'s model from the measured angle y(k) and the applied volts u(k−1).

    Parameters
    ----------
    theta0 : sequence of 4 floats
        (a1, a0, b1, b0) to start from.
    mu : float
        Forgetting factor, in (0, 1].
    p0 : float
        Initial covariance P(0) = p0·I, > 0.
    forcing : bool
        Add MRLS's forcing term (eq. 5.10-5.12): a constant 1 in φ whose parameter (rad per
        sample, starting at 0) absorbs a slowly varying load such as gravity.
    fixed_zero : bool
        Keep θ0's numerator zero z0 = −b0/b1 and identify only the numerator's scale g
        (b1 = g, b0 = −g·z0) on the regressor u(k−1) − z0·u(k−2): three parameters (a1, a0, g)
        instead of four. False is the thesis's four-parameter model.

    Notes
    -----
    Why fix the zero: closed-loop data identify b1 + b0 (the gain) well but b1 and b0 apart
    hardly at all, because the applied voltage is smooth (u(k−1) ≈ u(k−2)), and the
    second-order model cannot follow the third-order joint (its fast pole 0.21-0.24 is
    lumped). On the standard move the four-parameter estimate of joint 1 wanders to
    b1 ≈ −8.7·10⁻⁴, b0 ≈ 9.2·10⁻⁴ rad/V: a zero at +1.06 beside the integrator, on which pole
    placement (which uses b1 and b0 separately) is singular. The zero is the ZOH's sampling
    zero (≈ −2.57 for every joint), a property of the sampling, not of the arm's inertia or
    load, so fixing it loses nothing the adaptation is meant to track. The PD design needs
    only b1 + b0 and p2 and runs on the thesis's four parameters.

    :meth:`observe` takes y(k) and u(k−1). Its first call after construction or :meth:`reset`
    only records: the joint is taken to have rested at y(0) with u(−1) applied:
    y(−1) = y(−2) = y(0) and u(−2) = u(−1).
    """

    __slots__ = ("_forcing", "_rls", "_started", "_u2", "_y1", "_y2", "_zero")

    def __init__(
        self,
        theta0: Sequence[float],
        mu: float,
        p0: float,
        forcing: bool = False,
        fixed_zero: bool = False,
    ) -> None:
        start = [float(v) for v in theta0]
        if len(start) != 4 or not all(isfinite(v) for v in start):
            raise GainError(f"initial estimate {list(theta0)!r} must be 4 finite parameters")
        self._zero: float | None = None
        if fixed_zero:
            if start[2] == 0.0:
                raise GainError(f"initial estimate {list(theta0)!r} has b1 = 0: no zero to fix")
            self._zero = -start[3] / start[2]
            del start[3]
        self._forcing = bool(forcing)
        if self._forcing:
            start.append(0.0)
        self._rls = Rls(start, Forgetting.constant(mu), RlsSettings(p0=p0))
        self._started = False
        self._y1 = self._y2 = self._u2 = 0.0

    @property
    def estimator(self) -> Rls:
        """The RLS estimator (its ``health`` feeds the DSP's diagnostics)."""
        return self._rls

    @property
    def model(self) -> tuple[float, float, float, float]:
        """The current model (a1, a0, b1, b0) of eq. (5.24) (without the forcing term)."""
        t = self._rls.theta
        if self._zero is not None:
            return t[0], t[1], t[2], -t[2] * self._zero
        return t[0], t[1], t[2], t[3]

    @property
    def forcing(self) -> bool:
        """True if θ carries MRLS's forcing term as its last parameter."""
        return self._forcing

    def reset(self) -> None:
        """Back to θ0 and P(0), with no history."""
        self._rls.reset()
        self._started = False
        self._y1 = self._y2 = self._u2 = 0.0

    def observe(self, y: float, applied: float) -> None:
        """Take y(k) (rad) and u(k−1) (V): one RLS update, then shift the history."""
        if not self._started:
            self._y1 = self._y2 = y
            self._u2 = applied
            self._started = True
            return
        y1, y2, u2 = self._y1, self._y2, self._u2
        zero = self._zero
        if zero is None:
            phi: tuple[float, ...] = (-y1, -y2, applied, u2)
        else:
            phi = (-y1, -y2, applied - zero * u2)
        self._rls.update((*phi, 1.0) if self._forcing else phi, y)
        self._y2, self._y1, self._u2 = y1, y, applied


__all__ = ["SecondOrderIdentifier"]

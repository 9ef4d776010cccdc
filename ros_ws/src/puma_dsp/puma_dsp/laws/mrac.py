"""Model reference adaptive PD control, hyperstability method (thesis §5.3, eq. 5.44-5.67).

The law ``mrac`` is the PD of eq. (5.65) with Kd on the measured velocity,

    u(k) = Kp(k)·(r(k) − y(k)) − Kd(k)·ẏ(k),   ẏ(k) = (y(k) − y(k−1))/h,

(y the measured angle in rad, r = ``reference.q`` in rad, u in V, clamped to ±u_limit), whose
gains are adapted every sample so that the joint follows the reference model of eq. (5.45),
a_m·q̈_m + b_m·q̇_m + q_m = r, here p1·p2/((s + p1)(s + p2)) as in §5.3.3
(:mod:`puma_dsp.design.mrac`). :class:`MracLaw` has the derivation (with the printed
equations' corrections), the discrete recursion and the safeguards.
"""

from __future__ import annotations

import functools
from math import isfinite, isnan, nan
from typing import ClassVar

from puma_dsp.design.mrac import (
    ReferenceModel,
    model_coefficients,
    reference_model,
    strictly_positive_real,
)
from puma_dsp.gains import DEFAULT_H, DEFAULT_U_LIMIT, GainError, Gains, gain
from puma_dsp.laws.base import ClampedLaw, Reference, clamp, finite_inputs


class MracGains(Gains):
    """Tuning of the MRAC law (§5.3.3): reference model, adaptation and initial PD gains.

    The reference model's poles p1, p2 give Q_m/R = p1·p2/((s + p1)(s + p2)), a_m = 1/(p1·p2),
    b_m = (p1 + p2)/(p1·p2); real poles, as both of the thesis's models. The error compensator
    v = d0·e + d1·ė + d2·ë must, with the model, make D(s)/(a_m·s² + b_m·s + 1) strictly
    positive real. The Kp and Kd limits are this law's safeguards, not the thesis's.
    """

    LAW: ClassVar[str] = "mrac"

    pole1: float = gain("1/s", positive=True, source="eq. 5.45")
    """The reference model's first pole p1."""
    pole2: float = gain("1/s", positive=True, source="eq. 5.45")
    """Its second pole p2."""
    alpha: float = gain("s³/rad²", source="eq. 5.63")
    """Adaptation gain α (0 freezes Kp's adaptation)."""
    beta: float = gain("s/rad²", source="eq. 5.64")
    """Adaptation gain β."""
    d0: float = gain("", positive=True, source="§5.3.2")
    """The compensator's weight on the error e."""
    d1: float = gain("s", source="§5.3.2")
    """Its weight on ė."""
    d2: float = gain("s²", source="§5.3.2")
    """Its weight on ë."""
    kp: float = gain("V/rad", positive=True, source="eq. 5.65")
    """Initial Kp, in [kp_min, kp_max]."""
    kd: float = gain("V·s/rad", source="eq. 5.65")
    """Initial Kd, at most kd_max."""
    kp_min: float = gain("V/rad", positive=True, source="eq. 5.60")
    """Smallest Kp the adaptation may reach: below it the loop would not hold the arm (a
    gradient adaptation with too large an α can drive Kp towards 0)."""
    kp_max: float = gain("V/rad", positive=True, source="eq. 5.60")
    """Largest Kp the adaptation may reach, ≥ kp_min."""
    kd_max: float = gain("V·s/rad", positive=True, source="eq. 5.61")
    """Largest Kd the adaptation may reach."""

    def __post_init__(self) -> None:
        super().__post_init__()
        if not self.kp_min <= self.kp <= self.kp_max:
            raise GainError(
                f"mrac gain kp is {self.kp!r} V/rad, outside [kp_min, kp_max] = "
                f"[{self.kp_min!r}, {self.kp_max!r}] V/rad"
            )
        if self.kd > self.kd_max:
            raise GainError(
                f"mrac gain kd is {self.kd!r} V·s/rad, above kd_max = {self.kd_max!r} V·s/rad"
            )
        am, bm = self.model_coefficients
        if not strictly_positive_real(am, bm, self.d0, self.d1, self.d2):
            raise GainError(
                f"mrac gains d0 = {self.d0!r}, d1 = {self.d1!r} s, d2 = {self.d2!r} s² with the "
                f"model poles {self.pole1!r}, {self.pole2!r} 1/s do not make "
                f"D(s)/(a_m·s² + b_m·s + 1) strictly positive real (need d0 > 0 and "
                f"d1·b_m − d0·a_m − d2 > 0 for d2 = 0), so the adaptation is not hyperstable"
            )

    @property
    def model_coefficients(self) -> tuple[float, float]:
        """(a_m in s², b_m in s) of eq. (5.45)."""
        return model_coefficients(self.pole1, self.pole2)


@functools.lru_cache(maxsize=64)
def _reference_model(am: float, bm: float, h: float) -> ReferenceModel:
    return reference_model(am, bm, h)


class MracLaw(ClampedLaw[MracGains]):
    """MRAC by hyperstability: the adaptive PD of eq. (5.65) with gains adapted by (5.60)-(5.64).

    Parameters
    ----------
    gains : MracGains
        Reference model poles, α, β, d0-d2, initial Kp, Kd and their limits.
    h : float
        Sampling interval (s), > 0; the reference model is sampled at it.
    u_limit : float
        Output clamp (V), > 0.

    Notes
    -----
    After :meth:`reset` the gains are the initial ones and the law has no past: its first step
    starts the reference model at rest at the measured angle (q_m = y, q̇_m = 0) and takes
    y(k−1) = y(k−2) = y, so neither the model nor the differences see a jump however far from
    0 the joint stands. ``reference.qd``, ``qdd`` and ``ahead`` are not used (a non-finite
    field still gives NaN, with the state unchanged).

    Derivation (what eq. 5.44-5.67 say once the OCR's lost dots are restored). The joint reduced to
    J·q̈ + B·q̇ = K·u under eq. (5.65) is eq. (5.44), a_p·q̈_p + b_p·q̇_p + q_p = r, with
    a_p = J/(K·Kp) and b_p = (B + K·Kd)/(K·Kp). Subtracting it from eq. (5.45), e = q_m − q_p obeys

        (a_m·p² + b_m·p + 1)·e = (a_p − a_m)·q̈_p + (b_p − b_m)·q̇_p.

    Eq. (5.62) prints "= −w" with this very w: wrong by a sign for e = q_m − q_p (eq. 5.46); with
    it, eq. (5.63)-(5.64) would need the opposite sign (Landau's form "−w₁" needs
    w₁ = (a_m − a_p)·q̈_p + (b_m − b_p)·q̇_p). With v = d0·e + d1·ė + d2·ë and positive adaptation
    gains α, β, Popov's integral inequality −∫v·((a_p − a_m)·q̈_p + (b_p − b_m)·q̇_p)dt ≥ −γ²
    holds (the integrand is ((a_p − a_m)²/(2α) + (b_p − b_m)²/(2β))˙) for

        ȧ_p = −α·v·q̈_p   (5.63),        ḃ_p = −β·v·q̇_p   (5.64),

    provided D(s)/(a_m·s² + b_m·s + 1) is strictly positive real (checked by :class:`MracGains`).
    The printed "v = De, D = [d0·I + d1·I]" has lost the derivative (and d2). Eq. (5.66)
    then replaces q̈_p by the control u(t): that holds only up to the unknown factor K/J and only
    if B = 0, since J·q̈_p = K·u − B·q̇_p; this law keeps q̈_p, measured by the second difference.
    The gain rates follow from Kp = J/(K·a_p) and Kd = b_p·Kp − B/K:

        K̇p = −ȧ_p·Kp/a_p,    K̇d = ḃ_p·Kp + b_p·K̇p = Kp·(ḃ_p − b_p·ȧ_p/a_p),

    and with assumption 1 of §5.3.2 (a_p ≈ a_m, b_p ≈ b_m) K̇p = −ȧ_p·Kp/a_m (eq. 5.60, as printed)
    and K̇d = Kp·(ḃ_p − b_m·ȧ_p/a_m). Eq. (5.57)/(5.61) print K̇d = ḃ_p·Kp − ȧ_p·Kd/a_m: b_p·Kp is
    Kd + B/K, so the printed form is right only for B = 0. Here B/K is the back-EMF ke·N plus
    friction, a2/b of eq. (2.33) = 16.3, 28.2, 14.0 V·s/rad, as large as Kd itself; this law
    uses the derived form. (The sensitivity/MIT-rule form of eq. 5.47-5.59, with its sensitivity
    filters, is not implemented: §5.3.3's results are for this hyperstability form, §5.3.4.)

    Discretisation (forward Euler at h, backward differences of the measured signals):

        e(k) = q_m(k) − y(k),  v(k) = d0·e(k) + d1·Δe(k)/h + d2·Δ²e(k)/h²,
        Kp(k) = Kp(k−1)·(1 + (α/(a_m·h))·v(k)·Δ²y(k)),
        Kd(k) = Kd(k−1) + Kp(k−1)·v(k)·((b_m·α/(a_m·h))·Δ²y(k) − β·Δy(k)),

    with Δx(k) = x(k) − x(k−1), then u(k) with the new gains, then the model advances one sample
    from the held r(k). ė and ë are differences of e itself rather than q̇_m minus a differenced
    ẏ (§5.3.3's "velocity reference model"): a backward difference lags by h/2, and with d1 = 10 s
    a half-sample lag on one side only would put 10·q̈·h/2 of bias into v.

    Safeguards. An adapted gain that is non-finite or leaves its range (kp_min ≤ Kp ≤ kp_max,
    0 ≤ Kd ≤ kd_max) is not taken: that gain keeps its last good value and :attr:`MracLaw.fault`
    says so. Adaptation is frozen on a sample when either of the two previous outputs was clamped:
    the rails break eq. (5.44), and the plant's lag would be read as gains too low.
    """

    __slots__ = (
        "_am",
        "_bm",
        "_clamped",
        "_d0",
        "_d1",
        "_d2",
        "_e1",
        "_e2",
        "_fault",
        "_g1",
        "_g2",
        "_ga",
        "_gb",
        "_inv_h",
        "_kd",
        "_kd_max",
        "_kp",
        "_kp_max",
        "_kp_min",
        "_model",
        "_p11",
        "_p12",
        "_p21",
        "_p22",
        "_primed",
        "_qm",
        "_qmd",
        "_y1",
        "_y2",
    )

    def __init__(
        self, gains: MracGains, h: float = DEFAULT_H, u_limit: float = DEFAULT_U_LIMIT
    ) -> None:
        super().__init__("mrac", gains, h, u_limit)
        h = self._h
        self._am, self._bm = gains.model_coefficients
        self._model = _reference_model(self._am, self._bm, h)
        self._p11, self._p12, self._p21, self._p22 = self._model.phi
        self._g1, self._g2 = self._model.gamma
        self._inv_h = 1.0 / h
        self._d0, self._d1, self._d2 = gains.d0, gains.d1 / h, gains.d2 / (h * h)
        self._ga = gains.alpha / (self._am * h)  # Kp(k) = Kp(k−1)·(1 + ga·v·Δ²y)
        self._gb = gains.beta  # ḃ_p·h = −β·v·Δy
        self._kp_min, self._kp_max, self._kd_max = gains.kp_min, gains.kp_max, gains.kd_max
        self._kp, self._kd = gains.kp, gains.kd
        self._qm = self._qmd = self._y1 = self._y2 = self._e1 = self._e2 = 0.0
        self._clamped = 0
        self._primed = False
        self._fault = ""

    @property
    def reference_model(self) -> ReferenceModel:
        """The sampled reference model of eq. (5.45)."""
        return self._model

    @property
    def adapted(self) -> tuple[float, float]:
        """The current gains (Kp in V/rad, Kd in V·s/rad)."""
        return self._kp, self._kd

    @property
    def model_state(self) -> tuple[float, float]:
        """The reference model's (q_m rad, q̇_m rad/s) for the next sample."""
        return self._qm, self._qmd

    @property
    def fault(self) -> str:
        """"" while every adapted gain was taken, else the latest refusal (until :meth:`reset`)."""
        return self._fault

    def reset(self) -> None:
        """Initial gains, no fault, and no past: the next step starts the model afresh."""
        self._kp, self._kd = self._gains.kp, self._gains.kd
        self._qm = self._qmd = self._y1 = self._y2 = self._e1 = self._e2 = 0.0
        self._clamped = 0
        self._primed = False
        self._fault = ""

    def step(self, measurement: float, reference: Reference) -> float:
        """One sample: adapt Kp, Kd, then the clamped voltage (V); NaN for non-finite inputs."""
        if not finite_inputs(measurement, reference):
            return nan
        y, r = measurement, reference.q
        if self._primed:
            qm, qmd, y1, y2, e1, e2 = self._qm, self._qmd, self._y1, self._y2, self._e1, self._e2
        else:
            qm, qmd, y1, y2, e1, e2 = y, 0.0, y, y, 0.0, 0.0
        kp, kd = self._kp, self._kd
        e = qm - y
        dy = y - y1
        refused: tuple[str, ...] = ()
        if not self._clamped:
            de = e - e1
            v = self._d0 * e + self._d1 * de + self._d2 * (de - e1 + e2)
            ddy = dy - y1 + y2
            gv = self._ga * v * ddy
            new_kp = kp * (1.0 + gv)
            new_kd = kd + kp * (self._bm * gv - self._gb * v * dy)
            if self._kp_min <= new_kp <= self._kp_max:  # False for NaN
                kp = new_kp
            else:
                refused = (_refused("Kp", new_kp, "V/rad", self._kp_min, self._kp_max, kp),)
            if 0.0 <= new_kd <= self._kd_max:
                kd = new_kd
            else:
                refused += (_refused("Kd", new_kd, "V·s/rad", 0.0, self._kd_max, kd),)
        raw = kp * (r - y) - kd * dy * self._inv_h
        next_qm = self._p11 * qm + self._p12 * qmd + self._g1 * r
        next_qmd = self._p21 * qm + self._p22 * qmd + self._g2 * r
        if isnan(raw) or not (isfinite(next_qm) and isfinite(next_qmd)):
            return nan  # inf − inf from inputs near 1e300 rad: keep the state finite
        u = clamp(raw, self._limit)
        self._kp, self._kd = kp, kd
        if refused:
            self._fault = f"the adaptation gave {' and '.join(refused)}"
        self._clamped = ((self._clamped << 1) | (u != raw)) & 3
        self._qm, self._qmd = next_qm, next_qmd
        self._y2, self._y1 = y1, y
        self._e2, self._e1 = e1, e
        self._primed = True
        return u


def _refused(name: str, value: float, unit: str, low: float, high: float, kept: float) -> str:
    """The fault clause for an adapted gain that was not taken."""
    return (
        f"{name} = {value:.6g} {unit}, outside [{low:.6g}, {high:.6g}], so kept the last good "
        f"{name} = {kept:.6g} {unit}"
    )


__all__ = ["MracGains", "MracLaw"]

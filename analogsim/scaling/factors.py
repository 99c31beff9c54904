"""The one scaling of analogsim: scale factors, coefficients as pot x gain, the time scale, and the
recovery transform back to problem units.

The textbook method (Cannon's state-variable form; the scaling transform of Achour and Rinard):
every problem variable ``v`` becomes the machine variable ``V = S_v v`` volts, ``S_v`` (volts
per problem unit) chosen from the variable's largest value so that ``|V|`` stays below the
reference; machine time is ``tau = beta t``. A term ``c m`` of ``dv/dt`` then feeds the
integrator of ``V`` with the weight ``w = |c| S_v / (beta k S_m)`` (``k`` the time-scale switch,
``S_m`` the scale of the signal carrying ``m``), realised as a pot setting times an input gain
of 1 or 10. Reading a record back is the inverse: ``v = V / S_v`` at ``t = tau / beta``.

Scale factors are rounded down to the preferred series ``SERIES`` (1, 2, 5 per decade) so that
ratios of scale factors are short decimals a four-digit pot sets exactly.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from .. import defaults
from ..errors import AnalogsimError

#: The preferred series of scale factors and time scales (per decade), used everywhere a
#: scale factor is chosen for a signal's range.
SERIES = defaults.SCALING_SERIES
#: Series kept for the Phase I generator (TR65-79 Figure 24), whose patches stay as they were:
#: scale denominators whose quotients must be exact on a four-digit pot (100/2.5 = 40), and a
#: finer two-digit series for full scales with no exactness constraint.
SERIES_EXACT = (1.0, 2.0, 2.5, 5.0)
SERIES_FINE = (1.0, 1.2, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0)
V_REF = defaults.V_REF
POT_DIGITS = defaults.POT_DIGITS
#: The smallest pot setting a four-digit dial sets (0.0001) and the largest (1.0000).
POT_MIN = 10.0 ** -POT_DIGITS
POT_MAX = 1.0
#: The one tolerance of the coefficient arithmetic (relative).
TOL = defaults.SCALING_TOL


class ScalingError(AnalogsimError):
    """A problem that cannot be scaled for the machine (one line, exit 2)."""


def clean(v):
    """A float rounded to 12 significant digits (no binary tails in patch files)."""
    return float(f"{float(v):.12g}")


def _candidates(x, series, error):
    """The series values x 10^k around a magnitude x > 0, ascending."""
    series = SERIES if series is None else series
    x = float(x)
    if not (x > 0 and math.isfinite(x)):
        raise error(f"cannot scale a magnitude of {x!r}")
    e = math.floor(math.log10(x))
    return x, [m * 10.0 ** k for k in (e - 1, e, e + 1, e + 2) for m in series]


def nice_floor(x, series=None, error=ScalingError):
    """Largest value of the preferred series x 10^k that is <= x (x > 0)."""
    x, values = _candidates(x, series, error)
    return clean(max(v for v in values if v <= x * (1 + TOL)))


def nice_ceil(x, series=None, error=ScalingError):
    """Smallest value of the preferred series x 10^k that is >= x (x > 0)."""
    x, values = _candidates(x, series, error)
    return clean(min(v for v in values if v >= x * (1 - TOL)))


def scale_factor(peak, margin=1.0, v_ref=V_REF):
    """Volts per problem unit for a variable whose largest |value| is ``peak``: the largest
    series value putting ``margin * peak`` at or below the reference."""
    peak = float(peak)
    if not (peak > 0 and math.isfinite(peak)):
        raise ScalingError(f"cannot scale a largest value of {peak!r}")
    return nice_floor(v_ref / (margin * peak))


def is_exact(setting, digits=POT_DIGITS):
    """True when a pot setting is a four-digit dial value."""
    return abs(round(setting, digits) - setting) <= 1e-9 * max(1.0, abs(setting))


@dataclass(frozen=True)
class Coefficient:
    """A weight w >= 0 on an amplifier input, as the machine sets it: ``gain`` (1 or 10) times
    ``setting`` (a pot, rounded to the dial) or a direct cord (``setting`` None)."""

    weight: float           # the weight asked for
    gain: int
    setting: float | None   # the dial, or None for a direct cord (w = gain exactly)

    @property
    def realised(self):
        return self.gain * (1.0 if self.setting is None else self.setting)

    @property
    def error(self):
        """Relative error of the realised weight (the pot precision lost)."""
        return abs(self.realised - self.weight) / self.weight if self.weight else 0.0


def gain_and_setting(k, what, digits=POT_DIGITS, error=ScalingError):
    """A coefficient k = gain x pot as (gain, pot setting): gain 1 or 10, the setting rounded to
    ``digits``. k must lie in [0, 10] (within the one tolerance)."""
    if not math.isfinite(k) or k < -TOL:
        raise error(f"{what}: coefficient {k!r} is negative or not finite (sign error)")
    k = max(k, 0.0)
    if k > 10.0 * (1 + TOL):
        raise error(f"{what}: coefficient {k:.4g} exceeds gain 10 x pot 1.0 (rescale the problem)")
    if k > 1.0 + TOL:
        return 10, round(min(k / 10.0, 1.0), digits)
    return 1, round(min(k, 1.0), digits)


def coefficient(w, what, digits=POT_DIGITS, error=ScalingError):
    """The weight w > 0 as a Coefficient: a direct cord when w is 1 or 10 within the
    tolerance, else a pot on a gain-1 (w <= 1) or gain-10 input. Refuses a weight the dial
    cannot set (below 0.0001) or the amplifier cannot take (above 10)."""
    if not (math.isfinite(w) and w > 0):
        raise error(f"{what}: weight {w!r} is not a positive number")
    for g in (1, 10):
        if abs(w - g) <= TOL * g:
            return Coefficient(w, g, None)
    gain, setting = gain_and_setting(w, what, digits, error)
    if setting < 10.0 ** -digits:
        raise error(f"{what}: weight {w:.3g} is below the smallest pot setting "
                    f"({10.0 ** -digits:g}); rescale (a larger scale factor or time scale)")
    return Coefficient(w, gain, setting)


@dataclass(frozen=True)
class TimeScale:
    """tau = beta t; ``switch`` the integrators' time-scale switch (1 or 10)."""

    beta: float
    switch: int


def choose_time_scale(rate_max, rate_min, omega, servos, time_scales=(1, 10), beta=None,
                      servo_omega=None):
    """The time scale of a problem whose integrator weights are ``rate / (beta k)``.

    ``rate_max``/``rate_min``: the largest and smallest weight at beta = k = 1 (1/s);
    ``omega``: the problem's fastest rate of change (rad per problem second); ``servos``: the
    patch has servo multipliers or resolvers, which must follow their signals (at most
    ``servo_omega`` rad per machine second). Prefers real time (beta 1, switch 1); otherwise the
    smallest series beta that keeps every weight at most 10 and the servos in range. With
    ``beta`` given, only the switch is chosen (x10 when the weights need it).
    """
    servo_omega = defaults.SCALING_SERVO_OMEGA if servo_omega is None else servo_omega
    if beta is not None:
        for k in time_scales:
            if rate_max / (beta * k) <= 10.0 * (1 + TOL):
                return TimeScale(float(beta), int(k))
        raise ScalingError(f"beta {beta:g}: the largest weight {rate_max / (beta * max(time_scales)):.4g}"
                           f" exceeds 10 even at time scale x{max(time_scales)}")
    need = rate_max / 10.0
    if servos and omega > 0:
        need = max(need, omega / servo_omega)
    b = 1.0 if need <= 1.0 * (1 + TOL) else nice_ceil(need)
    if rate_min > 0 and rate_min / b < POT_MIN * (1 - TOL):
        raise ScalingError(f"the slowest weight {rate_min:.3g}/s at beta {b:g} is below the "
                           f"smallest pot setting; the problem's rates span too wide a range")
    return TimeScale(b, int(time_scales[0]))


@dataclass(frozen=True)
class Recovery:
    """The recovery transform of one variable: problem value = volts / scale."""

    scale: float          # volts per problem unit
    beta: float           # machine seconds per problem second

    def value(self, volts):
        return volts / self.scale

    def time(self, tau):
        return tau / self.beta

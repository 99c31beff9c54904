"""Seeded, repeatable random ingredients of the realism effects.

Everything random is drawn from ``numpy.random.default_rng`` seeded by (profile seed, effect
name, component name, channel), so a value does not depend on the order components are built or
evaluated in: the same seed gives bit-identical runs, another seed other values.

* ``draw_uniform``: a fixed value per component (an offset), uniform in [-max, max];
* ``BandNoise``: band-limited noise as a smooth function of time, for RK stages;
* ``SmoothError``: a static error curve of a pot over its travel, zero at both ends;
* ``PeriodicError``: a static error curve of a sine/cosine pot over the angle.
"""
from __future__ import annotations

import math
import zlib

import numpy as np

from ..engine.expr import Context, Evaluator, inp


def key_of(*parts) -> list[int]:
    """Non-negative integers for a SeedSequence from text / int parts."""
    out = []
    for p in parts:
        if isinstance(p, (int, np.integer)) and not isinstance(p, bool):
            out.append(int(p) & 0xFFFFFFFF)
        else:
            out.append(zlib.crc32(str(p).encode("utf-8")))
    return out


def rng_for(seed, *parts) -> np.random.Generator:
    return np.random.default_rng(key_of(seed, *parts))


def draw_uniform(seed, effect, name, max_abs, channel=0):
    """One value uniform in [-max_abs, max_abs] for (effect, component, channel)."""
    if not max_abs:
        return 0.0
    return float(rng_for(seed, effect, name, channel).uniform(-max_abs, max_abs))


class _Curve:
    """A function of one variable written once, as expression nodes (``emit(ctx, v)``); calling
    it evaluates those nodes (a float, or numpy arrays elementwise)."""

    def __call__(self, v):
        ev = self.__dict__.get("_ev")
        if ev is None:
            ev = self._ev = Evaluator([self.emit(Context(), inp(0))])
        return ev(0.0, (v,), ())[0]


class BandNoise(_Curve):
    """Unit-rms band-limited noise n(t), a deterministic function of (machine) time.

    Independent, approximately normal samples are placed every ``interval`` seconds and joined
    by straight lines, so n(t) is continuous and every RK stage sees the same function of t
    whatever the step. Linear interpolation of unit samples has a time-averaged mean square of
    2/3, undone by the factor sqrt(3/2): the time-averaged rms is 1. The spectrum is that of a
    triangle-filtered sample train, flat to about 1/(2 interval) and falling beyond.

    The sample at index i is a keyed hash of i (counter-based, no stored state), computed with
    +, *, % on integers held exactly in doubles (every product below 2^53), so it is the same
    number on every path (plain floats, numpy arrays, generated code): ``emit`` writes it once,
    as expression nodes, and calling the noise evaluates them. The hash: an affine map of i mod P,
    then two rounds of ``x -> x^3 + c mod P`` (a permutation of Z_P, P = 67108859, a prime
    with P = 2 mod 3), then four more such rounds, each giving one uniform ``(x + 1/2) / P``;
    the sample is the Irwin-Hall sum of the four, ``(u1 + u2 + u3 + u4 - 2) sqrt(3)``: mean 0,
    variance 1, bounded at +-3.46 (a normal sample drawn without transcendental functions).
    The key (seed, effect, component, port) draws the map's constants. The samples repeat
    after P intervals (37 hours of machine time at 2 ms).
    """

    P = 67108859.0
    GAIN = math.sqrt(1.5)
    ROOT3 = math.sqrt(3.0)
    MIX = 2
    UNIFORMS = 4

    def __init__(self, seed, *key, interval=0.002):
        self.key = key_of(seed, *key)
        self.interval = float(interval)
        k = np.random.default_rng(self.key).integers(1, int(self.P), size=2 + self.MIX +
                                                     self.UNIFORMS)
        self.a, self.b = float(k[0]), float(k[1])
        self.c = [float(v) for v in k[2:]]

    def emit(self, ctx, t, key="noise"):
        """``n(t)`` as nodes. The keyed constants are parameters ``<key>.a`` ... of the
        generated program, so cases that differ only in their seed share one batch."""
        P = ctx.const(self.P)
        ka, kb = ctx.param(f"{key}.a", self.a), ctx.param(f"{key}.b", self.b)
        kc = [ctx.param(f"{key}.c{j}", c) for j, c in enumerate(self.c)]
        s = ctx.fn("max", t, 0.0) / ctx.const(self.interval)
        i = ctx.fn("floor", s)
        f = s - i

        def sample(idx):  # the unit sample at integer index idx >= 0
            x = (idx % P * ka + kb) % P
            for c in kc[:self.MIX]:
                x = (x * x % P * x + c) % P
            total = None  # sum of the (x + 1/2): integers below 2^28 and 2, exactly
            for c in kc[self.MIX:]:
                x = (x * x % P * x + c) % P
                total = x if total is None else total + x
            total = total + 0.5 * self.UNIFORMS
            return (total / P - 2.0) * ctx.const(self.ROOT3)

        return ctx.const(self.GAIN) * ((1.0 - f) * sample(i) + f * sample(i + 1.0))


def chebyshev_power(kind, n):
    """Power-basis coefficients (lowest first) of the Chebyshev polynomial T_n (``kind`` "T")
    or U_n ("U"): cos(n a) = T_n(cos a), sin((n + 1) a) = sin(a) U_n(cos a)."""
    prev, cur = [1.0], ([0.0, 1.0] if kind == "T" else [0.0, 2.0])
    if n == 0:
        return prev
    for _ in range(n - 1):  # p_{k+1} = 2 x p_k - p_{k-1}
        nxt = [0.0] + [2.0 * v for v in cur]
        for k, v in enumerate(prev):
            nxt[k] -= v
        prev, cur = cur, nxt
    return cur


def _power_sum(terms):
    """sum_m w_m p_m(x) of (weight, power coefficients) pairs -> power coefficients."""
    out = [0.0] * max(len(p) for _, p in terms)
    for w, p in terms:
        for k, v in enumerate(p):
            out[k] += w * v
    return out


def _horner(ctx, q, coeffs, key):
    """sum_k coeffs[k] q^k as nodes, nested (Horner); the coefficients are parameters
    ``<key>0``, ``<key>1`` ..."""
    value = None
    for k in range(len(coeffs) - 1, -1, -1):
        c = ctx.param(f"{key}{k}", coeffs[k])
        value = c if value is None else c + q * value
    return value


class SmoothError(_Curve):
    """A static error e(s) for s in [-1, 1] (pot travel), |e| <= 1 with max |e| = 1.

    ``e(s) = sum_m c_m sin(m pi (s + 1) / 2)``, m = 1..M with seeded normal c_m, scaled so its
    largest magnitude over the travel is exactly 1. Zero at both ends of the winding (a pot is
    exact at its terminals): a bow plus ripple, as a wire-wound pot's linearity error is.

    Evaluated as the same function in one sine and one cosine: with a = pi (s + 1) / 2 = pi/2 +
    u, u = pi s / 2, sin(m a) = sin(a) U_{m-1}(cos a) and sin a = cos u, cos a = -sin u, so
    ``e = cos(u) sum_m c_m U_{m-1}(-sin u)``, a polynomial in sin u (Horner) times cos u: two
    calls for M harmonics, equal to the sum of sines to rounding (1e-12 of the peak is held by
    the tests; it is some 1e-15).
    """

    HARMONICS = 3
    GRID = np.linspace(-1.0, 1.0, 2001)

    def __init__(self, seed, *key):
        c = rng_for(seed, *key).standard_normal(self.HARMONICS)
        self.m = np.arange(1, self.HARMONICS + 1, dtype=float)
        self._c = [float(v) for v in c]
        peak = np.max(np.abs(self(self.GRID)))  # the raw curve's largest magnitude
        del self._ev
        self.c = c / peak
        self._c = [float(v) for v in self.c]

    def poly(self):
        """Power coefficients of sum_m c_m U_{m-1}(-x) (lowest first)."""
        return _power_sum([(c * (-1.0) ** (m - 1), chebyshev_power("U", m - 1))
                           for m, c in enumerate(self._c, 1)])

    def emit(self, ctx, s, key="err"):
        """``e(s)`` as nodes; the polynomial's coefficients are parameters ``<key>.u0`` ... of
        the generated program."""
        u = ctx.const(0.5 * math.pi) * ctx.clip(s, -1.0, 1.0)
        return ctx.fn("cos", u) * _horner(ctx, ctx.fn("sin", u), self.poly(), f"{key}.u")


class PeriodicError(_Curve):
    """A static error e(theta) of a sine or cosine pot, periodic in theta (radians), max |e| = 1.

    ``e = sum_m c_m sin(m theta + phi_m)``, m = 1..M, seeded, scaled to a largest magnitude of 1
    over a turn.

    Evaluated as the same function from sin(theta) and cos(theta), which the resolver forms for
    its pots anyway (the nodes are shared): with a_m = c_m cos(phi_m), b_m = c_m sin(phi_m),
    ``e = sum_m a_m sin(m theta) + b_m cos(m theta) = sin(theta) A(cos theta) + B(cos theta)``,
    A = sum a_m U_{m-1}, B = sum b_m T_m, polynomials (Horner): no call of its own. Equal to
    the sum of sines to rounding for |theta| up to 1000 rad (1e-12 of the peak is held by the
    tests); beyond, the sum of sines' own rounding of m theta + phi_m is the larger error.
    """

    HARMONICS = 3
    GRID = np.linspace(-np.pi, np.pi, 3601)

    def __init__(self, seed, *key):
        rng = rng_for(seed, *key)
        c = rng.standard_normal(self.HARMONICS)
        self.phi = rng.uniform(0.0, 2.0 * np.pi, self.HARMONICS)
        self.m = np.arange(1, self.HARMONICS + 1, dtype=float)
        self._c = [float(v) for v in c]
        self._phi = [float(v) for v in self.phi]
        peak = np.max(np.abs(self(self.GRID)))  # the raw curve's largest magnitude over a turn
        del self._ev
        self.c = c / peak
        self._c = [float(v) for v in self.c]

    def polys(self):
        """Power coefficients (lowest first) of A and B."""
        pairs = list(enumerate(zip(self._c, self._phi), 1))
        a = _power_sum([(c * math.cos(p), chebyshev_power("U", m - 1)) for m, (c, p) in pairs])
        b = _power_sum([(c * math.sin(p), chebyshev_power("T", m)) for m, (c, p) in pairs])
        return a, b

    def emit(self, ctx, th, key="err"):
        """``e(theta)`` as nodes; the polynomials' coefficients are parameters ``<key>.a0``,
        ``<key>.b0`` ... of the generated program."""
        a, b = self.polys()
        q = ctx.fn("cos", th)
        return ctx.fn("sin", th) * _horner(ctx, q, a, f"{key}.a") + _horner(ctx, q, b, f"{key}.b")

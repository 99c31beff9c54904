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


class SmoothError(_Curve):
    """A static error e(s) for s in [-1, 1] (pot travel), |e| <= 1 with max |e| = 1.

    ``e(s) = sum_m c_m sin(m pi (s + 1) / 2)``, m = 1..M with seeded normal c_m, scaled so its
    largest magnitude over the travel is exactly 1. Zero at both ends of the winding (a pot is
    exact at its terminals): a bow plus ripple, as a wire-wound pot's linearity error is.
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

    def emit(self, ctx, s, key="err"):
        """``e(s)`` as nodes; the coefficients are parameters ``<key>.c1`` ... of the generated
        program."""
        ph = ctx.const(math.pi) * (ctx.clip(s, -1.0, 1.0) + 1.0) / 2.0
        total = None
        for m, c in zip(range(1, self.HARMONICS + 1), self._c):
            term = ctx.param(f"{key}.c{m}", c) * ctx.fn("sin", ctx.const(m) * ph)
            total = term if total is None else total + term
        return total


class PeriodicError(_Curve):
    """A static error e(theta) of a sine or cosine pot, periodic in theta (radians), max |e| = 1.

    ``e = sum_m c_m sin(m theta + phi_m)``, m = 1..M, seeded, scaled to a largest magnitude of 1
    over a turn.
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

    def emit(self, ctx, th, key="err"):
        """``e(theta)`` as nodes; the coefficients and phases are parameters ``<key>.c1``,
        ``<key>.phi1`` ... of the generated program."""
        total = None
        for m, c, p in zip(range(1, self.HARMONICS + 1), self._c, self._phi):
            arg = ctx.const(m) * th + ctx.param(f"{key}.phi{m}", p)
            term = ctx.param(f"{key}.c{m}", c) * ctx.fn("sin", arg)
            total = term if total is None else total + term
        return total

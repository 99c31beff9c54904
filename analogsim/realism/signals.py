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


def stack(values, x):
    """One derivative per state, like ``components.integrator.per_state`` but with a fast path
    for the engine's scalar states."""
    if len(x) and np.ndim(x[0]) == 0 and all(np.ndim(v) == 0 for v in values):
        return np.array([float(v) for v in values])
    out = []
    for j, value in enumerate(values):
        shape = np.broadcast_shapes(np.shape(value), np.shape(x[j]))
        out.append(np.broadcast_to(np.asarray(value, dtype=float), shape))
    return np.array(out, dtype=float)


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


class BandNoise:
    """Unit-rms band-limited noise n(t), a deterministic function of (machine) time.

    Independent standard normal samples are placed every ``interval`` seconds and joined by
    straight lines, so n(t) is continuous and every RK stage sees the same function of t
    whatever the step. The samples are generated lazily in blocks, each block from its own
    seed, so values do not depend on the order of evaluation. Linear interpolation of unit
    samples has a time-averaged mean square of 2/3, undone by the factor sqrt(3/2): the
    time-averaged rms is 1. The spectrum is that of a triangle-filtered sample train, flat to
    about 1/(2 interval) and falling beyond.
    """

    BLOCK = 4096
    GAIN = math.sqrt(1.5)

    def __init__(self, seed, *key, interval=0.002):
        self.key = key_of(seed, *key)
        self.interval = float(interval)
        self._blocks: dict[int, np.ndarray] = {}

    def _block(self, b):
        arr = self._blocks.get(b)
        if arr is None:
            arr = np.random.default_rng(self.key + [int(b) & 0xFFFFFFFF]).standard_normal(
                self.BLOCK)
            self._blocks[b] = arr
        return arr

    def samples(self, idx):
        """The raw unit-normal samples at integer indices (array or scalar, idx >= 0)."""
        idx = np.asarray(idx, dtype=np.int64)
        if idx.ndim == 0:
            i = int(idx)
            return float(self._block(i // self.BLOCK)[i % self.BLOCK])
        out = np.empty(idx.shape)
        blocks = idx // self.BLOCK
        for b in np.unique(blocks):
            sel = blocks == b
            out[sel] = self._block(int(b))[idx[sel] % self.BLOCK]
        return out

    def __call__(self, t):
        s = np.maximum(np.asarray(t, dtype=float), 0.0) / self.interval
        i = np.floor(s)
        f = s - i
        i = i.astype(np.int64)
        v = (1.0 - f) * self.samples(i) + f * self.samples(i + 1)
        return self.GAIN * v if np.ndim(v) else float(self.GAIN * v)


class SmoothError:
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
        peak = np.max(np.abs(self._raw(self.GRID, c)))
        self.c = c / peak
        self._c = [float(v) for v in self.c]

    def _raw(self, s, c):
        s = np.asarray(s, dtype=float)
        phase = np.multiply.outer(np.pi * (s + 1.0) / 2.0, self.m)
        return np.sin(phase) @ c

    def __call__(self, s):
        if np.ndim(s) == 0:  # scalar fast path (the engine's usual call)
            ph = math.pi * (min(max(float(s), -1.0), 1.0) + 1.0) / 2.0
            return sum(c * math.sin(m * ph) for c, m in zip(self._c, range(1, self.HARMONICS + 1)))
        s = np.clip(s, -1.0, 1.0)
        return self._raw(s, self.c)


class PeriodicError:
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
        peak = np.max(np.abs(self._raw(self.GRID, c)))
        self.c = c / peak
        self._c = [float(v) for v in self.c]
        self._phi = [float(v) for v in self.phi]

    def _raw(self, th, c):
        th = np.asarray(th, dtype=float)
        return np.sin(np.multiply.outer(th, self.m) + self.phi) @ c

    def __call__(self, th):
        if np.ndim(th) == 0:
            th = float(th)
            return sum(c * math.sin(m * th + p)
                       for c, m, p in zip(self._c, range(1, self.HARMONICS + 1), self._phi))
        return self._raw(th, self.c)

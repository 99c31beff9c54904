"""Realistic diode function generators: the squarer as N straight diode segments.

A fixed DFG squarer is a network of biased diodes: each diode, conducting above its breakpoint,
adds a slope, so the transfer curve is piecewise linear (research notes 3.2: "a scalloped
segment approximation of about 0.1-0.5 % FS"). With ``segments: N`` equally spaced breakpoints
over 0 .. v_ref in |in| and the chord fit (each segment the chord of the parabola)::

    out = f_N(|in|),  f_N linear between (k h, (k h)^2 / v_ref), h = v_ref / N, k = 0..N

the error is f_N - in^2/v_ref = (in - k h)((k + 1) h - in) / v_ref >= 0, largest mid-segment:
``h^2 / (4 v_ref)``, i.e. 0.25 % of full scale for N = 10. ``fit: equal_ripple`` lowers the curve
by half that, so the error alternates within +-h^2 / (8 v_ref) (a trimmed squarer; the output is
then -h^2/(8 v_ref) at zero input). ``abs_square`` gives sign(in) f_N(|in|). Beyond v_ref the last
segment is extended (the input amplifiers limit there anyway).

``RealSquarer.emit`` writes the curve once, as expression nodes (``ctx.interp``: np.interp's
arithmetic), with the extension and the shift.
"""
from __future__ import annotations

import numpy as np

from ..components.dfg import Squarer


class RealSquarer(Squarer):
    def __init__(self, name, params=None, machine=None, file=None, *, segments=None):
        self.fx_segments = segments
        super().__init__(name, params, machine, file)

    def _setup(self):
        super()._setup()
        seg = self.fx_segments
        self.n_segments = int(seg["segments"]) if seg else None
        if seg:
            v = self.machine.v_ref
            self.h = v / self.n_segments
            self.bx = np.linspace(0.0, v, self.n_segments + 1)
            self.by = self.bx ** 2 / v
            self.shift = self.h ** 2 / (8.0 * v) if seg.get("fit") == "equal_ripple" else 0.0
            self.last_slope = (self.by[-1] - self.by[-2]) / self.h

    def static_values(self):
        base = super().static_values()
        return f"{base} {self.n_segments}seg" if self.n_segments else base

    def emit(self, ctx):
        if not self.n_segments:
            return super().emit(ctx)
        v = ctx.u("in")
        vr = ctx.const(self.machine.v_ref)
        a = ctx.fn("abs", v)
        seg = ctx.interp(a, ctx.array(self.bx), ctx.array(self.by))
        ext = ctx.const(self.by[-1]) + ctx.const(self.last_slope) * (a - vr)
        f = ctx.where(a > vr, ext, seg)  # beyond v_ref the last segment extended
        if self.shift:
            f = f - ctx.const(self.shift)
        if self.function == "square":
            return [f]
        return [ctx.where(v > 0.0, f, ctx.where(v < 0.0, -f, 0.0 * f))]  # sign(in) f

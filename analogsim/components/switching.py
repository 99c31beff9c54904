"""Switching devices: electronic comparators with their relays."""
from __future__ import annotations

import numpy as np

from ..component import Component, register


@register
class Comparator(Component):
    """An electronic comparator of the PACE 231-R driving a relay (function switch).

    The comparator sums its two inputs and drives a relay (or electronic function switch)
    whose changeover contact connects the output to ``a`` or to ``b``; ``state`` reports the
    switch position as a logic voltage::

        out   = a        if in1 + in2 >= 0 else b
        state = +v_ref   if in1 + in2 >= 0 else -v_ref

    The relay is ideal (no hysteresis, no switching delay). The contact output is not an
    amplifier output: no limits.
    """

    type_name = "comparator"
    PARAMS = {}
    resources = {"comparator": 1}
    default_output = "out"
    default_input = "in1"
    THRESHOLD = 0.0  # volts: in1 + in2 at or above this selects a

    def _setup(self):
        self.inputs = ("in1", "in2", "a", "b")
        self.outputs = ("out", "state")
        self.feedthrough = frozenset(self.inputs)
        self.limits = {}
        self.state_limits = ()
        self.resources = {"comparator": 1}

    def output(self, t, u, x):
        closed = (u[0] + u[1]) >= self.THRESHOLD
        v = self.machine.v_ref
        out = np.where(closed, u[2], u[3])
        state = np.where(closed, v, -v)
        return [out[()], state[()]]

    def emit(self, ctx):
        closed = ctx.temp(f"({ctx.u('in1')} + {ctx.u('in2')}) >= {ctx.const(self.THRESHOLD)}")
        v = self.machine.v_ref
        return [ctx.where(closed, ctx.u("a"), ctx.u("b")),
                ctx.where(closed, ctx.const(v), ctx.const(-v))]

    def static_values(self):
        return "a if in1+in2>=0"

"""Switching devices: electronic comparators with their relays."""
from __future__ import annotations

import numpy as np

from ..component import Component, register


@register
class Comparator(Component):
    """An electronic comparator of the PACE 231-R driving a relay (function switch).

    The comparator sums its two inputs and throws a relay (or electronic function switch)
    whose changeover contact connects the output to ``a`` or to ``b``; ``state`` reports the
    switch position as a logic voltage. The relay has a position q (its one state, +1 or -1,
    no derivative): the engine throws it when the switching function in1 + in2 changes sign
    (an event located in time, engine/driver.py), never between events::

        out   = a if q > 0 else b            q -> +1 when in1 + in2 rises through 0,
        state = q * v_ref                    q -> -1 when it falls through 0

    Resting exactly on zero, the relay keeps its position. In RESET it settles on the sign of
    in1 + in2 (at or above 0 selects a). Called without a state (``x`` empty) the output follows
    in1 + in2 at once. The contact output is not an amplifier output: no limits.
    """

    type_name = "comparator"
    PARAMS = {}
    resources = {"comparator": 1}
    default_output = "out"
    default_input = "in1"
    THRESHOLD = 0.0  # volts: in1 + in2 at or above this selects a
    nstates = 1
    relay_states = (0,)
    settles_in_reset = True

    def _setup(self):
        self.inputs = ("in1", "in2", "a", "b")
        self.outputs = ("out", "state")
        # the contact passes a or b at once; in1 + in2 acts only through the relay's position
        self.feedthrough = frozenset(("a", "b"))
        self.limits = {}
        self.state_limits = ()
        self.resources = {"comparator": 1}

    def switching(self, t, u, x):
        """The switching function: in1 + in2 - threshold (its sign throws the relay)."""
        return [u[0] + u[1] - self.THRESHOLD]

    def output(self, t, u, x):
        if not len(x):  # no state: the relay follows in1 + in2 at once (as RESET settles it)
            x = self.reset_state(t, u, np.ones(1))
        return super().output(t, u, x)

    def initial_state(self):
        return np.ones(1)

    def emit(self, ctx):
        q = ctx.x(0)
        a, b = ctx.u("a"), ctx.u("b")
        # q strictly between -1 and 1 only in a sliding mode: the duty-cycle average
        mix = b + (a - b) * (q + 1.0) * 0.5
        return [ctx.where(q >= 1.0, a, ctx.where(q <= -1.0, b, mix)),
                q * ctx.const(self.machine.v_ref)]

    def emit_deriv(self, ctx):
        return [ctx.const(0.0)]

    def emit_reset(self, ctx):
        g = ctx.u("in1") + ctx.u("in2") - ctx.const(self.THRESHOLD)
        keep = ctx.where(ctx.x(0) > 0.0, 1.0, -1.0)
        return [ctx.where(g > 0.0, 1.0, ctx.where(g < 0.0, -1.0, keep))]

    def static_values(self):
        return "a if in1+in2>=0"

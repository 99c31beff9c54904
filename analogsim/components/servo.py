"""Servo multipliers."""
from __future__ import annotations

from ..component import Component, register


@register
class ServoMultiplier(Component):
    """A servo multiplier of the PACE 231-R.

    The real device is an electromechanical position servo: a servo amplifier and motor turn a
    shaft until a follow-up potentiometer on it matches the ``shaft`` input voltage, so the shaft
    angle is proportional to ``shaft``/v_ref. Ganged on the same shaft are K potentiometer
    "cups" (K = the machine's ``servo_cups``), each excited by another variable ``in_k``; the
    wiper of cup k then gives the product::

        out_k = shaft * in_k / v_ref,   k = 1..K

    Here the servo is ideal (the shaft follows its input instantly, every input feeds through).
    The shaft position is computed in ``shaft_position(u, x)``, so a later issue can give the
    servo states (finite bandwidth, rate and acceleration limits) by setting ``nstates``,
    ``deriv`` and returning the state there, and then dropping ``shaft`` from ``feedthrough``.
    The cup outputs are potentiometer wipers, not amplifier outputs: no limits.
    """

    type_name = "servo_multiplier"
    PARAMS = {}
    resources = {"servo_multiplier": 1}
    default_output = "out1"
    default_input = "shaft"

    def _setup(self):
        cups = self.machine.servo_cups
        self.cup_inputs = tuple(f"in{k}" for k in range(1, cups + 1))
        self.inputs = ("shaft",) + self.cup_inputs
        self.outputs = tuple(f"out{k}" for k in range(1, cups + 1))
        self.feedthrough = frozenset(self.inputs)
        self.linear_inputs = frozenset(self.cup_inputs)
        self.limits = {}
        self.state_limits = ()
        self.resources = {"servo_multiplier": 1}

    def shaft_position(self, u, x):
        """Shaft position in volts (ideal servo: the ``shaft`` input itself)."""
        return u[0]

    def emit(self, ctx):
        pos = ctx.u("shaft") / ctx.const(self.machine.v_ref)
        return [pos * ctx.u(p) for p in self.cup_inputs]

    def static_values(self):
        return f"x{self.machine.servo_cups}"

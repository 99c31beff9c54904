"""Signal sources: step, ramp, and the constant-speed resolver (sine-cosine generator).

Sources have no state; ``t`` is machine seconds and may be a scalar or an array.
"""
from __future__ import annotations

import math

from ..component import Component, Param, register


def _check_within_reference(component, name, value):
    v_ref = component.machine.v_ref
    if abs(value) > v_ref:
        component.fail(f"{value:g} V is beyond the reference (+-{v_ref:g} V)", field=name)


@register
class Step(Component):
    """A step: on the PACE 231-R, the reference switched onto a line at t0 by a function switch
    or relay.

    Equation: ``out = amplitude`` for ``t >= t0``, else 0 (amplitude default +v_ref, within the
    reference).
    """

    type_name = "step"
    PARAMS = {
        "t0": Param("float", default=0.0, doc="switching time, machine seconds"),
        "amplitude": Param("float", default=None, doc="volts after t0 (default +v_ref)"),
    }
    resources = {}
    default_output = "out"
    default_input = None

    def _setup(self):
        amp = self.params["amplitude"]
        if amp is None:
            amp = self.machine.v_ref
        _check_within_reference(self, "amplitude", amp)
        self.t0 = float(self.params["t0"])
        self.amplitude = float(amp)
        self.inputs = ()
        self.outputs = ("out",)
        self.feedthrough = frozenset()
        self.limits = {}
        self.state_limits = ()
        self.resources = {}

    def emit(self, ctx):
        t0 = ctx.param("t0", self.t0)
        return [ctx.where(ctx.t >= t0, ctx.param("amplitude", self.amplitude), 0.0)]

    def static_values(self):
        return f"{self.amplitude:g} V @ {self.t0:g} s"


@register
class Ramp(Component):
    """A ramp: on the PACE 231-R, an integrator charging from a constant (a reference pot).

    Equation: ``out = slope * (t - t0)`` for ``t >= t0``, else 0 (slope in volts per machine
    second). The output is an amplifier output and limits at the reference.
    """

    type_name = "ramp"
    PARAMS = {
        "t0": Param("float", default=0.0, doc="start time, machine seconds"),
        "slope": Param("float", required=True, doc="volts per machine second"),
    }
    resources = {}
    default_output = "out"
    default_input = None

    def _setup(self):
        self.t0 = float(self.params["t0"])
        self.slope = float(self.params["slope"])
        self.inputs = ()
        self.outputs = ("out",)
        self.feedthrough = frozenset()
        self.limits = self.amplifier_limits("out")
        self.state_limits = ()
        self.resources = {}

    def emit(self, ctx):
        t0 = ctx.param("t0", self.t0)
        slope = ctx.param("slope", self.slope)
        return [ctx.where(ctx.t >= t0, slope * (ctx.t - t0), 0.0)]

    def static_values(self):
        return f"{self.slope:g} V/s @ {self.t0:g} s"


@register
class SineCosine(Component):
    """A sine-cosine generator: a PACE 231-R resolver whose shaft is driven at constant speed.

    This is how the mooring-line report (TR65-79) generated its elliptical buoy excitation: a
    resolver turned at constant speed gives a sine and a cosine of the same frequency, scaled
    separately for the two axes of the ellipse. With f the ``frequency`` (Hz of machine time)
    and phi the ``phase_deg``::

        sin = A * sin(2 pi f t + phi),   cos = A * cos(2 pi f t + phi)

    where A is the ``r`` input when a cord is connected to it (the resolver's radius winding
    excited by a variable), else the ``amplitude`` parameter (default +v_ref). The resolver's
    outputs are buffered by amplifiers and limit at the reference.
    """

    type_name = "sine_cosine"
    PARAMS = {
        "frequency": Param("float", required=True, lo=0.0, doc="shaft speed, Hz machine time"),
        "phase_deg": Param("float", default=0.0, doc="shaft angle at t = 0, degrees"),
        "amplitude": Param("float", default=None,
                           doc="volts when r is not wired (default +v_ref)"),
    }
    resources = {"resolver": 1}
    default_output = "sin"
    default_input = "r"

    def _setup(self):
        amp = self.params["amplitude"]
        if amp is None:
            amp = self.machine.v_ref
        _check_within_reference(self, "amplitude", amp)
        self.frequency = float(self.params["frequency"])
        self.phase = math.radians(self.params["phase_deg"])
        self.amplitude = float(amp)
        self.inputs = ("r",)
        self.outputs = ("sin", "cos")
        self.feedthrough = frozenset({"r"})
        self.limits = self.amplifier_limits("sin", "cos")
        self.state_limits = ()
        self.resources = {"resolver": 1}

    def check_wiring(self):
        if "r" in self.connected and self.params["amplitude"] is not None:
            self.fail("amplitude is given but .r is wired (r sets the amplitude); keep one",
                      field="amplitude")

    def emit_angle(self, ctx):
        """The shaft angle 2 pi f t + phi (radians)."""
        f = ctx.param("frequency", self.frequency)
        ph = ctx.param("phase_deg", self.phase, bounds=(None, None))  # radians
        return ctx.const(2.0 * math.pi) * f * ctx.t + ph

    def emit_amplitude(self, ctx):
        return ctx.u("r") if "r" in self.connected else ctx.param("amplitude", self.amplitude)

    def emit(self, ctx):
        angle, a = self.emit_angle(ctx), self.emit_amplitude(ctx)
        return [a * ctx.fn("sin", angle), a * ctx.fn("cos", angle)]

    def static_values(self):
        label = f"{self.frequency:g} Hz"
        if self.params["phase_deg"]:
            label += f" {self.params['phase_deg']:g} deg"
        return label

"""Servo resolvers (polar <-> rectangular)."""
from __future__ import annotations

import numpy as np

from .. import defaults
from ..component import Component, Param, register


@register
class Resolver(Component):
    """A servo resolver of the PACE 231-R.

    The real device is a servo multiplier whose shaft carries sine and cosine potentiometers:
    the shaft angle theta is held as a voltage (``volts_per_degree``, 100 V = 180 degrees by
    default), and the sin/cos cups turn a radius voltage into its components. Their outputs are
    buffered by amplifiers, so ``sin``, ``cos``, ``r`` and ``theta`` limit at the reference.

    forward (``mode: forward``), polar to rectangular::

        sin = r * sin(theta),   cos = r * cos(theta)

    inverse (``mode: inverse``), rectangular to polar: the servo turns the shaft until the
    component of (x, y) across the shaft direction is nulled; with y the component along the
    sine direction and x along the cosine direction, so that y = r sin(theta), x = r cos(theta)::

        r = hypot(x, y),   theta = atan2(y, x)   (in volts: degrees * volts_per_degree)

    In both modes the spare cups ``c1``..``cM`` (M = the machine's ``resolver_cups``) on the
    same shaft resolve further variables through the same angle::

        ck_sin = c_k * sin(theta),   ck_cos = c_k * cos(theta)

    The mooring-line report (TR65-79, Figure 24) used exactly this: theta_1 was obtained by
    inverse resolution of (y0 - y1) and dh1, the two components of segment s1, and one cup of
    the same resolver multiplied the chosen tension T1 by sin theta1 and cos theta1.

    The servo is ideal here (instant, every input feeds through); at x = y = 0 the angle is 0.
    The cup outputs are potentiometer wipers: no limits.
    """

    type_name = "resolver"
    PARAMS = {
        "mode": Param("str", required=True, choices=("forward", "inverse"),
                      doc="forward: r, theta -> sin, cos; inverse: y, x -> r, theta"),
        "volts_per_degree": Param("float", default=defaults.RESOLVER_VOLTS_PER_DEGREE,
                                  doc="shaft angle scale"),
    }
    resources = {"resolver": 1}
    default_output = "sin"
    default_input = "r"

    def _setup(self):
        self.mode = self.params["mode"]
        vpd = self.params["volts_per_degree"]
        if vpd <= 0.0:
            self.fail(f"volts_per_degree must be positive, got {vpd!r}", field="volts_per_degree")
        self.volts_per_degree = float(vpd)
        cups = self.machine.resolver_cups
        self.cup_inputs = tuple(f"c{k}" for k in range(1, cups + 1))
        cup_outputs = tuple(f"c{k}_{f}" for k in range(1, cups + 1) for f in ("sin", "cos"))
        if self.mode == "forward":
            self.main_inputs = ("r", "theta")
            self.main_outputs = ("sin", "cos")
            self.default_input, self.default_output = "r", "sin"
        else:
            self.main_inputs = ("y", "x")
            self.main_outputs = ("r", "theta")
            self.default_input, self.default_output = "y", "theta"
        self.inputs = self.main_inputs + self.cup_inputs
        self.outputs = self.main_outputs + cup_outputs
        self.feedthrough = frozenset(self.inputs)
        # every output is linear in the cups (and, forward, in r) once the angle is held
        self.linear_inputs = frozenset(self.cup_inputs + (("r",) if self.mode == "forward"
                                                          else ()))
        self.limits = self.amplifier_limits(*self.main_outputs)
        self.state_limits = ()
        self.resources = {"resolver": 1}

    def check_wiring(self):
        needed = ("theta",) if self.mode == "forward" else ("y", "x")
        for port in needed:
            if port not in self.connected:
                self.fail(f"{self.mode} resolver needs a cord to .{port}", field=port)

    def emit_angle(self, ctx):
        """Shaft angle in radians (forward: from the theta input; inverse: atan2(y, x))."""
        if self.mode == "forward":
            vpd = ctx.param("volts_per_degree", self.volts_per_degree)
            return ctx.u("theta") / vpd * ctx.const(np.pi / 180.0)
        return ctx.fn("atan2", ctx.u("y"), ctx.u("x"))

    def emit(self, ctx):
        th = self.emit_angle(ctx)
        s, c = ctx.fn("sin", th), ctx.fn("cos", th)
        if self.mode == "forward":
            r = ctx.u("r")
            main = [r * s, r * c]
        else:
            vpd = ctx.param("volts_per_degree", self.volts_per_degree)
            main = [ctx.fn("hypot", ctx.u("x"), ctx.u("y")),
                    th * ctx.const(180.0 / np.pi) * vpd]
        cups = []
        for port in self.cup_inputs:
            ck = ctx.u(port)
            cups += [ck * s, ck * c]
        return main + cups

    def static_values(self):
        label = "fwd" if self.mode == "forward" else "inv"
        if self.volts_per_degree != defaults.RESOLVER_VOLTS_PER_DEGREE:
            label += f" {self.volts_per_degree:g} V/deg"
        return label

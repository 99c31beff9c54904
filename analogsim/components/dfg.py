"""Diode function generators: fixed (squarers), arbitrary (breakpoint) DFGs, diode limiters.

The 231R-V manual lists all three under "diode function generators"; the limiter lives here
for that reason.
"""
from __future__ import annotations

import numpy as np

from ..component import Component, Param, register


@register
class Squarer(Component):
    """A fixed diode function generator of the PACE 231-R: the squarer.

    On the real machine a network of biased diodes approximates the parabola by straight
    segments, followed by an output amplifier. Here the function is exact::

        function: square       out = in^2 / v_ref
        function: abs_square   out = in * |in| / v_ref   (sign-preserving, e.g. for drag)

    The output is an amplifier output and limits at the reference.
    """

    type_name = "squarer"
    FUNCTIONS = ("square", "abs_square")
    PARAMS = {
        "function": Param("str", default="square", choices=FUNCTIONS,
                          doc="square: in^2/v_ref; abs_square: in*|in|/v_ref"),
    }
    resources = {"squarer": 1}
    default_output = "out"
    default_input = "in"

    def _setup(self):
        self.function = self.params["function"]
        self.inputs = ("in",)
        self.outputs = ("out",)
        self.feedthrough = frozenset({"in"})
        self.limits = self.amplifier_limits("out")
        self.state_limits = ()
        self.resources = {"squarer": 1}

    def emit(self, ctx):
        v = ctx.u("in")
        vref = ctx.const(self.machine.v_ref)
        if self.function == "square":
            return [v * v / vref]
        return [v * ctx.fn("abs", v) / vref]

    def static_values(self):
        return "x^2" if self.function == "square" else "x|x|"


@register
class FunctionGenerator(Component):
    """An arbitrary (variable) diode function generator of the PACE 231-R.

    On the real machine each diode segment has a breakpoint and slope set on pots, giving a
    piecewise-linear function of the input. Here the function is given by breakpoints
    ``x`` (strictly increasing, volts) and ``y`` (volts), at least two, all within the
    reference::

        out = y_i + (y_{i+1} - y_i) * (in - x_i) / (x_{i+1} - x_i)   for x_i <= in <= x_{i+1}
        out = y_0 for in < x_0,   out = y_last for in > x_last      (clamped ends)

    The output is an amplifier output and limits at the reference.
    """

    type_name = "function_generator"
    MIN_BREAKPOINTS = 2
    PARAMS = {
        "x": Param("floats", required=True, doc="breakpoint inputs, volts, strictly increasing"),
        "y": Param("floats", required=True, doc="breakpoint outputs, volts"),
    }
    resources = {"function_generator": 1}
    default_output = "out"
    default_input = "in"

    def _setup(self):
        xs, ys = list(self.params["x"]), list(self.params["y"])
        v_ref = self.machine.v_ref
        if len(xs) < self.MIN_BREAKPOINTS:
            self.fail(f"needs at least {self.MIN_BREAKPOINTS} breakpoints, got {len(xs)}",
                      field="x")
        if len(ys) != len(xs):
            self.fail(f"y has {len(ys)} values but x has {len(xs)}", field="y")
        for i in range(1, len(xs)):
            if not xs[i] > xs[i - 1]:
                self.fail(f"x must be strictly increasing: x[{i}] = {xs[i]:g} does not exceed "
                          f"x[{i - 1}] = {xs[i - 1]:g}", field="x")
        for name, values in (("x", xs), ("y", ys)):
            for i, v in enumerate(values):
                if abs(v) > v_ref:
                    self.fail(f"{name}[{i}] = {v:g} V is beyond the reference (+-{v_ref:g} V)",
                              field=name)
        self.xp = np.array(xs, dtype=float)
        self.fp = np.array(ys, dtype=float)
        self.inputs = ("in",)
        self.outputs = ("out",)
        self.feedthrough = frozenset({"in"})
        self.limits = self.amplifier_limits("out")
        self.state_limits = ()
        self.resources = {"function_generator": 1}

    def emit(self, ctx):
        return [ctx.interp(ctx.u("in"), ctx.array(self.xp), ctx.array(self.fp))]

    def kinks(self, t, u, x):
        """Corner functions: the input less each breakpoint (a corner where one is zero)."""
        return u[0] - self.xp

    def static_values(self):
        return f"{len(self.xp)} pts"


@register
class Limiter(Component):
    """A diode limiter of the PACE 231-R.

    On the real machine biased diodes (bias from reference pots) across an amplifier's feedback
    clamp its output between two set levels. Equation: ``out = clip(in, lo, hi)``; lo < hi, both
    within the reference. The output is an amplifier output and limits at the reference.
    """

    type_name = "limiter"
    PARAMS = {
        "lo": Param("float", required=True, doc="lower limit, volts"),
        "hi": Param("float", required=True, doc="upper limit, volts"),
    }
    resources = {"limiter": 1}
    default_output = "out"
    default_input = "in"

    def _setup(self):
        lo, hi = self.params["lo"], self.params["hi"]
        v_ref = self.machine.v_ref
        for name, v in (("lo", lo), ("hi", hi)):
            if abs(v) > v_ref:
                self.fail(f"{v:g} V is beyond the reference (+-{v_ref:g} V)", field=name)
        if not lo < hi:
            self.fail(f"lo ({lo:g} V) must be below hi ({hi:g} V)", field="lo")
        self.lo, self.hi = float(lo), float(hi)
        self.inputs = ("in",)
        self.outputs = ("out",)
        self.feedthrough = frozenset({"in"})
        self.limits = self.amplifier_limits("out")
        self.state_limits = ()
        self.resources = {"limiter": 1}

    def emit(self, ctx):
        return [ctx.clip(ctx.u("in"), ctx.param("lo", self.lo), ctx.param("hi", self.hi))]

    def kinks(self, t, u, x):
        """Corner functions: the input less each limit (the limiter's corners)."""
        return np.array([u[0] - self.lo, u[0] - self.hi])

    def static_values(self):
        return f"{self.lo:g}..{self.hi:g}"

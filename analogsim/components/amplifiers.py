"""Operational amplifiers used as summers, inverters and open-loop (high-gain) amplifiers."""
from __future__ import annotations

import math

from ..component import Component, Param, register


def _is_number(value):
    return not isinstance(value, bool) and isinstance(value, (int, float)) and math.isfinite(value)


class GainedInputs:
    """Mixin for components with a summing input network ``in1``..``inN``.

    Each input resistor of a PACE amplifier network gives a gain the machine offers (1 or 10);
    ``gains`` in the patch maps input port -> gain, default 1. Unknown ports and gains the
    machine has not are refused. After ``_setup_gains`` the component has ``sum_ports``,
    ``gains`` (port -> float) and ``given_gains`` (what the patch set).
    """

    def _sum_port_names(self):
        return tuple(f"in{i}" for i in range(1, self.machine.amplifier_inputs + 1))

    def _setup_summing_ports(self, ports):
        """A memoryless amplifier on the network: one limited output, every input fed
        straight through and entering linearly, one amplifier of the machine."""
        self.inputs = ports
        self.outputs = ("out",)
        self.feedthrough = frozenset(ports)
        self.linear_inputs = frozenset(ports)
        self.limits = self.amplifier_limits("out")
        self.state_limits = ()
        self.resources = {"amplifier": 1}

    def _setup_gains(self, ports):
        given = self.params.get("gains") or {}
        for key in given:
            if key not in ports:
                self.fail(f"gains names {key!r}, which is not a summing input of a "
                          f"{self.type_name} ({ports[0]}..{ports[-1]})", field="gains")
        gains = {}
        for port in ports:
            if port in given:
                g = given[port]
                if not _is_number(g):
                    self.fail(f"gain on input {port} must be a number, got {g!r}", field="gains")
                gains[port] = self.check_gain(port, g)
            else:
                gains[port] = 1.0
        self.sum_ports = tuple(ports)
        self.gains = gains
        self.given_gains = {p: gains[p] for p in ports if p in given}

    def weighted_sum(self, u):
        """sum(g_i * u_i) over the summing inputs (broadcasts over a trailing batch axis)."""
        total = 0.0
        for port in self.sum_ports:
            total = total + self.gains[port] * u[self.index[port]]
        return total

    def emit_sum(self, ctx):
        """Source text of ``weighted_sum`` for the compiled path: the wired inputs in port order
        (an unwired input reads ground and adds an exact zero). Each gain is a setting
        (``gain:<port>``), not structure: patches that differ only in gains share one program
        and run as one batch."""
        terms = []
        for port in self.sum_ports:
            u = ctx.u(port)
            if u == "0.0":
                continue
            terms.append(f"{ctx.param(f'gain:{port}', self.gains[port])} * {u}")
        return "(" + " + ".join(terms) + ")" if terms else "0.0"

    def gains_label(self):
        """``x1,x10``: the gains of the wired inputs (or of those the patch set), in port order."""
        ports = [p for p in self.sum_ports if p in self.connected or p in self.given_gains]
        return ",".join(f"x{self.gains[p]:g}" for p in ports)


_GAINS = Param("gains", default=None, doc="input port -> gain (1 or 10), default 1 on each input")


@register
class Summer(GainedInputs, Component):
    """A summing amplifier of the PACE 231-R.

    A chopper-stabilised DC amplifier with a feedback resistor and an input network of
    resistors (``in1``..``inN``, gain 1 or 10 each); like every operational amplifier it
    inverts. Equation: ``out = -sum(g_i * in_i)``. The output limits at the reference.
    """

    type_name = "summer"
    affine = True
    PARAMS = {"gains": _GAINS}
    resources = {"amplifier": 1}
    default_output = "out"
    default_input = "in1"

    def _setup(self):
        ports = self._sum_port_names()
        self._setup_gains(ports)
        self._setup_summing_ports(ports)

    def output(self, t, u, x):
        return [-self.weighted_sum(u)]

    def emit(self, ctx):
        return [f"-{self.emit_sum(ctx)}"]

    def static_values(self):
        return self.gains_label()


@register
class Inverter(Component):
    """A sign-changing amplifier of the PACE 231-R (a summer with one gain-1 input).

    Equation: ``out = -in``. The output limits at the reference.
    """

    type_name = "inverter"
    affine = True
    PARAMS = {}
    resources = {"amplifier": 1}
    default_output = "out"
    default_input = "in"

    def _setup(self):
        self.inputs = ("in",)
        self.outputs = ("out",)
        self.feedthrough = frozenset({"in"})
        self.linear_inputs = frozenset({"in"})
        self.limits = self.amplifier_limits("out")
        self.state_limits = ()
        self.resources = {"amplifier": 1}

    def output(self, t, u, x):
        return [-u[0]]

    def emit(self, ctx):
        return [f"-{ctx.u('in')}"]

    def static_values(self):
        return "-1"


@register
class HighGain(GainedInputs, Component):
    """An amplifier of the PACE 231-R used open loop (no feedback element): high gain.

    With its feedback resistor removed the chopper-stabilised amplifier has its full DC gain A
    (the machine's ``high_gain``, or the ``gain`` parameter). Patched with a multiplier or
    squarer in an outer loop it forces that loop's error to (nearly) zero, which is how
    division, square roots and implicit equations were solved. Equation:
    ``out = -A * sum(g_i * in_i)``. The output limits at the reference.
    """

    type_name = "highgain"
    affine = True
    PARAMS = {
        "gains": _GAINS,
        "gain": Param("float", default=None, lo=0.0,
                      doc="open-loop gain A (default: the machine's high_gain)"),
    }
    resources = {"amplifier": 1}
    default_output = "out"
    default_input = "in1"

    def _setup(self):
        ports = self._sum_port_names()
        self._setup_gains(ports)
        gain = self.params["gain"]
        if gain is not None and gain <= 0.0:
            self.fail(f"open-loop gain must be positive, got {gain!r}", field="gain")
        self.open_loop_gain = float(self.machine.high_gain if gain is None else gain)
        self._setup_summing_ports(ports)

    def output(self, t, u, x):
        return [-self.open_loop_gain * self.weighted_sum(u)]

    def emit(self, ctx):
        a = ctx.param("gain", self.open_loop_gain)
        return [f"(-{a}) * {self.emit_sum(ctx)}"]

    def static_values(self):
        label = f"A={self.open_loop_gain:.3g}"
        gains = self.gains_label()
        return f"{label} {gains}" if gains else label

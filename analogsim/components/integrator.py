"""Integrators (summer-integrators with an initial-condition network)."""
from __future__ import annotations

import numpy as np

from ..component import Component, Param, register
from .amplifiers import _GAINS, GainedInputs


@register
class Integrator(GainedInputs, Component):
    """An integrator of the PACE 231-R: an amplifier with a feedback capacitor.

    The input network ``in1``..``inN`` (gain 1 or 10 each) charges the capacitor; the
    time-scale switch (time-scale programming: switched capacitors) multiplies every rate by
    k = 1 or 10. Like every amplifier it inverts. In RESET (IC) the capacitor is charged from
    the initial-condition network: the output is driven to ``-IC``, where IC is either the
    ``ic`` parameter (volts) or the voltage wired to the ``ic`` input (usually a pot on the
    reference). HOLD freezes it. The state is the output voltage::

        out = x,   dx/dt = -k * sum(g_i * in_i),   RESET: x = -IC

    i.e. ``out = -(IC + k * integral(sum(g_i * in_i)) dt)``. The output and the state limit at
    the reference (the capacitor cannot charge past the amplifier's swing).

    ``ic`` has no feedthrough: the ic input matters only in RESET, which the engine handles by
    calling ``reset_state`` until the IC networks settle.

    Electronic mode control (``mode_control: {high: OPERATE, low: HOLD}``): the integrator's
    own mode switches, driven by the logic level on its ``mc`` input, which must be wired from
    a comparator's ``state`` (its relay). high (relay at a) and low (relay at b) each select
    OPERATE (integrate), HOLD (frozen) or RESET: when the relay is thrown into that position
    the capacitor is charged from the IC network at that instant (the IC network read just
    before the throw: sample-and-hold, or the impulsive re-set of a velocity to -e v) and then
    held while the relay stays there. A level not given is OPERATE. The machine's own RESET,
    OPERATE and HOLD (``run.modes``) still act on the integrator as on every other::

        dx/dt = -k * sum(g_i * in_i)   if the level on mc selects OPERATE, else 0
    """

    type_name = "integrator"
    affine = True
    PARAMS = {
        "gains": _GAINS,
        "ic": Param("float", default=None,
                    doc="initial condition volts; the output resets to -ic (or wire .ic)"),
        "time_scale": Param("float", default=None,
                            doc="time-scale switch (rate multiplier), one of the machine's"),
        "mode_control": Param("modes", default=None, choices=("OPERATE", "HOLD", "RESET"),
                              doc="electronic mode control: {high: MODE, low: MODE} selected "
                                  "by a comparator's state wired to .mc"),
    }
    resources = {"amplifier": 1, "integrator": 1}
    default_output = "out"
    default_input = "in1"
    nstates = 1
    mode_controlled = True

    def _setup(self):
        v_ref = self.machine.v_ref
        ports = self._sum_port_names()
        self._setup_gains(ports)
        ic = self.params["ic"]
        if ic is not None and not -v_ref <= ic <= v_ref:
            self.fail(f"initial condition {ic:g} V is beyond the reference (+-{v_ref:g} V)",
                      field="ic")
        self.ic = ic
        scale = self.params["time_scale"]
        if scale is None:
            scale = self.machine.time_scale
        elif not any(abs(scale - s) < 1e-12 for s in self.machine.time_scales):
            allowed = " or ".join(f"{s:g}" for s in self.machine.time_scales)
            self.fail(f"time scale {scale:g} is not one the machine has ({allowed})",
                      field="time_scale")
        self.time_scale = float(scale)
        mc = self.params["mode_control"]
        self.mc_modes = None if mc is None else \
            (mc.get("high", "OPERATE"), mc.get("low", "OPERATE"))
        #: the logic levels (True: high) whose throw re-sets the state from the IC network
        self.reset_levels = () if mc is None else \
            tuple(lv for lv, m in zip((True, False), self.mc_modes) if m == "RESET")
        #: mode control gates the (affine) rate: (port, factor when it reads > 0, else)
        self.rate_gate = None if mc is None else ("mc",) + self._operating()
        self.inputs = ports + ("ic",) + (("mc",) if mc is not None else ())
        self.outputs = ("out",)
        self.feedthrough = frozenset()
        self.limits = self.amplifier_limits("out")
        self.state_limits = ((-v_ref, v_ref),)
        self.state_outputs = ("out",)
        self.resources = {"amplifier": 1, "integrator": 1}

    def check_wiring(self):
        wired = "ic" in self.connected
        if self.ic is None and not wired:
            self.fail("missing IC: give ic: volts or wire a pot to .ic", field="ic")
        if self.ic is not None and wired:
            self.fail("IC given twice: both ic: volts and a cord to .ic; keep one", field="ic")
        if self.mc_modes is not None and "mc" not in self.connected:
            self.fail("mode_control needs its logic level: wire a comparator's state to .mc",
                      field="mode_control")

    def rate_hint(self):
        """k * (sum of the gains of the wired summing inputs), 1/machine-second."""
        return self.time_scale * sum(self.gains[p] for p in self.sum_ports if p in self.connected)

    def _operating(self):
        """(high, low): 1.0 where the level selects OPERATE, else 0.0 (HOLD, RESET)."""
        return tuple(1.0 if m == "OPERATE" else 0.0 for m in self.mc_modes)

    def initial_state(self):
        return np.zeros(self.nstates)

    def emit(self, ctx):
        return [ctx.x(0)]

    def emit_deriv(self, ctx):
        rate = ctx.const(-self.time_scale) * self.emit_sum(ctx)
        if self.rate_gate is not None:
            _, hi, lo = self.rate_gate
            rate = rate * ctx.where(ctx.u("mc") > 0.0, ctx.const(hi), ctx.const(lo))
        return [rate]

    def emit_reset(self, ctx):
        return [-(ctx.param("ic", self.ic) if self.ic is not None else ctx.u("ic"))]

    def static_values(self):
        parts = []
        if self.ic is not None:
            parts.append(f"ic={self.ic:g}")
        gains = self.gains_label()
        if gains:
            parts.append(gains)
        if self.time_scale != self.machine.time_scale:
            parts.append(f"k={self.time_scale:g}")
        if self.mc_modes is not None:
            parts.append(f"mc: high {self.mc_modes[0]}, low {self.mc_modes[1]}")
        return " ".join(parts)

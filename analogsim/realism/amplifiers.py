"""Realistic operational amplifiers: junction offset, integrator drift, overload recovery.

Offset (``amplifier_offset``): the summing junction of a real amplifier sits at a small offset
e_j instead of 0 V. With inputs u_i through gains g_i (R_f / R_i) the output of a summer or an
inverter is then::

    out = -sum(g_i u_i) + (1 + G) e_j,   G = sum of the gains of the wired inputs

(the "noise gain" 1 + G). A high-gain (open-loop) amplifier gives
``out = -A (sum(g_i u_i) - G e_j)``: the implicit loop round it nulls ``sum(g_i u_i) - G e_j``.
e_j is drawn per amplifier, uniform in [-max, max] (seeded), unless pinned in ``values:``.

Drift (``integrator_drift``): an integrator's capacitor also charges from a constant
equivalent input offset (junction offset and grid current together), a drift rate d V/s at time
scale 1 drawn per integrator (uniform in [-max, max], seeded)::

    dx/dt = -k sum(g_i u_i) + k d      (k = the time-scale switch)

so with its inputs grounded an integrator ramps from its IC: ``out(t) = -IC + k d t``.

Overload recovery (``overload_recovery``): a chopper-stabilised amplifier driven past its swing
winds up (the stabiliser charges); once the drive returns within range it takes a while to
recover. Each amplifier gets a state w (volts, the wound-up offset at its output)::

    overloaded:     dw/dt = (w_target - w) / windup_time,
                    w_target = sign * min(excess, max_windup)   (summers: excess = |ideal| - v_ref;
                                                                integrators: max_windup)
    otherwise:      dw/dt = -w / recovery_time
    out = ideal + w          (the engine limits it at the reference, as before)

so after an overload the output stays at the rail while |ideal + w| > v_ref (held), then
approaches the ideal value with the time constant ``recovery_time`` (sluggish). The overload is
judged on the ideal output alone, so w cannot hold itself up. Summer, inverter and high-gain
states are not mode-controlled (an amplifier recovers in every mode); an integrator's w is part
of the integrator (RESET clears it, HOLD freezes it).

Every class here writes its arithmetic once, as ``emit``/``emit_deriv``/``emit_reset``
expression nodes (``output``, ``deriv``, ``reset_state`` and the compiled path come from them);
the offset and drift are parameters, so cases that differ only in their draws share one batch.
"""
from __future__ import annotations

import numpy as np

from ..components.amplifiers import HighGain, Inverter, Summer
from ..components.integrator import Integrator


class _Recovery:
    """Mixin: the overload-recovery state w of an amplifier."""

    def _setup_recovery(self):
        rec = self.fx_recovery
        if rec:
            self.t_wind = float(rec["windup_time_s"])
            self.t_rec = float(rec["recovery_time_s"])
            self.w_max = float(rec["max_windup_v"])

    def settling_rates(self):
        """(local state, rate 1/s) of the recovery state w (the last): it is zero until an
        overload and decays on its own, at most at 1/windup time (engine.driver.auto_step)."""
        return [(self.nstates - 1, 1.0 / self.t_wind)] if self.fx_recovery else []

    def emit_recovery_rate(self, ctx, ideal, w):
        """dw/dt for an amplifier whose unlimited ideal output is ``ideal``: w_target =
        sign(ideal) min(|ideal| - v_ref, max_windup) while |ideal| > v_ref.

        Written as nested where()s on ``ideal`` alone, so that the scalar code, whose where()
        evaluates only the branch taken, costs two comparisons and -w/recovery_time while the
        amplifier is within range (no abs(), no min(), nothing formed for the overload)."""
        L, wm = self.machine.v_ref, self.w_max
        tw = ctx.const(self.t_wind)
        # min(ideal - L, wm) as the comparison of ideal with the folded L + wm
        up = ctx.where(ideal > ctx.const(L + wm), ctx.const(wm), ideal - L)
        down = ctx.where(ideal < ctx.const(-(L + wm)), ctx.const(-wm), ideal + L)
        return ctx.where(ideal > L, (up - w) / tw,
                         ctx.where(ideal < -L, (down - w) / tw, -w / ctx.const(self.t_rec)))


def _connected_gain(comp):
    return sum(comp.gains[p] for p in comp.sum_ports if p in comp.connected)


class _RealSumming(_Recovery):
    """Mixin for summers and high-gain amplifiers (GainedInputs) and inverters."""

    def __init__(self, name, params=None, machine=None, file=None, *, offset=0.0,
                 recovery=None):
        self._init_fx(offset, recovery)
        super().__init__(name, params, machine, file)

    def _setup(self):
        super()._setup()
        self._setup_fx()

    def _init_fx(self, offset, recovery):
        self.offset = float(offset or 0.0)  # junction offset e_j, volts
        self.fx_recovery = recovery

    def _setup_fx(self):
        self._setup_recovery()
        # affine (engine/vector.py) unless the recovery state's rate, which is not, is there
        self.affine = not self.fx_recovery
        self.nstates = 1 if self.fx_recovery else 0
        self.mode_controlled = False
        self.state_limits = ()

    def input_gain(self):
        return _connected_gain(self)

    def initial_state(self):
        return np.zeros(self.nstates)

    def rate_hint(self):
        return 1.0 / self.t_rec if self.fx_recovery else 0.0

    def emit_ideal(self, ctx):
        """The unlimited output of the amplifier with its junction offset (a node)."""
        raise NotImplementedError

    def emit(self, ctx):
        v = self.emit_ideal(ctx)
        return [v + ctx.x(0) if self.fx_recovery else v]

    def emit_deriv(self, ctx):
        if not self.fx_recovery:
            return []
        return [self.emit_recovery_rate(ctx, self.emit_ideal(ctx), ctx.x(0))]

    def _emit_offset(self, ctx, value):
        """The offset term as a parameter (volts), or None when it is exactly zero."""
        return ctx.param("offset", value) if value else None


class RealSummer(_RealSumming, Summer):
    """A summer with a junction offset (``amplifier_offset``) and overload recovery."""

    def emit_ideal(self, ctx):
        c = self._emit_offset(ctx, (1.0 + self.input_gain()) * self.offset)
        v = -self.emit_sum(ctx)
        return v if c is None else v + c


class RealInverter(_RealSumming, Inverter):
    """An inverter with a junction offset and overload recovery."""

    def input_gain(self):
        return 1.0 if "in" in self.connected else 0.0

    def emit_ideal(self, ctx):
        c = self._emit_offset(ctx, (1.0 + self.input_gain()) * self.offset)
        v = -ctx.u("in")
        return v if c is None else v + c


class RealHighGain(_RealSumming, HighGain):
    """An open-loop amplifier with a junction offset and overload recovery."""

    def emit_ideal(self, ctx):
        a = ctx.param("gain", self.open_loop_gain)
        c = self._emit_offset(ctx, self.input_gain() * self.offset)
        s = self.emit_sum(ctx)
        return -a * s if c is None else -a * (s - c)


class RealIntegrator(_Recovery, Integrator):
    """An integrator with ``integrator_drift`` (drift rate d, V/s at time scale 1) and
    ``overload_recovery`` (a second state w)."""

    def __init__(self, name, params=None, machine=None, file=None, *, drift=0.0, recovery=None):
        self.drift = float(drift or 0.0)
        self.fx_recovery = recovery
        super().__init__(name, params, machine, file)

    def _setup(self):
        super()._setup()
        self._setup_recovery()
        self.nstates = 2 if self.fx_recovery else 1
        self.affine = not self.fx_recovery  # the drift is a constant term: still affine
        # only the capacitor (state 0) limits at the swing; w is an offset, unlimited
        self.state_limits = ((-self.machine.v_ref, self.machine.v_ref),)
        self.state_outputs = ("out",)

    def initial_state(self):
        return np.zeros(self.nstates)

    def emit(self, ctx):
        return [ctx.x(0) + ctx.x(1)] if self.fx_recovery else [ctx.x(0)]

    def emit_deriv(self, ctx):
        k = self.time_scale
        dx = ctx.const(-k) * self.emit_sum(ctx)
        if k * self.drift:
            dx = dx + ctx.param("drift", k * self.drift)
        if not self.fx_recovery:
            return [dx]
        x0, x1 = ctx.x(0), ctx.x(1)
        L = ctx.const(self.machine.v_ref)
        wm, tw = ctx.const(self.w_max), ctx.const(self.t_wind)
        # w_target = sign(dx) w_max while the capacitor is pushed past its swing; one where()
        # per side, so that within the swing the scalar code tests x0 and takes -w/t_rec
        dw = ctx.where((x0 >= L) & (dx > 0.0), (wm - x1) / tw,
                       ctx.where((x0 <= -L) & (dx < 0.0), (-wm - x1) / tw,
                                 -x1 / ctx.const(self.t_rec)))
        return [dx, dw]

    def emit_reset(self, ctx):
        ic = ctx.param("ic", self.ic) if self.ic is not None else ctx.u("ic")
        if self.fx_recovery:
            return [-ic, 0.0 * ic]
        return [-ic]

"""Realistic servo multipliers and resolvers: shaft dynamics, static error, wiper noise.

Servo dynamics (``servo_dynamics``, ``resolver_dynamics``): the shaft is a position servo with
two states, shaft position p (volts: the follow-up pot's reading; for a resolver the angle in
the resolver's volts) and shaft velocity w (V/s)::

    dp/dt = clip(w, -w_max, w_max)
    dw/dt = wn^2 e - 2 zeta wn w           (0 while |w| >= w_max and pushing outwards)

with e the position error: for a servo multiplier and a forward resolver ``e = in - p`` (the
shaft input less the follow-up pot); for an inverse resolver the servo nulls the component of
(x, y) across the shaft, ``y cos(theta) - x sin(theta) = r sin(theta_true - theta)``, scaled so
that at r = v_ref the small-signal loop has the same wn (the loop gain falls with r, as a
resolver servo's does; ``radius_normalised: true`` divides by r instead, an AGC'd servo). The
rate limit makes a large step a ramp at w_max (full scale, 100 V, in 0.1 s at 1000 V/s). Small
signals see the linear 2nd-order response: a sine of angular frequency w lags by
``atan2(2 zeta w/wn, 1 - (w/wn)^2)`` with gain ``1/sqrt((1 - (w/wn)^2)^2 + (2 zeta w/wn)^2)``.
The cups multiply by the shaft position p, not by the input, so a machine run too fast shows
servo lag. The shaft input leaves ``feedthrough`` (it acts through the states). These states
are not mode-controlled: servos run in every mode; ``reset_state`` is the settled shaft (the
input position, at rest) for an engine whose RESET settles non-mode-controlled states.

An inverse resolver's shaft turns continuously; its ``theta`` output (the follow-up pot) reads
the angle wrapped to (-180, 180] degrees, and ``r`` is the in-line component
``x cos(theta) + y sin(theta)`` through the same (lagging) shaft. The null and r are formed by
the resolver's own sine/cosine pots, static error included, so a static error also shifts the
angle the servo stops at.

Static error (``multiplier_static_error``, ``resolver_static_error``): each cup's ratio has a
seeded smooth error curve of the shaft position (``SmoothError``; zero at the winding ends) or of
the angle (``PeriodicError``), of largest magnitude ``fraction_fs`` of the excitation.

Wiper noise (``resolver_wiper_noise``): TR65-79 p. 41, "Noise in the system most likely arose
from the wiper contacts of the resolvers". Every resolver pot output (sin, cos, cups; inverse:
r, theta) gets independent band-limited noise of rms ``rms_fraction`` of its excitation (theta:
of v_ref), seeded per component and output.

Each class writes its arithmetic once, as ``emit`` (and ``emit_deriv``, ``emit_reset`` for the
shaft states) expression nodes: the error curves' sums of sines, the wiper noise's hashed
samples (``BandNoise.emit``), the rate limit as a clip and a where; ``output``, ``deriv`` and
the compiled path come from them. The servos are not mode-controlled: ``runtime.settle``
applies ``reset_state`` (the settled shaft) and presets the shaft.
"""
from __future__ import annotations

import math

import numpy as np

from ..components.resolver import Resolver
from ..components.servo import ServoMultiplier
from ..components.sources import SineCosine
from .signals import BandNoise, PeriodicError, SmoothError


class ServoShaft:
    """The 2nd-order rate-limited position servo shared by multipliers and resolvers."""

    def __init__(self, natural_frequency_hz, damping, max_rate_v_per_s=None, **_):
        self.wn = 2.0 * math.pi * float(natural_frequency_hz)
        self.zeta = float(damping)
        self.w_max = None if max_rate_v_per_s in (None, 0) else float(max_rate_v_per_s)

    def emit_deriv(self, ctx, err, w, gain=None):
        """[dp/dt, dw/dt] for position error ``err`` (volts) and speed ``w`` (nodes; gain: a
        node or None for wn^2)."""
        k = ctx.const(self.wn * self.wn) if gain is None else gain
        acc = k * err - ctx.const(2.0 * self.zeta * self.wn) * w
        if self.w_max is None:
            return [w, acc]
        wm = ctx.const(self.w_max)
        stop = ((w >= wm) & (acc > 0.0)) | ((w <= -wm) & (acc < 0.0))
        return [ctx.clip(w, -wm, wm), ctx.where(stop, 0.0, acc)]

    def phase_lag(self, omega):
        """Small-signal phase lag (rad) of the shaft behind a sine of angular frequency omega."""
        q = omega / self.wn
        return math.atan2(2.0 * self.zeta * q, 1.0 - q * q)

    def gain(self, omega):
        q = omega / self.wn
        return 1.0 / math.hypot(1.0 - q * q, 2.0 * self.zeta * q)


class _ShaftStates:
    """The states of a servo-driven shaft (position, speed): preset by the servo's settling in
    RESET (``realism.settle``), or at rest. A stable loop of known bandwidth (``rate_hint``: wn)
    following its input: both states are declared self-settling (``settling_rates``), so the
    engine steps them for stability, the step's accuracy chosen on the circuit's slow modes
    (``engine.driver.auto_step``: h wn <= 1)."""

    def settling_rates(self):
        """(local state, rate 1/s): position and speed, at the shaft's wn."""
        return [(j, self.shaft.wn) for j in range(self.nstates)] if self.shaft else []

    def initial_state(self):
        if self.preset is not None and len(self.preset) == self.nstates:
            return np.array(self.preset, dtype=float)
        return np.zeros(self.nstates)

    def rate_hint(self):
        return self.shaft.wn if self.shaft is not None else 0.0


class RealServoMultiplier(_ShaftStates, ServoMultiplier):
    """A servo multiplier with ``servo_dynamics`` (dict or None) and
    ``multiplier_static_error`` (dict with fraction_fs or None)."""

    def __init__(self, name, params=None, machine=None, file=None, *, dynamics=None,
                 static_error=None, seed=0):
        self.fx_dynamics = dynamics
        self.fx_static = static_error
        self.seed = seed
        super().__init__(name, params, machine, file)

    def _setup(self):
        super()._setup()
        self.shaft = ServoShaft(**self.fx_dynamics) if self.fx_dynamics else None
        if self.shaft is not None:
            self.nstates = 2
            self.feedthrough = frozenset(self.cup_inputs)
        else:
            self.nstates = 0
        self.settles_in_reset = self.shaft is not None
        self.preset = None  # settled [position, velocity] (runtime.settle)
        self.mode_controlled = False
        self.state_limits = ()
        self.errors = None
        if self.fx_static:
            self.errors = [SmoothError(self.seed, "multiplier_static_error", self.name, k)
                           for k in range(len(self.cup_inputs))]
            self.error_fraction = float(self.fx_static["fraction_fs"])

    def emit(self, ctx):
        src = ctx.x(0) if self.shaft is not None else ctx.u("shaft")
        pos = src / ctx.const(self.machine.v_ref)
        if self.errors is None:
            return [pos * ctx.u(p) for p in self.cup_inputs]
        f = ctx.const(self.error_fraction)
        out = []
        for port, e in zip(self.cup_inputs, self.errors):
            if ctx.wired(port):
                out.append((pos + f * e.emit(ctx, pos, key=f"err.{port}")) * ctx.u(port))
            else:
                out.append(pos * ctx.u(port))
        return out

    def emit_deriv(self, ctx):
        if self.shaft is None:
            return []
        return self.shaft.emit_deriv(ctx, ctx.u("shaft") - ctx.x(0), ctx.x(1))

    def emit_reset(self, ctx):
        # runtime.settle: the shaft settled on its input, at rest
        if self.shaft is None:
            return []
        u = ctx.u("shaft")
        return [u, 0.0 * u]


class _ResolverFunctions:
    """sin/cos of the shaft angle with optional static error and wiper noise (per output)."""

    def _setup_functions(self, n_channels):
        st = self.fx_static
        self.err_fraction = float(st["fraction_fs"]) if st else 0.0
        # one error curve per pot: (channel, "sin"/"cos")
        self.err_curves = {}
        if st:
            for ch in range(n_channels):
                for fn in ("sin", "cos"):
                    self.err_curves[(ch, fn)] = PeriodicError(self.seed, "resolver_static_error",
                                                              self.name, ch, fn)
        nz = self.fx_noise
        self.noise_rms = float(nz["rms_fraction"]) if nz else 0.0
        self.noises = {}
        if nz:
            for j, port in enumerate(self.outputs):
                self.noises[port] = BandNoise(self.seed, "resolver_wiper_noise", self.name, port,
                                              interval=nz["sample_interval_s"])

    def emit_sc(self, ctx, th, ch):
        """(sin, cos) of angle th (rad) as pot pair ``ch`` gives them (static error added)."""
        s, c = ctx.fn("sin", th), ctx.fn("cos", th)
        if self.err_curves:
            f = ctx.const(self.err_fraction)
            s = s + f * self.err_curves[(ch, "sin")].emit(ctx, th, key=f"err.{ch}.sin")
            c = c + f * self.err_curves[(ch, "cos")].emit(ctx, th, key=f"err.{ch}.cos")
        return s, c

    def emit_noisy(self, ctx, port, value, excitation):
        """``value`` with the wiper noise of ``port``, rms in proportion to |excitation|."""
        if not self.noises:
            return value
        n = self.noises[port].emit(ctx, ctx.t, key=f"noise.{port}")
        return value + ctx.const(self.noise_rms) * ctx.fn("abs", excitation) * n


class RealResolver(_ShaftStates, _ResolverFunctions, Resolver):
    """A servo resolver with ``resolver_dynamics``, ``resolver_static_error``,
    ``resolver_wiper_noise`` (each a dict or None)."""

    def __init__(self, name, params=None, machine=None, file=None, *, dynamics=None,
                 static_error=None, noise=None, seed=0):
        self.fx_dynamics = dynamics
        self.fx_static = static_error
        self.fx_noise = noise
        self.seed = seed
        super().__init__(name, params, machine, file)

    def _setup(self):
        super()._setup()
        dyn = self.fx_dynamics
        self.shaft = ServoShaft(**dyn) if dyn else None
        self.radius_normalised = bool(dyn.get("radius_normalised")) if dyn else False
        if self.shaft is not None:
            self.nstates = 2
            if self.mode == "forward":
                self.feedthrough = frozenset(p for p in self.inputs if p != "theta")
        else:
            self.nstates = 0
        self.settles_in_reset = self.shaft is not None
        self.preset = None  # settled [angle, velocity] (runtime.settle)
        self.mode_controlled = False
        self.state_limits = ()
        self._setup_functions(1 + len(self.cup_inputs))
        # rad per volt of shaft angle
        self.rad_per_volt = math.radians(1.0 / self.volts_per_degree)

    def emit_angle(self, ctx):
        """Shaft angle in radians: the servo state when it has one, else where an ideal servo
        stops: for an inverse resolver with static error, the null of its own (erroneous)
        sine/cosine pots, found by three Newton steps from atan2(y, x)."""
        if self.shaft is not None:
            return ctx.x(0) * ctx.const(self.rad_per_volt)
        th = super().emit_angle(ctx)
        if self.mode == "inverse" and self.err_curves:
            y, xx = ctx.u("y"), ctx.u("x")
            rad = ctx.fn("hypot", xx, y)
            for _ in range(3):
                s, c = self.emit_sc(ctx, th, 0)
                # y cos - x sin = r sin(theta_true - theta): turn towards the null
                th = th + ctx.where(rad > 0.0, (y * c - xx * s) / ctx.fn("max", rad, 1e-300), 0.0)
        return th

    def emit(self, ctx):
        th = self.emit_angle(ctx)
        s, c = self.emit_sc(ctx, th, 0)
        if self.mode == "forward":
            r = ctx.u("r")
            main = [self.emit_noisy(ctx, "sin", r * s, r), self.emit_noisy(ctx, "cos", r * c, r)]
        else:
            y, xx = ctx.u("y"), ctx.u("x")
            r = xx * c + y * s  # the in-line component through the shaft's own pots
            if self.shaft is not None:
                theta_v = ctx.x(0)
            else:
                vpd = ctx.param("volts_per_degree", self.volts_per_degree)
                theta_v = th * ctx.const(180.0 / np.pi) * vpd
            rad = ctx.fn("hypot", xx, y)
            # the follow-up pot's wiper noise, then the pot's wrap at +-180 degrees
            tv = self.emit_noisy(ctx, "theta", theta_v, ctx.const(self.machine.v_ref))
            half = ctx.const(180.0 * self.volts_per_degree)
            wrapped = half - (half - tv) % ctx.const(2.0 * 180.0 * self.volts_per_degree)
            main = [self.emit_noisy(ctx, "r", r, rad), wrapped]
        cups = []
        for k, port in enumerate(self.cup_inputs):
            ck = ctx.u(port)
            sk, ckc = self.emit_sc(ctx, th, k + 1)
            cups += [self.emit_noisy(ctx, f"{port}_sin", ck * sk, ck),
                     self.emit_noisy(ctx, f"{port}_cos", ck * ckc, ck)]
        return main + cups

    def emit_deriv(self, ctx):
        if self.shaft is None:
            return []
        if self.mode == "forward":
            return self.shaft.emit_deriv(ctx, ctx.u("theta") - ctx.x(0), ctx.x(1))
        y, xx = ctx.u("y"), ctx.u("x")
        s, c = self.emit_sc(ctx, self.emit_angle(ctx), 0)  # the resolver's own pots: the null
        across = y * c - xx * s  # r sin(theta_true - theta), volts
        # small signal: across = r * dtheta_rad = r * rad_per_volt * dtheta_volts
        wn2 = self.shaft.wn ** 2
        if self.radius_normalised:
            rad = ctx.fn("max", ctx.fn("hypot", xx, y), ctx.const(1e-3 * self.machine.v_ref))
            gain = ctx.const(wn2) / (ctx.const(self.rad_per_volt) * rad)
        else:
            gain = ctx.const(wn2 / (self.rad_per_volt * self.machine.v_ref))
        return self.shaft.emit_deriv(ctx, across, ctx.x(1), gain=gain)

    def emit_reset(self, ctx):
        # see RealServoMultiplier.emit_reset
        if self.shaft is None:
            return []
        if self.mode == "forward":
            pos = ctx.u("theta")
        else:
            th = ctx.fn("atan2", ctx.u("y"), ctx.u("x"))
            pos = th * ctx.const(180.0 / np.pi) * ctx.const(self.volts_per_degree)
        return [pos, 0.0 * pos]


class RealSineCosine(_ResolverFunctions, SineCosine):
    """The constant-speed resolver with ``resolver_static_error`` and ``resolver_wiper_noise``
    (its shaft is driven at constant speed: no servo lag)."""

    def __init__(self, name, params=None, machine=None, file=None, *, static_error=None,
                 noise=None, seed=0):
        self.fx_static = static_error
        self.fx_noise = noise
        self.seed = seed
        super().__init__(name, params, machine, file)

    def _setup(self):
        super()._setup()
        self._setup_functions(1)

    def emit(self, ctx):
        angle, a = self.emit_angle(ctx), self.emit_amplitude(ctx)
        s, c = self.emit_sc(ctx, angle, 0)
        return [self.emit_noisy(ctx, "sin", a * s, a), self.emit_noisy(ctx, "cos", a * c, a)]

"""A scaled problem realised as a circuit of PACE 231-R components (through the patch builder).

Every variable ``v`` is one amplifier whose output is ``+S_v v`` volts: an integrator for a
state (``v' = ...``), a summer for an algebraic variable, a high-gain amplifier with a servo
multiplier in its feedback for a quotient (``z = a/b``). Each term ``c m`` of a right-hand side
is the signal carrying the monomial ``m`` (built once, shared) through a pot and an input gain.
A monomial is decomposed (``decompose``) into units the machine has:

* a number: the reference (``+REF``/``-REF``, 100 V per unit);
* a variable: its amplifier; ``t``: a ramp;
* ``sin``/``cos`` of ``w t + phi``: a resolver turned at constant speed (``sine_cosine``); of
  anything else: a forward resolver whose shaft angle is a summer at 100/pi V per radian;
* a tabulated function of a variable or of t: a diode function generator;
* ``x**2``: a squarer (X^2/100); ``x*abs(x)``: a squarer in abs_square mode;
* any other product: a servo multiplier, the first unit on the shaft, the rest on a cup
  (out = shaft * cup / 100; up to five cups share a shaft).

The scale of a monomial's signal follows from the variables' scales alone (``mono_scale``;
``mono_log_scale`` gives the same as a linear form in log scales for the optimiser).
"""
from __future__ import annotations

import math

import numpy as np

from .builder import PatchBuilder, record_interval
from .factors import V_REF, Coefficient, ScalingError, coefficient, nice_floor
from .problem import TIME, Quotient, evaluate, mono, poly_text, thaw

#: Resolver shaft scale: 100 V = 180 degrees, so pi radians per 100 V.
ANGLE_SCALE = V_REF / math.pi


# ---------------------------------------------------------------------------------------------
# decomposition
# ---------------------------------------------------------------------------------------------
def is_time_linear(p):
    """(omega, phi) when p = omega t + phi, else None."""
    if not p or any(m not in ((), (("t",),)) for m in p):
        return None
    w = p.get((("t",),), 0.0)
    return (w, p.get((), 0.0)) if w else None


def decompose(m):
    """The machine unit realising monomial m: a tuple naming the unit and its parts."""
    if not m:
        return ("const",)
    if len(m) == 1:
        f = m[0]
        kind = f[0]
        if kind == "var":
            return ("var", f[1])
        if kind == "t":
            return ("t",)
        if kind in ("sin", "cos"):
            return ("trig", kind, f[1])
        if kind == "fn":
            arg = thaw(f[2])
            if not (arg == {(("t",),): 1.0} or (len(arg) == 1 and list(arg.values())[0] == 1.0
                                                and len(list(arg)[0]) == 1
                                                and list(arg)[0][0][0] == "var")):
                raise ScalingError(f"{f[1]}(): the argument of a tabulated function must be t "
                                   f"or one variable (define an algebraic variable for "
                                   f"{poly_text(arg)})")
            return ("fn", f[1], f[2])
        if kind == "abs":
            raise ScalingError(f"abs({poly_text(thaw(f[1]))}) alone is not realisable: only "
                               f"x*abs(x) (a squarer in abs_square mode)")
    factors = list(m)
    for f in factors:
        if f[0] == "abs":
            inner = thaw(f[1])
            if len(inner) == 1 and list(inner.values())[0] == 1.0 and \
                    len(list(inner)[0]) == 1 and list(inner)[0][0] in factors:
                x = list(inner)[0][0]
                rest = list(factors)
                rest.remove(f)
                rest.remove(x)
                if not rest:
                    return ("abs_square", x)
                return ("product", mono(x, f), mono(*rest))
            raise ScalingError(f"abs({poly_text(inner)}) is realisable only as x*abs(x) with x "
                               f"one variable")
    for f in factors:
        if factors.count(f) >= 2:
            rest = list(factors)
            rest.remove(f)
            rest.remove(f)
            if not rest:
                return ("square", f)
            return ("product", (f, f), mono(*rest))
    return ("product", (factors[0],), mono(*factors[1:]))


class Scales:
    """Scale factors: variables (``var``), the time signal, tabulated functions' outputs."""

    def __init__(self, var, t_scale, fn_scale):
        self.var = dict(var)
        self.t = float(t_scale)
        self.fn = dict(fn_scale)

    def mono(self, m):
        """Volts per problem unit of the signal carrying monomial m."""
        d = decompose(m)
        kind = d[0]
        if kind == "const":
            return V_REF
        if kind == "var":
            return self.var[d[1]]
        if kind == "t":
            return self.t
        if kind == "trig":
            return V_REF
        if kind == "fn":
            return self.fn[d[1]]
        if kind in ("square", "abs_square"):
            return self.mono((d[1],)) ** 2 / V_REF
        return self.mono(d[1]) * self.mono(d[2]) / V_REF       # product


def mono_log_scale(m, t_scale, fn_scale):
    """log of the monomial's scale as (dict var -> coefficient, constant): linear in the logs of
    the variables' scales."""
    d = decompose(m)
    kind = d[0]
    L = math.log(V_REF)
    if kind in ("const", "trig"):
        return {}, L
    if kind == "var":
        return {d[1]: 1.0}, 0.0
    if kind == "t":
        return {}, math.log(t_scale)
    if kind == "fn":
        return {}, math.log(fn_scale[d[1]])

    def combine(a, b, k=1.0):
        out = dict(a[0])
        for n, c in b[0].items():
            out[n] = out.get(n, 0.0) + k * c
        return out, a[1] + k * b[1]

    if kind in ("square", "abs_square"):
        lin, c = mono_log_scale((d[1],), t_scale, fn_scale)
        return {n: 2 * v for n, v in lin.items()}, 2 * c - L
    lin, c = combine(mono_log_scale(d[1], t_scale, fn_scale),
                     mono_log_scale(d[2], t_scale, fn_scale))
    return lin, c - L


def needs_servo(m):
    d = decompose(m)
    if d[0] == "product":
        return True
    if d[0] == "trig":
        return is_time_linear(thaw(d[2])) is None
    if d[0] in ("square", "abs_square"):
        return needs_servo((d[1],))
    return False


def monomials(problem):
    """Every monomial the problem's right-hand sides use, with nested ones (sin arguments)."""
    out = []

    def visit(p):
        for m in p:
            if m not in out:
                out.append(m)
            for f in m:
                if f[0] in ("sin", "cos", "abs"):
                    visit(thaw(f[1]))
                elif f[0] == "fn":
                    visit(thaw(f[2]))
            d = decompose(m)
            if d[0] == "product":
                visit({d[1]: 1.0, d[2]: 1.0})

    for v in problem.variables.values():
        if isinstance(v.rhs, Quotient):
            visit(v.rhs.numerator)
            visit(v.rhs.denominator)
        else:
            visit(v.rhs)
    return out


# ---------------------------------------------------------------------------------------------
# the circuit
# ---------------------------------------------------------------------------------------------
class Signal:
    """A wire source whose voltage is ``sign * scale * value(env)``."""

    def __init__(self, source, sign, scale, value, amplifier=None):
        self.source = source
        self.sign = sign
        self.scale = scale
        self.value = value            # env -> problem value (numpy)
        self.amplifier = amplifier    # the amplifier driving it (for the expected peaks)


class Circuit:
    """Build the patch of ``problem`` at ``scales`` and time scale ``ts`` (TimeScale)."""

    def __init__(self, problem, scales, ts, machine=None, title=None, forced=()):
        self.p = problem
        self.forced = set(forced)  # (variable, monomial): on a pot even at weight 1 or 10
        self.s = scales
        self.ts = ts
        self.b = PatchBuilder(title or f"{problem.title} (scaled by analogsim scale)",
                              machine=machine or problem.machine, time_scale=ts.switch,
                              beta=ts.beta, unit=problem.time_unit)
        self.coefficients = []     # sheet rows
        self.signals = {}          # monomial -> Signal
        self.inverted = {}         # source -> Signal of its inverse
        self.var_signal = {}       # variable name -> Signal
        self.shafts = {}           # shaft source -> (SM name, cups used)
        self.sine_cosine = {}      # frozen arg -> SC name
        self.nodes = []            # (amplifier, Signal): every amplifier with its value

    # ----- signals -----
    def get(self, sig, sign):
        """A source carrying sign * scale * value."""
        if sig.sign == sign:
            return sig.source
        if sig.source in ("+REF", "-REF"):
            return "-REF" if sig.source == "+REF" else "+REF"
        inv = self.inverted.get(sig.source)
        if inv is None:
            a = self.b.add("inverter", note=f"-({sig.source})")
            self.b.wire(sig.source, f"{a}.in")
            inv = Signal(a, -sig.sign, sig.scale, sig.value, a)
            self.inverted[sig.source] = inv
            self.nodes.append((a, inv))
        return inv.source

    def mono_signal(self, m):
        if m in self.signals:
            return self.signals[m]
        sig = self._realise(m)
        self.signals[m] = sig
        return sig

    def _realise(self, m):
        d = decompose(m)
        kind = d[0]
        if kind == "const":
            return Signal("+REF", 1, V_REF, lambda env: 1.0)
        if kind == "var":
            return self.var_signal[d[1]]
        if kind == "t":
            r = self.b.add("ramp", slope=self.s.t / self.ts.beta,
                           note=f"t: {self.s.t:g} V per {self.p.time_unit}")
            return Signal(r, 1, self.s.t, lambda env: env[TIME])
        if kind == "trig":
            return self._trig(d[1], thaw(d[2]))
        if kind == "fn":
            return self._function(d[1], thaw(d[2]))
        if kind in ("square", "abs_square"):
            base = self.mono_signal((d[1],))
            q = self.b.add("squarer", function="square" if kind == "square" else "abs_square",
                           note=f"{kind.replace('_', ' ')} of {base.source}")
            self.b.wire(self.get(base, 1), f"{q}.in")
            f = (lambda env, bv=base.value: bv(env) ** 2) if kind == "square" else \
                (lambda env, bv=base.value: bv(env) * np.abs(bv(env)))
            sig = Signal(q, 1, base.scale ** 2 / V_REF, f, q)
            self.nodes.append((q, sig))
            return sig
        # product: shaft = unit, cup = the rest
        shaft = self.mono_signal(d[1])
        rest = self.mono_signal(d[2])
        src = self.get(shaft, 1)
        sm, used = self.shafts.get(src, (None, 99))
        if used >= 5:
            sm = self.b.add("servo_multiplier", note=f"shaft {src}")
            self.b.wire(src, f"{sm}.shaft")
            used = 0
        used += 1
        self.shafts[src] = (sm, used)
        self.b.wire(self.get(rest, 1), f"{sm}.in{used}")
        f = (lambda env, a=shaft.value, b_=rest.value: a(env) * b_(env))
        return Signal(f"{sm}.out{used}", 1, shaft.scale * rest.scale / V_REF, f, None)

    def _trig(self, kind, arg):
        lin = is_time_linear(arg)
        fns = self.p.functions
        value = (lambda env, k=kind, a=arg: (np.sin if k == "sin" else np.cos)(
            evaluate(a, env, fns)))
        if lin is not None:
            w, phi = lin
            sign = 1
            if w < 0:                       # sin(-|w|t + phi) = -sin(|w|t - phi)
                w, phi = -w, -phi
                sign = -1 if kind == "sin" else 1
            key = (w, phi)
            sc = self.sine_cosine.get(key)
            if sc is None:
                sc = self.b.add("sine_cosine", frequency=w / (2 * math.pi * self.ts.beta),
                                phase_deg=math.degrees(phi),
                                note=f"sin/cos({w:g} t + {phi:g}), 100 V per unit")
                self.sine_cosine[key] = sc
            return Signal(f"{sc}.{kind}", sign, V_REF, value, sc)
        direct = None
        if len(arg) == 1:
            (m, c), = arg.items()
            sig = self.mono_signal(m)
            if c == 1.0 and abs(sig.scale - ANGLE_SCALE) <= 1e-9 * ANGLE_SCALE:
                direct = Signal(self.get(sig, 1), 1, ANGLE_SCALE, sig.value)
        theta = direct or self._sum_node("summer", arg, ANGLE_SCALE, f"angle {poly_text(arg)}",
                                         lambda env, a=arg: evaluate(a, env, fns))
        sr = self.b.add("resolver", mode="forward", note=f"sin/cos({poly_text(arg)})")
        self.b.wire("+REF", f"{sr}.r")
        self.b.wire(theta.source, f"{sr}.theta")
        sig = Signal(f"{sr}.{kind}", 1, V_REF, value, sr)
        self.nodes.append((sr, sig))
        return sig

    def _function(self, name, arg):
        xs, ys = self.p.functions[name]
        m = list(arg)[0]
        base = self.mono_signal(m)
        xv = np.asarray(xs) * base.scale * base.sign
        yv = np.asarray(ys) * self.s.fn[name]
        # keep the table within the reference on the input side (ends clamped, as the DFG)
        keep_x = np.clip(xv, -V_REF, V_REF)
        keep_y = np.interp(keep_x, xv, yv)
        pts = sorted(set(zip(keep_x.tolist(), keep_y.tolist())))
        if len(pts) < 2:
            raise ScalingError(f"{name}(): the table lies beyond the reference at "
                               f"{base.scale:g} V per unit of its argument")
        fg = self.b.add("function_generator", x=[p[0] for p in pts], y=[p[1] for p in pts],
                        note=f"{name}({poly_text(arg)}), {self.s.fn[name]:g} V per unit")
        self.b.wire(base.source, f"{fg}.in")
        fns = self.p.functions
        sig = Signal(fg, 1, self.s.fn[name],
                     lambda env, a=arg, n=name: np.interp(evaluate(a, env, fns), *fns[n]), fg)
        self.nodes.append((fg, sig))
        return sig

    # ----- weighted inputs -----
    def feed(self, amp, term_sign, weight, sig, what, pot=False):
        """One input of amplifier ``amp``: ``weight * get(sig, term_sign)``; on a pot when
        ``pot`` even where a direct cord would do (a coefficient a parameter sets)."""
        src = self.get(sig, term_sign)
        coef = coefficient(weight, what)
        if pot and coef.setting is None:
            coef = Coefficient(weight, coef.gain, 1.0)
        port = self.b.free_input(amp, what)
        if coef.setting is None:
            self.b.wire(src, f"{amp}.{port}")
            pot = None
        else:
            pot = self.b.add("pot", setting=coef.setting, note=what)
            self.b.wire(src, f"{pot}.in")
            self.b.wire(pot, f"{amp}.{port}")
        self.b.set_gain(amp, port, coef.gain)
        self.coefficients.append({"term": what, "into": f"{amp}.{port}", "from": src,
                                  "weight": weight, "gain": coef.gain,
                                  "pot": pot, "setting": coef.setting,
                                  "relative_error": coef.error})

    def _sum_node(self, type_, poly, scale, what, value, amp=None):
        amp = amp or self.b.add(type_, note=what)
        sig = Signal(amp, 1, scale, value, amp)
        self._feed_poly(amp, poly, scale, 1.0, what)
        self.nodes.append((amp, sig))
        return sig

    def _feed_poly(self, amp, poly, target_scale, rate, what, owner=None):
        for m, c in sorted(poly.items(), key=lambda kv: repr(kv[0])):
            sig = self.mono_signal(m)
            w = abs(c) * target_scale * rate / sig.scale
            self.feed(amp, -1 if c > 0 else 1, w, sig,
                      f"{what}: {'-' if c < 0 else '+'}{abs(c):.6g}*{_mt(m)}",
                      pot=(owner, m) in self.forced)

    # ----- the whole patch -----
    def build(self, record=True):
        b, p = self.b, self.p
        # one amplifier per variable first (their numbers follow the equations)
        amps = {}
        for v in p.variables.values():
            if v.kind == "state":
                amps[v.name] = b.add("integrator", note=f"{v.name}: {self.s.var[v.name]:g} V "
                                                         f"per {v.unit or 'unit'}")
            else:
                amps[v.name] = b.add("highgain" if isinstance(v.rhs, Quotient) else "summer",
                                     note=f"{v.name}: {self.s.var[v.name]:g} V per "
                                          f"{v.unit or 'unit'}")
            self.var_signal[v.name] = Signal(amps[v.name], 1, self.s.var[v.name],
                                             lambda env, n=v.name: env[n], amps[v.name])
            self.nodes.append((amps[v.name], self.var_signal[v.name]))
        for v in p.variables.values():
            amp, S = amps[v.name], self.s.var[v.name]
            if v.kind == "state":
                self._feed_poly(amp, v.rhs, S, 1.0 / (self.ts.beta * self.ts.switch),
                                f"{v.name}'", owner=v.name)
                self._initial(amp, v, S)
            elif isinstance(v.rhs, Quotient):
                self._quotient(amp, v, S)
            else:
                self._feed_poly(amp, v.rhs, S, 1.0, v.name, owner=v.name)
        duration = self.ts.beta * p.t_end
        from .. import defaults
        b.run = {"duration": duration,
                 "record_interval": record_interval(duration, defaults.SCALING_RECORD_SAMPLES)}
        if record:
            self._recorders(amps)
        return b

    def _initial(self, amp, v, S):
        volts = S * v.initial
        if abs(volts) > V_REF * (1 + 1e-12):
            raise ScalingError(f"{v.name}(0) = {v.initial:g} is {volts:.4g} V at {S:g} V per "
                               f"unit, beyond the reference", component=f"variable {v.name}")
        if volts == 0:
            b_ic = self.b.components[amp]
            b_ic["ic"] = 0
            return
        setting = round(abs(volts) / V_REF, 4)
        pot = self.b.add("pot", setting=setting, note=f"{v.name}(0) = {v.initial:g}")
        self.b.wire("-REF" if volts > 0 else "+REF", f"{pot}.in")
        self.b.wire(pot, f"{amp}.ic")
        self.coefficients.append({"term": f"{v.name}(0)", "into": f"{amp}.ic",
                                  "from": "-REF" if volts > 0 else "+REF",
                                  "weight": abs(volts) / V_REF, "gain": 1, "pot": pot,
                                  "setting": setting,
                                  "relative_error": abs(setting - abs(volts) / V_REF)
                                  / (abs(volts) / V_REF)})

    def _quotient(self, amp, v, S):
        """z = num/den: a high-gain amplifier whose feedback is a servo multiplier (shaft den,
        cup z): w num + den z / 100 = 0 at the summing junction."""
        num, den = v.rhs.numerator, v.rhs.denominator
        dsig = self._poly_signal(den, f"{v.name} denominator")
        nsig = self._poly_signal(num, f"{v.name} numerator")
        sm = self.b.add("servo_multiplier", note=f"{v.name} = num/den: shaft den, cup {amp}")
        self.b.wire(self.get(dsig, 1), f"{sm}.shaft")
        self.b.wire(amp, f"{sm}.in1")
        port = self.b.free_input(amp, v.name)
        self.b.wire(f"{sm}.out1", f"{amp}.{port}")
        w = S * dsig.scale / (V_REF * nsig.scale)
        self.feed(amp, -1, w, nsig, f"{v.name}: numerator / denominator")

    def _poly_signal(self, poly, what):
        """A signal carrying a polynomial: its monomial's own signal when it is one term with
        coefficient 1 (or -1: the same volts, read with the other sign), else a summer at a series scale from the polynomial's bound."""
        if len(poly) == 1 and abs(list(poly.values())[0]) == 1.0:
            (m, c), = poly.items()
            sig = self.mono_signal(m)
            if c == 1.0:
                return sig
            # -m: the same volts read with the other sign
            return Signal(sig.source, -sig.sign, sig.scale,
                          lambda env, f=sig.value: -np.asarray(f(env)), sig.amplifier)
        fns = self.p.functions
        bound = sum(abs(c) * self.bound_mono(m) for m, c in poly.items())
        scale = nice_floor(V_REF / bound)
        return self._sum_node("summer", poly, scale, what,
                              lambda env, a=poly: evaluate(a, env, fns))

    def bound_mono(self, m):
        """Largest |value| of a monomial's signal in volts / its scale (from the scales: each
        signal at most the reference)."""
        return V_REF / self.mono_signal(m).scale

    def _recorders(self, amps):
        p = self.p
        chans = []
        for v in p.variables.values():
            if v.record:
                S = self.s.var[v.name]
                ch = {"signal": amps[v.name], "label": v.name, "scale": 1.0 / S}
                if v.unit:
                    ch["unit"] = v.unit
                chans.append(ch)
        charts = [{"title": p.title, "channels": chans[i:i + 8]} for i in range(0, len(chans), 8)]
        if charts:
            self.b.recorders["stripchart"] = charts[0] if len(charts) == 1 else charts[:2]
        self.b.recorders["printout"] = {"signals": [amps[v.name] for v in p.variables.values()],
                                        "at": ["end"]}


def _mt(m):
    from .problem import mono_text
    return mono_text(m)

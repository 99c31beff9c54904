"""Compiled execution path, part 1: a compiled Program becomes the source of one array program.

The reference path (``runner.Program``) calls every component's ``output`` in the compiled order
at every evaluation. Here the same order is written out once as Python source: each component
contributes expressions for its outputs, state derivatives and RESET values through its
``emit``/``emit_deriv``/``emit_reset`` templates (see ``analogsim/component.py``), and this module
pastes them, with limiting and the algebraic-loop solvers, into three evaluation functions
(no run loop: steps, events, lamps and records are the driver's, ``engine/driver.py``):

* ``evaluate(_t, X, P)`` -> (signals, raw limited outputs); ``evald`` adds the derivatives;
  ``reset`` gives the RESET state.

The text is generated from component templates (data), compiled once with ``compile`` and run
with ``exec`` in a private namespace: no user text is ever executed.

Two flavours: **scalar** (one case; every signal a plain float in a local variable, math module)
and **batch** (N cases; every signal a numpy array of shape (N,), states and lamps 2-D
arrays (n, N)). Settings that may differ between cases (pot settings, ICs, source amplitudes)
are parameters ``p<i>`` read from the ``P`` argument; gains, the reference and wiring are
structure, part of the text. Two cases can share one batch exactly when their texts (and their
structural arrays) are equal.

Variable names in the generated text: ``_t`` time of the evaluation, ``x<j>`` the state seen by
the evaluation, ``s<slot>`` signal after limiting, ``r<slot>`` raw (unlimited) value of a
limited output, ``p<i>`` parameters, ``b<j>``/``k<stage>_<j>``/``n<j>`` RK bookkeeping,
``pk/fi/ov/pv<k>`` lamp peak, first time, time over and previous |raw| of limited output k,
``sf/so<q>`` first time and time over of limited state q.
"""
from __future__ import annotations

import functools
import math
import re

import numpy as np

from ..errors import PatchError
from . import newton

_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$|^-?[0-9.eE+-]+$")

def lit(value):
    """A float as source text (inf and nan through namespace names)."""
    v = float(value)
    if math.isnan(v):
        return "_NAN"
    if math.isinf(v):
        return "_INF" if v > 0 else "(-_INF)"
    return repr(v)


# Functions a template may ask for: scalar (math) and batch (numpy) spellings.
_FUNCS = {
    "abs": ("abs", "_np.abs"), "sin": ("_m.sin", "_np.sin"), "cos": ("_m.cos", "_np.cos"),
    "tan": ("_m.tan", "_np.tan"), "atan2": ("_m.atan2", "_np.arctan2"),
    "hypot": ("_m.hypot", "_np.hypot"), "sqrt": ("_m.sqrt", "_np.sqrt"),
    "exp": ("_m.exp", "_np.exp"), "log": ("_m.log", "_np.log"), "tanh": ("_m.tanh", "_np.tanh"),
    "atan": ("_m.atan", "_np.arctan"), "asin": ("_m.asin", "_np.arcsin"),
    "acos": ("_m.acos", "_np.arccos"), "floor": ("_m.floor", "_np.floor"),
    "min": ("min", "_np.minimum"), "max": ("max", "_np.maximum"),
}


# -- interval analysis: which limits can never act ----------------------------------------------
_UNB = (-math.inf, math.inf)


def _iv_mul(a, b):
    c = [a[0] * b[0], a[0] * b[1], a[1] * b[0], a[1] * b[1]]  # floats: inf * 0 is nan, no error
    if any(v != v for v in c):
        return _UNB
    return (min(c), max(c))


@functools.lru_cache(maxsize=8192)
def _parse(expr):
    import ast
    try:
        return ast.parse(expr, mode="eval").body
    except SyntaxError:
        return None


def interval(expr, env):
    """Bounds of a generated expression from bounds of its names (None: unknown -> unbounded).

    Float rounding is monotone, so bounds computed with the same operations on the endpoints
    hold for the rounded values too."""
    import ast

    def ev(n):
        if isinstance(n, ast.Constant) and isinstance(n.value, (int, float)) and \
                not isinstance(n.value, bool):
            return (float(n.value), float(n.value))
        if isinstance(n, ast.Name):
            return env.get(n.id) or _UNB
        if isinstance(n, ast.UnaryOp) and isinstance(n.op, ast.USub):
            lo, hi = ev(n.operand)
            return (-hi, -lo)
        if isinstance(n, ast.BinOp):
            a, b = ev(n.left), ev(n.right)
            if a == _UNB or b == _UNB:
                return _UNB
            if isinstance(n.op, ast.Add):
                return (a[0] + b[0], a[1] + b[1])
            if isinstance(n.op, ast.Sub):
                return (a[0] - b[1], a[1] - b[0])
            if isinstance(n.op, ast.Mult):
                return _iv_mul(a, b)
            if isinstance(n.op, ast.Div) and b[0] == b[1] and b[0] != 0.0:
                return _iv_mul(a, (1.0 / b[0], 1.0 / b[0])) if abs(b[0]) in (1.0, 2.0, 4.0) \
                    else (min(a[0] / b[0], a[1] / b[0]), max(a[0] / b[0], a[1] / b[0]))
            return _UNB
        if isinstance(n, ast.IfExp):
            a, b = ev(n.body), ev(n.orelse)
            return (min(a[0], b[0]), max(a[1], b[1]))
        if isinstance(n, ast.Compare):
            return (0.0, 1.0)
        if isinstance(n, ast.Call):
            f = ast.unparse(n.func)
            if f in ("_m.sin", "_m.cos", "_np.sin", "_np.cos"):
                return (-1.0, 1.0)
            if f in ("abs", "_np.abs"):
                lo, hi = ev(n.args[0])
                m = max(abs(lo), abs(hi))
                return (0.0 if lo <= 0.0 <= hi else min(abs(lo), abs(hi)), m)
            if f == "_np.where":
                a, b = ev(n.args[1]), ev(n.args[2])
                return (min(a[0], b[0]), max(a[1], b[1]))
            if f in ("_np.minimum", "_np.maximum", "min", "max"):
                a, b = ev(n.args[0]), ev(n.args[1])
                if f in ("_np.minimum", "min"):
                    return (min(a[0], b[0]), min(a[1], b[1]))
                return (max(a[0], b[0]), max(a[1], b[1]))
            if f in ("_m.atan2", "_np.arctan2"):
                return (-math.pi, math.pi)
            return _UNB
        return _UNB

    tree = _parse(expr)
    if tree is None:
        return _UNB
    try:
        lo, hi = ev(tree)
    except (ValueError, TypeError, ZeroDivisionError, OverflowError):
        return _UNB
    if math.isnan(lo) or math.isnan(hi):
        return _UNB
    return (lo, hi)


class EmitContext:
    """What a component template sees: names of its inputs, states, parameters; helpers."""

    def __init__(self, gen, block, bi, kind):
        self._gen = gen
        self._block = block
        self._bi = bi
        self._kind = kind
        self.scalar = gen.scalar
        self.t = "_t"
        self.lines = []
        self._ntemp = 0

    @property
    def component(self):
        return self._block.comp

    def u(self, port):
        """The value on an input port: a signal name, or ``"0.0"`` (ground) when unwired."""
        comp = self._block.comp
        try:
            i = comp.index[port]
        except KeyError:
            raise PatchError(f"template asks for input {port!r}, which a {comp.type_name} has "
                             f"not", component=comp.name) from None
        slot = int(self._block.in_slots[i])
        return "0.0" if slot == 0 else f"s{slot}"

    def x(self, j):
        return f"x{self._block.x0 + j}"

    def param(self, key, value):
        return self._gen.param(self._block, key, value)

    def const(self, value):
        return lit(value)

    def array(self, values):
        return self._gen.array(self._block, values)

    def temp(self, expr):
        name = f"_e{self._bi}{self._kind}{self._ntemp}"
        self._ntemp += 1
        self.lines.append(f"{name} = {expr}")
        return name

    def _simple(self, expr):
        return expr if _NAME.match(expr) else self.temp(expr)

    def fn(self, name, *args):
        scalar_name, batch_name = _FUNCS[name]
        return f"{scalar_name if self.scalar else batch_name}({', '.join(args)})"

    def where(self, cond, a, b):
        if self.scalar:
            return f"(({a}) if ({cond}) else ({b}))"
        return f"_np.where({cond}, {a}, {b})"

    def clip(self, v, lo, hi):
        """np.clip semantics (NaN stays NaN)."""
        if self.scalar:
            v, lo, hi = self._simple(v), self._simple(lo), self._simple(hi)
            return f"({hi} if {v} > {hi} else ({lo} if {v} < {lo} else {v}))"
        return f"_np.minimum(_np.maximum({v}, {lo}), {hi})"

    def interp(self, v, xp, fp):
        """Piecewise-linear through (xp, fp), clamped ends (np.interp); xp, fp from array()."""
        if self.scalar:
            return f"_interp({v}, {xp}, {fp})"
        return f"_np.interp({v}, {xp}, {fp})"


def _defining_class(comp, name):
    for cls in type(comp).__mro__:
        if name in cls.__dict__:
            return cls
    return None


def has_template(comp, template, method):
    """True when ``comp.<template>`` describes ``comp.<method>``: the template is defined no
    higher in the class tree than the method (a subclass that overrides ``output`` without
    its own ``emit`` falls back to calling ``output``), and a method patched on the instance
    has a template patched with it."""
    from ..component import Component
    if template in comp.__dict__:
        return True
    if method in comp.__dict__:
        return False
    ct, cm = _defining_class(comp, template), _defining_class(comp, method)
    if ct is None or ct is Component:
        return False
    return cm is None or issubclass(ct, cm)


def declares_affine(comp):
    """The component's ``affine`` flag applies to its own ``output`` (and ``deriv``): declared
    no higher in the class tree than the methods it describes (a subclass that overrides
    ``output`` without declaring again is not taken as affine)."""
    if not getattr(comp, "affine", False):
        return False
    if not has_template(comp, "affine", "output"):
        return False
    return comp.nstates == 0 or has_template(comp, "affine", "deriv")


class CodeGen:
    """Source of the array program of one compiled Program (one case), scalar or batch."""

    def __init__(self, program, scalar=True, nbatch=1):
        self.prog = program
        self.scalar = scalar
        self.N = nbatch
        self.param_keys = []  # (component, key) of each p<i>
        self.param_values = []
        self.param_bounds = {}  # p<i> -> declared (lo, hi) of the setting
        self._pindex = {}
        self.arrays = {}  # name -> np.ndarray (structure)
        self.fallback = {}  # "_C<bi>" -> component
        self.loops = []  # (index, group, member slots, limits, linear)
        self.torn = {}  # loop index -> unknowns of its cut form (scalar flavour)
        self._layout()
        self._emit_all()
        self._source = None

    @property
    def source(self):
        if self._source is None:
            self._source = self._functions()
        return self._source

    # -- registries ----------------------------------------------------------------------------
    def param(self, block, key, value):
        k = (block.name, key)
        if k not in self._pindex:
            self._pindex[k] = len(self.param_keys)
            self.param_keys.append(k)
            self.param_values.append(float(value))
            spec = getattr(block.comp, "PARAMS", {}).get(key)
            lo = getattr(spec, "lo", None)
            hi = getattr(spec, "hi", None)
            self.param_bounds[f"p{self._pindex[k]}"] = (
                -math.inf if lo is None else float(lo), math.inf if hi is None else float(hi))
        return f"p{self._pindex[k]}"

    def array(self, block, values):
        name = f"_A{len(self.arrays)}"
        arr = np.array(values, dtype=float)
        self.arrays[name] = tuple(arr.tolist()) if self.scalar else arr
        return name

    def structure_key(self):
        """Text and structural arrays: equal keys run in one batch."""
        arrays = tuple((k, tuple(np.asarray(v).tolist())) for k, v in sorted(self.arrays.items()))
        fb = tuple((k, type(c).__name__) for k, c in sorted(self.fallback.items()))
        text = (tuple(self.body), tuple(self.gdefs), tuple(self.dlines), tuple(self.dexpr),
                tuple(self.rlines), tuple(self.rexpr), tuple(self.param_keys))
        return (text, arrays, fb)

    # -- layout --------------------------------------------------------------------------------
    def _layout(self):
        prog = self.prog
        self.nslot = prog.nslot
        self.nstate = prog.nstate
        self.bindex = {id(b): i for i, b in enumerate(prog.blocks)}
        self.lim = []  # (slot, limit * OVERLOAD_FRACTION, clip limit) in lamp order (driver.Lamps)
        from .. import defaults
        for b in prog.blocks:
            for slot, lim in zip(b.out_slots, b.limits):
                if np.isfinite(lim):
                    self.lim.append((int(slot), float(lim) * defaults.OVERLOAD_FRACTION))
        self.slim = []  # (state index, lo, hi) in lamp state order
        for b in prog.blocks:
            for j, (lo, hi) in enumerate(getattr(b.comp, "state_limits", ()) or ()):
                self.slim.append((b.x0 + j, float(lo), float(hi)))
        self.state_lo = [-math.inf] * self.nstate
        self.state_hi = [math.inf] * self.nstate
        for j, lo, hi in self.slim:
            self.state_lo[j], self.state_hi[j] = lo, hi
        self.limited_state = {j for j, _, _ in self.slim}
        self.mode = [False] * self.nstate
        for b in prog.stateful:
            if b.comp.mode_controlled:
                for j in range(b.x0, b.x0 + b.nx):
                    self.mode[j] = True

    # -- emission ------------------------------------------------------------------------------
    def _ctx(self, b, kind):
        return EmitContext(self, b, self.bindex[id(b)], kind)

    def _u_list(self, b):
        return "(" + "".join(("0.0" if int(s) == 0 else f"s{int(s)}") + ", "
                             for s in b.in_slots) + ")"

    def _x_list(self, b):
        return "(" + "".join(f"x{j}, " for j in range(b.x0, b.x0 + b.nx)) + ")"

    def _fallback(self, b, fname, kind):
        bi = self.bindex[id(b)]
        cname = f"_C{bi}"
        self.fallback[cname] = b.comp
        var = f"_f{bi}{kind}"
        line = f"{var} = {fname}({cname}, _t, {self._u_list(b)}, {self._x_list(b)})"
        n = len(b.out_slots) if kind == "o" else b.nx
        return [line], [f"{var}[{k}]" for k in range(n)]

    def _emit(self, b, kind):
        """(lines, expressions) of a block's outputs ("o"), derivatives ("d"), resets ("r")."""
        ctx = self._ctx(b, kind)
        method = {"o": "emit", "d": "emit_deriv", "r": "emit_reset"}[kind]
        plain = {"o": "output", "d": "deriv", "r": "reset_state"}[kind]
        exprs = getattr(b.comp, method)(ctx) if has_template(b.comp, method, plain) else None
        n = len(b.out_slots) if kind == "o" else b.nx
        if exprs is None:
            return self._fallback(b, {"o": "_fbo", "d": "_fbd", "r": "_fbr"}[kind], kind)
        exprs = list(exprs)
        if len(exprs) != n:
            raise PatchError(f"{method} gave {len(exprs)} expressions for {n} "
                             f"{'outputs' if kind == 'o' else 'states'}", component=b.name)
        return ctx.lines, exprs

    def _clip_line(self, slot, lim, single):
        r, L = f"r{slot}", lit(lim)
        if self.scalar:
            if single:  # runner._eval_block's scalar path (NaN -> -lim)
                return f"s{slot} = {r} if -{L} <= {r} <= {L} else ({L} if {r} > 0 else -{L})"
            return f"s{slot} = {L} if {r} > {L} else (-{L} if {r} < -{L} else {r})"
        if single:
            return f"s{slot} = _np.fmin(_np.fmax({r}, -{L}), {L})"
        return f"s{slot} = _np.minimum(_np.maximum({r}, -{L}), {L})"

    def _block_lines(self, b, env):
        """A plain block's statements; a limit its output provably never reaches is left out
        (``env``: bounds of the names so far, extended here)."""
        lines, exprs = self.out_exprs[id(b)]
        out = list(lines)
        for ln in lines:
            name, _, expr = ln.partition(" = ")
            env[name] = interval(expr, env)
        single = len(b.out_slots) == 1
        for slot, lim, e in zip(b.out_slots, b.limits, exprs):
            slot = int(slot)
            iv = interval(e, env)
            if np.isfinite(lim):
                out.append(f"r{slot} = {e}")
                if -lim <= iv[0] and iv[1] <= lim:
                    out.append(f"s{slot} = r{slot}")
                    env[f"s{slot}"] = iv
                else:
                    out.append(self._clip_line(slot, lim, single))
                    env[f"s{slot}"] = (max(iv[0], -lim), min(iv[1], lim))
            else:
                out.append(f"s{slot} = {e}")
                env[f"s{slot}"] = iv
        return out

    def param_bounds_all(self):
        return self.param_bounds

    def _emit_all(self):
        prog = self.prog
        self.out_exprs = {}
        for b in prog.blocks:
            self.out_exprs[id(b)] = self._emit(b, "o")
        body, gdefs = [], []
        bodyc = []  # the same, for states known to lie within their limits (a step's stages)
        env = dict(self.param_bounds_all())
        envc = dict(env)
        for j in self.limited_state:
            envc[f"x{j}"] = (self.state_lo[j], self.state_hi[j])
        for gi, g in enumerate(prog.groups):
            if not g.loop:
                b = g.blocks[0]
                body += self._block_lines(b, env)
                bodyc += self._block_lines(b, envc)
                continue
            # an algebraic loop. Its unknowns are the member outputs that members read (the
            # others follow from these): G(z) -> raw outputs, unknowns first, then the rest.
            slots, limits, linear, nvar = newton.shape(g)
            all_lim = dict(zip(slots, limits))
            unknowns, npass = slots[:nvar], len(slots) - nvar
            self.loops.append((gi, g, slots, limits, linear, nvar))
            n = len(slots)
            gl = [f"def _G{gi}(_z):", "    " + "".join(f"s{s}, " for s in unknowns) + "= _z"]
            for b in g.blocks:
                lines, exprs = self.out_exprs[id(b)]
                gl += ["    " + ln for ln in lines]
                for slot, e in zip(b.out_slots, exprs):
                    gl.append(f"    _g{int(slot)} = {e}")
            outs = [f"_g{s}" for s in slots]
            if self.scalar:
                gl.append("    return (" + "".join(o + ", " for o in outs) + ")")
            else:
                gl.append(f"    _go = _np.empty(({n}, _N))")
                gl += [f"    _go[{k}] = {o}" for k, o in enumerate(outs)]
                gl.append("    return _go")
            gdefs += gl
            gdefs += newton.solver(gi, nvar, limits, linear, npass, batch=not self.scalar)
            solver = f"_S{gi}(_t)"
            inline = []
            # cut only loops of affine members (constant coefficients): there Newton with the
            # kept exact Jacobian lands on the answer to rounding whichever unknowns it
            # iterates on; other loops keep the reference's unknowns and iterates
            torn = (self._torn_loop(gi, g, slots, all_lim, linear, nvar)
                    if self.scalar and all(declares_affine(b.comp) for b in g.blocks) else None)
            if torn is not None:
                tdefs, slots, limits, self.torn[gi], inline = torn
                gdefs += tdefs
                solver = f"_U{gi}(_t)"
            line = ("(" + "".join(f"r{s}, " for s in slots) + "), (" +
                    "".join(f"s{s}, " for s in slots) + f") = {solver}")
            if inline:
                line = inline + ["if not _ok:", "    " + line]
            else:
                line = [line]
            body += line
            bodyc += line
            for s_, lim in zip(slots, limits):
                env[f"s{s_}"] = envc[f"s{s_}"] = (-lim, lim)
        self.body, self.bodyc = body, bodyc
        self.gdefs = gdefs
        # derivatives and RESET values
        dlines, dexpr = [], ["0.0"] * self.nstate
        rlines, rexpr = [], [f"x{j}" for j in range(self.nstate)]
        for b in prog.stateful:
            lines, exprs = self._emit(b, "d")
            dlines += lines
            for j, e in enumerate(exprs):
                dexpr[b.x0 + j] = e
            if b.comp.mode_controlled or getattr(b.comp, "settles_in_reset", False):
                lines, exprs = self._emit(b, "r")
                rlines += lines
                for j, e in enumerate(exprs):
                    rexpr[b.x0 + j] = e
        self.dlines, self.dexpr = dlines, dexpr
        self.rlines, self.rexpr = rlines, rexpr
        self.lim_slots = [s for s, _ in self.lim]

    def _torn_loop(self, gi, g, slots, all_lim, linear, nread):
        """The loop cut where fewest unknowns remain (``compiler.tear``): ``_T<gi>(z)`` computes
        the members in order from the torn members' outputs z, and ``_U<gi>`` runs Newton on
        those alone. Inside ``_T`` every member is unlimited, as in the Newton of the full
        solver; when the answer puts any member beyond its limit, ``_U`` hands the evaluation to
        the full solver ``_S<gi>`` (Newton on every unknown, then the active set), so a
        saturated loop is solved exactly as before. None when cutting saves nothing.
        Returns (source lines, slots in ``_U``'s output order, their limits, unknowns)."""
        from .compiler import tear
        torn, rest = tear(g)
        member = set(slots)
        read = {int(s) for b in g.blocks for s in b.in_slots if int(s) in member}
        unknowns = [int(s) for i in torn for s in g.blocks[i].out_slots if int(s) in read]
        if len(unknowns) >= nread:
            return None
        tb, others = [], []  # the cut loop's straight-line body, from s<unknowns>
        for i in rest + torn:
            b = g.blocks[i]
            lines, exprs = self.out_exprs[id(b)]
            tb += lines
            for slot, e in zip(b.out_slots, exprs):
                slot = int(slot)
                if slot in unknowns:
                    tb.append(f"_g{slot} = {e}")
                else:
                    tb.append(f"s{slot} = {e}")
                    others.append(slot)
        order = unknowns + others
        gl = [f"def _T{gi}(_z):", "    " + "".join(f"s{s}, " for s in unknowns) + "= _z"]
        gl += ["    " + ln for ln in tb]
        gl.append("    return (" + "".join(f"_g{s}, " for s in unknowns) +
                  "".join(f"s{s}, " for s in others) + ")")
        limits = [all_lim[s] for s in order]
        n = len(unknowns)
        perm = [slots.index(s) for s in order]
        solver = newton.solver(gi, n, limits, linear, len(others), name=f"_U{gi}", G=f"_T{gi}",
                               z="zt", jac="jt", full=(f"_S{gi}", perm))
        inline = newton.inline(gi, unknowns[0], others, tb, limits) if n == 1 else []
        return gl + solver, order, limits, n, inline

    # -- text helpers --------------------------------------------------------------------------
    @staticmethod
    def _tuple(names):
        return "(" + "".join(f"{n}, " for n in names) + ")"

    def _prologue(self, name, args):
        out = [f"def {name}({args}):"]
        if self.param_keys:
            out.append("    " + "".join(f"p{i}, " for i in range(len(self.param_keys))) + "= P")
        out += ["    " + ln for ln in self.gdefs]
        return out

    def _signals(self):
        return self._tuple(["0.0"] + [f"s{i}" for i in range(1, self.nslot)])

    def _raws(self):
        return self._tuple([f"r{s}" for s in self.lim_slots])

    def _derivs(self, hold, target):
        """Lines computing the derivative of every state into ``target.format(j)``."""
        out = list(self.dlines) if not (hold and all(self.mode)) else []
        for j in range(self.nstate):
            e = "0.0" if (hold and self.mode[j]) else self.dexpr[j]
            out.append(f"{target.format(j)} = {e}")
        return out

    # -- the evaluation functions ----------------------------------------------------------
    def _functions(self):
        """``evaluate``, ``evald`` and ``reset`` (see the module notes); the scalar flavour
        unpacks the state tuple, the batch flavour the rows of the (n, N) state array."""
        ns = self.nstate
        unpack = "".join(f"x{j}, " for j in range(ns)) + "= X"
        src = []
        for name, extra in (("evaluate", None), ("evald", "d"), ("reset", "r")):
            f = self._prologue(name, "_t, X, P")
            if ns:
                f.append("    " + unpack)
            f += ["    " + ln for ln in self.body]
            ret = f"{self._signals()}, {self._raws()}"
            if extra == "d":
                f += ["    " + ln for ln in self._derivs(False, "d{}")]
                ret += ", " + self._tuple(f"d{j}" for j in range(ns))
            elif extra == "r":
                f += ["    " + ln for ln in self.rlines]
                f += [f"    n{j} = {self.rexpr[j]}" for j in range(ns)]
                ret += ", " + self._tuple(f"n{j}" for j in range(ns))
            f.append(f"    return {ret}")
            src += f
        return "\n".join(src) + "\n"

"""Compiled execution path, part 1: a compiled Program becomes the source of one array program.

The reference path (``runner.Program``) calls every component's ``output`` in the compiled order
at every evaluation. Here the same order is written out once as Python source: each component's
expression nodes (``emit``/``emit_deriv``/``emit_reset``, see ``analogsim/component.py`` and
``engine/expr.py``) are rendered, and this module pastes them, with limiting and the
algebraic-loop solvers, into three evaluation functions (no run loop: steps, events, lamps and
records are the driver's, ``engine/driver.py``):

* ``evaluate(_t, X, P)`` -> (signals, raw limited outputs); ``evald`` adds the derivatives;
  ``reset`` gives the RESET state.

The text is rendered from the nodes (data), compiled once with ``compile`` and run with
``exec`` in a private namespace: no user text is ever executed, and no generated text is read
back: which limits can never act is decided on the nodes (``expr.bounds``), the functions are
kept by name (``functions``).

Two flavours: **scalar** (one case; every signal a plain float in a local variable, math module)
and **batch** (N cases; every signal a numpy array of shape (N,), states and lamps 2-D
arrays (n, N)). Settings that may differ between cases (pot settings, ICs, source amplitudes,
input gains) are parameters ``p<i>`` read from the ``P`` argument; the reference, time scales
and wiring are structure, part of the text. Two cases can share one batch exactly when their
texts (and their structural arrays) are equal.

Variable names in the generated text: ``_t`` time of the evaluation, ``x<j>`` the state seen by
the evaluation, ``s<slot>`` signal after limiting, ``r<slot>`` raw (unlimited) value of a
limited output, ``p<i>`` parameters, ``_e<block><kind><n>`` a block's temporaries,
``b<j>``/``k<stage>_<j>``/``n<j>`` RK bookkeeping,
``pk/fi/ov/pv<k>`` lamp peak, first time, time over and previous |raw| of limited output k,
``sf/so<q>`` first time and time over of limited state q.
"""
from __future__ import annotations

import math

import numpy as np

from ..errors import PatchError
from .expr import UNBOUNDED, Renderer, bounds, lit  # noqa: F401  (lit: stepgen, vector)
from . import newton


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
    mro = type(comp).__mro__  # a mixin's template describes the methods below it
    return cm is None or mro.index(ct) <= mro.index(cm)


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
        self._pindex = {}
        self.params_used = {}  # id(block) -> indices of the parameters its outputs read
        self.helpers = {}  # id(block) -> Python helpers its output text calls
        self.arrays = {}  # name -> np.ndarray (structure)
        self.fallback = {}  # "_C<bi>" -> component
        self.loops = []  # (index, group, member slots, limits, linear)
        self.torn = {}  # loop index -> unknowns of its cut form (scalar flavour)
        self._layout()
        self._emit_all()
        self._source = None

    @property
    def functions(self):
        """name -> source text of each generated function (``evaluate``, ``evald``, ``reset``)."""
        if self._source is None:
            self._source = self._functions()
        return self._source

    @property
    def source(self):
        return "".join(self.functions.values())

    # -- registries ----------------------------------------------------------------------------
    def _names(self, b):
        """Text of a block's leaves: its input signals, states, parameters, time, arrays."""
        def name(leaf):
            op, a = leaf.op, leaf.args
            if op == "u":
                slot = int(b.in_slots[a[0]])
                return "0.0" if slot == 0 else f"s{slot}"
            if op == "x":
                return f"x{b.x0 + a[0]}"
            if op == "t":
                return "_t"
            if op == "param":
                k = (b.name, a[0])
                if k not in self._pindex:
                    self._pindex[k] = len(self.param_keys)
                    self.param_keys.append(k)
                    self.param_values.append(a[1])
                i = self._pindex[k]
                self.params_used.setdefault(id(b), set()).add(i)
                return f"p{i}"
            arr = f"_A{len(self.arrays)}"  # array
            self.arrays[arr] = a[0] if self.scalar else np.array(a[0])
            return arr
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
        if kind == "o":
            self.helpers[id(b)] = {fname}
        return [line], [f"{var}[{k}]" for k in range(n)]

    def _emit(self, b, kind):
        """(lines, expressions) of a block's outputs ("o"), derivatives ("d"), resets ("r"):
        its nodes rendered, or a call of its own method when it has no template."""
        method = {"o": "emit", "d": "emit_deriv", "r": "emit_reset"}[kind]
        plain = {"o": "output", "d": "deriv", "r": "reset_state"}[kind]
        nodes = b.comp.expressions(kind) if has_template(b.comp, method, plain) else None
        n = len(b.out_slots) if kind == "o" else b.nx
        if nodes is None:
            return self._fallback(b, {"o": "_fbo", "d": "_fbd", "r": "_fbr"}[kind], kind)
        if len(nodes) != n:
            raise PatchError(f"{method} gave {len(nodes)} expressions for {n} "
                             f"{'outputs' if kind == 'o' else 'states'}", component=b.name)
        r = Renderer(self.scalar, self._names(b), f"_e{self.bindex[id(b)]}{kind}")
        lines, exprs = r.render(nodes)
        if kind == "o":
            self.out_nodes[id(b)] = nodes
            self.helpers[id(b)] = r.helpers
        return lines, exprs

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
        (``env``: bounds of the signals and states so far, extended here)."""
        lines, exprs = self.out_exprs[id(b)]
        out = list(lines)
        nodes = self.out_nodes.get(id(b))
        if nodes is None:
            ivs = [UNBOUNDED] * len(exprs)
        else:
            def leaf(n):
                if n.op == "u":
                    return env.get(f"s{int(b.in_slots[n.args[0]])}")
                return env.get(f"x{b.x0 + n.args[0]}") if n.op == "x" else None
            ivs = bounds(nodes, leaf)
        single = len(b.out_slots) == 1
        for slot, lim, e, iv in zip(b.out_slots, b.limits, exprs, ivs):
            slot = int(slot)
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

    def _emit_all(self):
        prog = self.prog
        self.out_exprs, self.out_nodes = {}, {}
        for b in prog.blocks:
            self.out_exprs[id(b)] = self._emit(b, "o")
        body, gdefs = [], []
        bodyc = []  # the same, for states known to lie within their limits (a step's stages)
        env, envc = {"s0": (0.0, 0.0)}, {"s0": (0.0, 0.0)}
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
        """``evaluate``, ``evald`` and ``reset`` (see the module notes), name -> source; the
        scalar flavour unpacks the state tuple, the batch flavour the rows of the (n, N) state
        array."""
        ns = self.nstate
        unpack = "".join(f"x{j}, " for j in range(ns)) + "= X"
        src = {}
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
            src[name] = "\n".join(f) + "\n"
        return src

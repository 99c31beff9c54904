"""Compiled execution path, part 1: a compiled Program becomes the source of one array program.

The reference path (``runner.Program``) calls every component's ``output`` in the compiled order
at every evaluation. Here that order is written out once as Python source: each component's
expression nodes (``engine/expr.py``) rendered, with limiting and the algebraic-loop solvers,
into three evaluation functions (steps, events, lamps and records are the driver's):

* ``evaluate(_t, X, P)`` -> (signals, raw limited outputs); ``evald`` adds the derivatives;
  ``reset`` gives the RESET state.

The text, rendered from the nodes, is compiled once and run in a private namespace: no user
text is ever executed, and no generated text is read back: which limits can never act is
decided on the nodes (``expr.bounds``), the functions are kept by name (``functions``).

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

import numpy as np

from ..errors import PatchError
from .expr import UNBOUNDED, Renderer, bounds, lit, tuple_text as _tuple
from . import newton


def has_template(comp, template, method):
    """True when ``comp.<template>`` describes ``comp.<method>``: the template is defined no
    higher in the class tree than the method (a subclass that overrides ``output`` without
    its own ``emit`` falls back to calling ``output``), and a method patched on the instance
    has a template patched with it."""
    from ..component import Component
    if template in comp.__dict__ or method in comp.__dict__:
        return template in comp.__dict__
    for cls in type(comp).__mro__:  # a mixin's template describes the methods below it
        if template in cls.__dict__:
            return cls is not Component
        if method in cls.__dict__:
            return False
    return False


def declares_affine(comp):
    """The component's ``affine`` flag applies to its own ``output`` (and ``deriv``): declared
    no higher in the class tree than the methods it describes (a subclass that overrides
    ``output`` without declaring again is not taken as affine)."""
    return bool(getattr(comp, "affine", False) and has_template(comp, "affine", "output") and
                (comp.nstates == 0 or has_template(comp, "affine", "deriv")))


def _zdef(name, unknowns, body, ret):
    """``def <name>(_z)``: the unknowns ``s<slot>`` unpacked from _z, ``body``, then ``ret``."""
    return ([f"def {name}(_z):", "    " + "".join(f"s{s}, " for s in unknowns) + "= _z"] +
            ["    " + ln for ln in body + ret])


#: a block's expressions of each kind: kind -> (template, the method it describes, the helper
#: that calls the method where there is no template)
_KINDS = {"o": ("emit", "output", "_fbo"), "d": ("emit_deriv", "deriv", "_fbd"),
          "r": ("emit_reset", "reset_state", "_fbr")}


#: the clip of a limited output to its limit L: (scalar, the block's only output) -> statement
#: (the scalar one of a single output is runner._eval_block's scalar path: NaN -> -L)
_CLIPS = {(True, True): "s{s} = r{s} if -{L} <= r{s} <= {L} else ({L} if r{s} > 0 else -{L})",
          (True, False): "s{s} = {L} if r{s} > {L} else (-{L} if r{s} < -{L} else r{s})",
          (False, True): "s{s} = _np.fmin(_np.fmax(r{s}, -{L}), {L})",
          (False, False): "s{s} = _np.minimum(_np.maximum(r{s}, -{L}), {L})"}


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
        from .. import defaults
        prog = self.prog
        self.nslot, self.nstate = prog.nslot, prog.nstate
        self.bindex = {id(b): i for i, b in enumerate(prog.blocks)}
        # (slot, limit * OVERLOAD_FRACTION) of every limited output in lamp order (driver.Lamps)
        self.lim = [(int(slot), float(lim) * defaults.OVERLOAD_FRACTION) for b in prog.blocks
                    for slot, lim in zip(b.out_slots, b.limits) if np.isfinite(lim)]
        self.slim = [(b.x0 + j, float(lo), float(hi)) for b in prog.blocks  # lamp state order
                     for j, (lo, hi) in enumerate(getattr(b.comp, "state_limits", ()) or ())]
        bound = {j: (lo, hi) for j, lo, hi in self.slim}
        self.limited_state = set(bound)
        self.state_lo = [bound.get(j, UNBOUNDED)[0] for j in range(self.nstate)]
        self.state_hi = [bound.get(j, UNBOUNDED)[1] for j in range(self.nstate)]
        held = {j for b in prog.stateful if b.comp.mode_controlled
                for j in range(b.x0, b.x0 + b.nx)}
        self.mode = [j in held for j in range(self.nstate)]

    # -- emission ------------------------------------------------------------------------------
    def _emit(self, b, kind):
        """(lines, expressions) of a block's outputs ("o"), derivatives ("d"), resets ("r"):
        its nodes rendered, or a call of its own method when it has no template."""
        template, method, helper = _KINDS[kind]
        n = len(b.out_slots) if kind == "o" else b.nx
        bi = self.bindex[id(b)]
        nodes = b.comp.expressions(kind) if has_template(b.comp, template, method) else None
        if nodes is None:
            self.fallback[f"_C{bi}"] = b.comp
            if kind == "o":
                self.helpers[id(b)] = {helper}
            u = _tuple("0.0" if int(s) == 0 else f"s{int(s)}" for s in b.in_slots)
            x = _tuple(f"x{j}" for j in range(b.x0, b.x0 + b.nx))
            var = f"_f{bi}{kind}"
            return [f"{var} = {helper}(_C{bi}, _t, {u}, {x})"], [f"{var}[{k}]" for k in range(n)]
        if len(nodes) != n:
            raise PatchError(f"{template} gave {len(nodes)} expressions for {n} "
                             f"{'outputs' if kind == 'o' else 'states'}", component=b.name)
        r = Renderer(self.scalar, self._names(b), f"_e{bi}{kind}")
        lines, exprs = r.render(nodes)
        if kind == "o":
            self.out_nodes[id(b)] = nodes
            self.helpers[id(b)] = r.helpers
        return lines, exprs

    def _block_lines(self, b, env):
        """A plain block's statements; a limit its output provably never reaches is left out
        (``env``: bounds of the signals and states so far, extended here)."""
        lines, exprs = self.out_exprs[id(b)]
        out = list(lines)

        def leaf(n):
            if n.op == "u":
                return env.get(f"s{int(b.in_slots[n.args[0]])}")
            return env.get(f"x{b.x0 + n.args[0]}") if n.op == "x" else None

        nodes = self.out_nodes.get(id(b))
        ivs = [UNBOUNDED] * len(exprs) if nodes is None else bounds(nodes, leaf)
        for slot, lim, e, iv in zip(map(int, b.out_slots), b.limits, exprs, ivs):
            if not np.isfinite(lim):
                out.append(f"s{slot} = {e}")
            elif -lim <= iv[0] and iv[1] <= lim:
                out += [f"r{slot} = {e}", f"s{slot} = r{slot}"]
            else:
                clip = _CLIPS[self.scalar, len(b.out_slots) == 1].format(s=slot, L=lit(lim))
                out += [f"r{slot} = {e}", clip]
                iv = (max(iv[0], -lim), min(iv[1], lim))
            env[f"s{slot}"] = iv
        return out

    def _members(self, blocks, solved=()):
        """The statements of a loop's members: each output into ``_g<slot>``, or ``s<slot>``
        for the slots ``solved``."""
        out = []
        for b in blocks:
            lines, exprs = self.out_exprs[id(b)]
            out += lines
            out += [f"{'s' if int(s) in solved else '_g'}{int(s)} = {e}"
                    for s, e in zip(b.out_slots, exprs)]
        return out

    def _emit_all(self):
        prog = self.prog
        self.out_exprs, self.out_nodes = {}, {}
        for b in prog.blocks:
            self.out_exprs[id(b)] = self._emit(b, "o")
        # bodyc: the same, for states known to lie within their limits (a step's stages)
        self.body, self.bodyc, self.gdefs = [], [], []
        env = {"s0": (0.0, 0.0)}
        envc = dict(env, **{f"x{j}": (self.state_lo[j], self.state_hi[j])
                            for j in self.limited_state})
        for gi, g in enumerate(prog.groups):
            if not g.loop:
                self.body += self._block_lines(g.blocks[0], env)
                self.bodyc += self._block_lines(g.blocks[0], envc)
                continue
            slots, limits, lines = self._loop(gi, g)
            self.body += lines
            self.bodyc += lines
            for s, lim in zip(slots, limits):
                env[f"s{s}"] = envc[f"s{s}"] = (-lim, lim)
        # derivatives and RESET values
        self.dlines, self.dexpr = [], ["0.0"] * self.nstate
        self.rlines, self.rexpr = [], [f"x{j}" for j in range(self.nstate)]
        into = {"d": (self.dlines, self.dexpr), "r": (self.rlines, self.rexpr)}
        for b in prog.stateful:
            resets = b.comp.mode_controlled or getattr(b.comp, "settles_in_reset", False)
            for kind in "dr" if resets else "d":
                lines, exprs = self._emit(b, kind)
                into[kind][0].extend(lines)
                into[kind][1][b.xs] = exprs

    def _loop(self, gi, g):
        """An algebraic loop. Its unknowns are the member outputs that members read (the others
        follow from these): ``_G<gi>(z)`` -> raw outputs, unknowns first, then the rest, and
        ``_S<gi>`` its solver (``newton``). Returns (slots, limits, statements) of the loop in
        the evaluation."""
        slots, limits, linear, nvar = newton.shape(g)
        self.loops.append((gi, g, slots, limits, linear, nvar))
        outs = [f"_g{s}" for s in slots]
        ret = (["return " + _tuple(outs)] if self.scalar else
               [f"_go = _np.empty(({len(slots)}, _N))"] +
               [f"_go[{k}] = {o}" for k, o in enumerate(outs)] + ["return _go"])
        self.gdefs += _zdef(f"_G{gi}", slots[:nvar], self._members(g.blocks), ret)
        self.gdefs += newton.solver(gi, nvar, limits, linear, len(slots) - nvar,
                                    batch=not self.scalar)
        solver, inline = f"_S{gi}(_t)", []
        # cut only loops of affine members (constant coefficients): there Newton with the
        # kept exact Jacobian lands on the answer to rounding whichever unknowns it
        # iterates on; other loops keep the reference's unknowns and iterates
        torn = (self._torn_loop(gi, g, slots, dict(zip(slots, limits)), linear, nvar)
                if self.scalar and all(declares_affine(b.comp) for b in g.blocks) else None)
        if torn is not None:
            tdefs, slots, limits, self.torn[gi], inline = torn
            self.gdefs += tdefs
            solver = f"_U{gi}(_t)"
        line = f"{_tuple(f'r{s}' for s in slots)}, {_tuple(f's{s}' for s in slots)} = {solver}"
        return slots, limits, (inline + ["if not _ok:", "    " + line] if inline else [line])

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
        read = set(slots[:nread])  # newton.shape: the outputs members read come first
        unknowns = [int(s) for i in torn for s in g.blocks[i].out_slots if int(s) in read]
        if len(unknowns) >= nread:
            return None
        blocks = [g.blocks[i] for i in rest + torn]
        others = [int(s) for b in blocks for s in b.out_slots if int(s) not in unknowns]
        tb = self._members(blocks, set(others))  # the cut loop's straight-line body
        order = unknowns + others
        gl = _zdef(f"_T{gi}", unknowns, tb,
                   ["return " + _tuple([f"_g{s}" for s in unknowns] + [f"s{s}" for s in others])])
        limits = [all_lim[s] for s in order]
        n = len(unknowns)
        perm = [slots.index(s) for s in order]
        solver = newton.solver(gi, n, limits, linear, len(others), name=f"_U{gi}", G=f"_T{gi}",
                               z="zt", jac="jt", full=(f"_S{gi}", perm))
        inline = newton.inline(gi, unknowns[0], others, tb, limits) if n == 1 else []
        return gl + solver, order, limits, n, inline

    # -- text helpers --------------------------------------------------------------------------
    def _prologue(self, name, args):
        out = [f"def {name}({args}):"]
        if self.param_keys:
            out.append("    " + "".join(f"p{i}, " for i in range(len(self.param_keys))) + "= P")
        return out + ["    " + ln for ln in self.gdefs]

    def _signals(self):
        return _tuple(["0.0"] + [f"s{i}" for i in range(1, self.nslot)])

    def _raws(self):
        return _tuple([f"r{s}" for s, _ in self.lim])

    def _derivs(self, hold, target):
        """Lines computing the derivative of every state into ``target.format(j)``."""
        out = list(self.dlines) if not (hold and all(self.mode)) else []
        return out + [f"{target.format(j)} = {'0.0' if hold and self.mode[j] else e}"
                      for j, e in enumerate(self.dexpr)]

    # -- the evaluation functions ----------------------------------------------------------
    def _functions(self):
        """``evaluate``, ``evald`` and ``reset`` (see the module notes), name -> source; the
        scalar flavour unpacks the state tuple, the batch flavour the rows of the (n, N) state
        array."""
        ns = self.nstate
        unpack = ["".join(f"x{j}, " for j in range(ns)) + "= X"] if ns else []
        resets = self.rlines + [f"n{j} = {e}" for j, e in enumerate(self.rexpr)]
        src = {}
        for name, tail, new in (("evaluate", [], None), ("evald", self._derivs(False, "d{}"), "d"),
                                ("reset", resets, "n")):
            ret = f"{self._signals()}, {self._raws()}"
            if new:
                ret += ", " + _tuple(f"{new}{j}" for j in range(ns))
            lines = ["    " + ln for ln in unpack + self.body + tail + [f"return {ret}"]]
            src[name] = "\n".join(self._prologue(name, "_t, X, P") + lines) + "\n"
        return src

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
            # reference iterates on every member output; the others follow from these, so the
            # answer is the same): G(z) -> raw outputs, unknowns first, then the rest.
            all_slots = [int(s) for b in g.blocks for s in b.out_slots]
            all_lim = {int(s): float(v) for b in g.blocks for s, v in zip(b.out_slots, b.limits)}
            member = set(all_slots)
            read = {int(s) for b in g.blocks for s in b.in_slots if int(s) in member}
            unknowns = [s for s in all_slots if s in read]
            passive = [s for s in all_slots if s not in read]
            slots = unknowns + passive
            limits = [all_lim[s] for s in slots]
            linear = True
            for b in g.blocks:
                for port, s in zip(b.comp.inputs, b.in_slots):
                    if int(s) in member and port not in getattr(b.comp, "linear_inputs", ()):
                        linear = False
            self.loops.append((gi, g, slots, limits, linear, len(unknowns)))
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
            solver = f"_L{gi}.solve(_G{gi}, _t)"
            inline = []
            if self.scalar:
                gdefs += self._s_loop_solver(gi, len(unknowns), limits, linear, len(passive))
                solver = f"_S{gi}(_t)"
                # cut only loops of affine members (constant coefficients): there Newton with
                # the kept exact Jacobian lands on the answer to rounding whichever unknowns
                # it iterates on; other loops keep the reference's unknowns and iterates
                torn = (self._torn_loop(gi, g, slots, all_lim, linear, len(unknowns))
                        if all(declares_affine(b.comp) for b in g.blocks) else None)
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
        solver = self._s_loop_solver(gi, n, limits, linear, len(others), name=f"_U{gi}",
                                     G=f"_T{gi}", z="zt", jac="jt", full=(f"_S{gi}", perm))
        inline = self._inline_newton(gi, unknowns[0], others, tb, limits) if n == 1 else []
        return gl + solver, order, limits, n, inline

    def _inline_newton(self, gi, u, others, tb, limits):
        """A cut loop with one unknown, written into the evaluation itself: one Newton step
        with the kept slope from the last answer, checked by a second pass; ``_ok`` is False
        (and ``_U<gi>`` then does the whole solve) when there is no kept slope yet, the
        residual is not within the loop tolerance (in volts: a small step is not enough where
        a high-gain member multiplies what is left), or a member lies beyond its limit."""
        from .. import defaults
        tol = lit(defaults.LOOP_TOL)
        within = [f"-{lit(v)} <= {e} <= {lit(v)}"
                  for e, v in zip([f"_g{u}"] + [f"s{o}" for o in others], limits)
                  if math.isfinite(v)]
        o = [f"_LL = _L{gi}", "_J = _LL.jt", "_ok = False", "if _J:",
             "    _z = _LL.zt[0]", f"    s{u} = _z"]
        o += ["    " + ln for ln in tb]
        o += [f"    _d = (_g{u} - _z) / _J", "    _z = _z + _d", f"    s{u} = _z"]
        o += ["    " + ln for ln in tb]
        o += [f"    _n = _z - _g{u}",
              f"    if -{tol} <= _n <= {tol}" +
              "".join(f" and {w}" for w in within) + ":",
              "        _ok = True", f"        _LL.zt = (_g{u},)", f"        s{u} = _g{u}"]
        o += [f"        r{v} = s{v}" for v in [u] + others]
        return o

    def _s_loop_solver(self, gi, n, limits, linear, npass, name=None, G=None, z="z", jac="jac0",
                       full=None):
        """Unrolled Newton for loop gi with no unknown saturated (ScalarLoop's algorithm); an
        unknown beyond its limit hands over to ScalarLoop._outer (the active-set iterations).
        n unknowns, then npass outputs computed from them. The Jacobian is kept between calls
        and taken afresh when it stops contracting; for a loop affine in its unknowns it is
        taken with unit steps (exact), so a kept one gives the answer in one step.

        ``full=(solver, perm)``: the cut form (``_torn_loop``): any member beyond its limit
        hands the evaluation to the full solver, whose outputs are taken in the order perm."""
        from .. import defaults
        name = name or f"_S{gi}"
        G = G or f"_G{gi}"
        R = range(n)
        zt = self._tuple(f"z{i}" for i in R)
        gall = self._tuple([f"g{i}" for i in R] + [f"w{i}" for i in range(npass)])
        tol = lit(defaults.LOOP_TOL)
        o = [f"def {name}(_t):", f"    _LL = _L{gi}", f"    {zt} = _LL.{z}",
             f"    {gall} = {G}({zt})"]
        if z == "z":  # the loop's first solve starts out of RESET (ScalarLoop.solve)
            o += ["    if not _LL.started:", "        _LL.started = True"]
            o += [f"        z{i} = min(max(g{i}, {lit(-limits[i])}), {lit(limits[i])})"
                  if math.isfinite(limits[i]) else f"        z{i} = g{i}" for i in R]
            o.append(f"        {gall} = {G}({zt})")
        o += [f"    r{i} = z{i} - g{i}" for i in R]
        o.append("    _rm = max(" + ", ".join(f"abs(r{i})" for i in R) + (", 0.0)" if n == 1
                                                                         else ")"))
        # an affine loop whose coefficients may move (a multiplier's shaft): a fresh exact
        # Jacobian at every call; otherwise the kept one
        o.append("    _J = None" if linear and full is None else f"    _J = _LL.{jac}")
        o += ["    _fresh = False", f"    for _it in range({defaults.LOOP_MAX_ITER}):",
              "        if _J is None:"]
        for j in R:
            step = "max(1.0, abs(z{}))".format(j)
            if not linear:
                step += f" * {lit(defaults.LOOP_FD_STEP)}"
            o.append(f"            _h = {step}")
            args = self._tuple(f"z{i} + _h" if i == j else f"z{i}" for i in R)
            o.append(f"            {self._tuple(f'q{i}' for i in R)} = {G}({args})[:{n}]")
            for i in R:
                zi = f"(z{i} + _h)" if i == j else f"z{i}"
                o.append(f"            c{i}_{j} = ({zi} - q{i} - r{i}) / _h")
        if n == 1:
            o.append("            _J = c0_0")
        elif n == 2:
            o.append("            _J = (c0_0, c0_1, c1_0, c1_1, c0_0 * c1_1 - c0_1 * c1_0)")
        else:
            rows = ", ".join("[" + ", ".join(f"c{i}_{j}" for j in R) + "]" for i in R)
            o.append(f"            _J = _factor([{rows}])")
        o.append("            _fresh = True")
        if not linear or full is not None:
            o.append(f"            _LL.{jac} = _J")
        dz = self._tuple(f"d{i}" for i in R)
        if n == 1:
            o.append("        d0 = -r0 / _J if _J else 0.0")
        elif n == 2:
            o += ["        if _J[4]:",
                  "            d0 = (-r0 * _J[3] + _J[1] * r1) / _J[4]",
                  "            d1 = (-r1 * _J[0] + _J[2] * r0) / _J[4]",
                  "        else:",
                  "            d0, d1 = _lsq2(_J, r0, r1)"]
        else:
            o.append(f"        {dz} = _lsolve(_J, [" + ", ".join(f"-r{i}" for i in R) + "])")
        o += [f"        z{i} = z{i} + d{i}" for i in R]
        o.append(f"        {gall} = {G}({zt})")
        o += [f"        n{i} = z{i} - g{i}" for i in R]
        o.append("        _rn = max(" + ", ".join(f"abs(n{i})" for i in R) +
                 (", 0.0)" if n == 1 else ")"))
        o.append("        if max(" + ", ".join(f"abs(d{i})" for i in R) + (", 0.0" if n == 1
                                                                            else "") +
                 f") <= {tol} * (1.0 + max(" + ", ".join(f"abs(z{i})" for i in R) +
                 (", 0.0" if n == 1 else "") + f")) or _rn <= {tol}:")
        o.append("            break")
        o.append("        _c = " + " + ".join(f"n{i}" for i in R))
        o.append("        if _c - _c != 0.0 and not _finite(" +
                 self._tuple(f"n{i}" for i in R) + "):")
        o.append("            raise _LL.fail(_t, _rm)")
        o += ["        if not _fresh and _rn > 0.25 * _rm:", "            _J = None",
              "        _fresh = False"]
        o += [f"        r{i} = n{i}" for i in R]
        o += ["        _rm = _rn", "    else:", "        raise _LL.fail(_t, _rm)"]
        o += [f"    o{i} = z{i} - n{i}" for i in R]
        lim = [(i, lit(v)) for i, v in enumerate(limits[:n]) if math.isfinite(v)]
        if full is not None:
            solver, perm = full
            over = [f"abs(g{i}) > {L}" for i, L in lim] + [
                f"abs(w{i}) > {lit(v)}" for i, v in enumerate(limits[n:]) if math.isfinite(v)]
            if over:
                o.append("    if " + " or ".join(over) + ":")
                o.append(f"        _ra, _sa = {solver}(_t)")
                o.append(f"        _LL.{z} = " + self._tuple(f"_sa[{perm[i]}]" for i in R))
                o.append("        return " + self._tuple(f"_ra[{k}]" for k in perm) + ", " +
                         self._tuple(f"_sa[{k}]" for k in perm))
            lim = []  # nothing beyond a limit: every output is its own value
        if lim:
            o.append("    if " + " or ".join(f"abs(g{i}) > {L}" for i, L in lim) + ":")
            o.append(f"        return _LL._outer(_G{gi}, [" + ", ".join(f"o{i}" for i in R) +
                     f"], list({gall}), [None] * {n}, _t, 1)")
        for i in R:
            v = dict(lim).get(i)
            if v:
                o.append(f"    o{i} = {v} if o{i} > {v} else (-{v} if o{i} < -{v} else o{i})")
        outs = [f"o{i}" for i in R]
        for i in range(npass):
            v = limits[n + i]
            if math.isfinite(v):
                v = lit(v)
                o.append(f"    c{i} = {v} if w{i} > {v} else (-{v} if w{i} < -{v} else w{i})")
                outs.append(f"c{i}")
            else:
                outs.append(f"w{i}")
        o += [f"    _LL.{z} = {self._tuple(f'o{i}' for i in R)}",
              f"    return {gall}, {self._tuple(outs)}"]
        return o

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

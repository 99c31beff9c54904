"""Compiled execution path, part 3: the patch as matrices, for RK4 segments within limits.

Most of an analog patch is linear: summers, inverters, pots, the reference and the integrator
outputs are affine in the signals they read, with coefficients the settings fix
(``Component.affine``), and an integrator's rate is affine in its inputs. Here the compile step
eliminates every such amplifier, with the algebraic loops patched of them (the mass-matrix
coupling of Figure 29) solved once and for all by a matrix inverse, so that every signal of the
patch is one row of a matrix ``S`` applied to the vector

    z = [1, x (states), outputs of the nonlinear components (multipliers, squarers, sources)]

The affine rows are read off the components' expression nodes (``_affine``: a node built of
sums, differences, negations and products or quotients by settings has its constant part and
its coefficient on each input and state, computed from the parameter leaves' values). The
nonlinear components are evaluated in levels (a level reads only signals of earlier levels:
the nodes say which inputs each output reads), each level by its components' own scalar
templates on the values ``S[inputs] @ z``, written as one function (``level_text``; the
native backend writes the same levels for numba). Then the limited outputs are ``Lz @ z``, the
rates ``Dz @ z``: ``rates`` gives the driver (``engine/driver.py``) what the scalar program's
``evald`` gives, in two matrix products.

The matrices know nothing of limits, so an evaluation holds only while nothing is near one:
every amplifier lies within its reference (and lamp threshold) and every integrator strictly
within its swing. Where that fails (or a value is not finite) ``rates`` says so (None) and the
scalar program (``FastProgram``) evaluates that stage, limiting exactly as the reference does.
Within limits the two agree to rounding (matrix products sum in another order).

New settings of the same generated program (a study's cases, rep-op) refill the matrices:
``VectorPath.build(fast, like=last)`` keeps the last form's layout and its levels with their
code (structure: they depend on the generated program alone) and reads the numbers off the
nodes of every component whose settings changed; the result equals a fresh build exactly.

``VectorPath.build(fast)`` returns None (with ``why``) when a patch does not qualify: a
stateful component whose rates are not affine (a realistic servo), or an algebraic loop with a
nonlinear member (division, square roots: the scalar program solves those by Newton).
"""
from __future__ import annotations

import math

import numpy as np

from .. import defaults
from .codegen import _CLIPS, declares_affine, lit
from .expr import Evaluator, leaves, state


def _sparse_if_large(m):
    if m.size < defaults.VECTOR_SPARSE_MIN:
        return m
    from scipy import sparse
    return sparse.csr_matrix(m)


def _affine(nodes, nin, nx, fixed):
    """The affine map of ``nodes`` read off the nodes: one row per node, its constant part,
    its coefficients on the states, then on the inputs, flat; None where a node is not affine
    (a product of two signals, a function of one, time). ``fixed``: input index -> the value
    it takes (a mode-control level). Sums and scalings are taken term by term (the component's
    own operations on a unit vector, less the terms that are exactly zero); a subexpression of
    constants, parameters and fixed inputs is evaluated as the component's evaluation does."""
    memo = {}

    def lin(n):  # -> the row [constant, states, inputs] or None
        if n in memo:
            return memo[n]
        op, a = n.op, n.args
        v = np.zeros(1 + nx + nin)
        if op in ("const", "param"):
            v[0] = a[0] if op == "const" else a[1]
        elif op == "u" and a[0] not in fixed:
            v[1 + nx + a[0]] = 1.0
        elif op == "x":
            v[1 + a[0]] = 1.0
        elif op in ("add", "sub", "neg", "mul", "div"):
            p = [lin(c) for c in n.children]
            if any(w is None for w in p):
                v = None
            elif op == "neg":
                v = -p[0]
            elif op in ("add", "sub"):
                v = p[0] + p[1] if op == "add" else p[0] - p[1]
            elif not p[1][1:].any():  # times or over a constant
                v = p[0] * p[1][0] if op == "mul" else p[0] / p[1][0]
            else:  # a constant times a signal, or not affine
                v = p[0][0] * p[1] if op == "mul" and not p[0][1:].any() else None
        elif all(f.op in ("const", "param", "array") or (f.op == "u" and f.args[0] in fixed)
                 for f in leaves([n])):  # no signal in it: its value, as the component's
            v[0] = Evaluator([n])(0.0, [fixed.get(i, 0.0) for i in range(nin)], [])[0]
        else:
            v = None
        memo[n] = v
        return v

    rows = [lin(n) for n in nodes]
    return None if any(r is None for r in rows) else np.concatenate(rows)


def level_text(level_code, slices, head, read):
    """The nonlinear levels as one function ``head``: each level reads its input slots
    (``read(k, ins)``: the lines that set s<q>), runs its templates' lines and stores its
    outputs (clipped, then raw) into its slice of z (``VectorPath.levels``). The numpy matrix
    form and the native backend (``engine/native.py``) each write it with their own read."""
    params = sorted({i for _, used, _, _ in level_code for i in used})
    out = [head] + [f"    p{i} = P[{i}]" for i in params]
    for k, ((ins, _, lines, exprs), sl) in enumerate(zip(level_code, slices)):
        out += ["    " + ln for ln in read(k, ins) + lines]
        out += [f"    z[{sl.start + i}] = {e}" for i, e in enumerate(exprs)]
    return "\n".join(out + ["    return 0"]) + "\n"


class VectorPath:
    """The matrices of one compiled program (see the module notes)."""

    #: why the last ``build`` gave None
    last_why = ""

    def __init__(self):
        self.why = ""

    @classmethod
    def build(cls, fast, like=None):
        """The matrix form of ``fast``'s current settings. ``like``: the matrix form built
        before from the same generated program (``fast.gen``), whose structure (``_layout``)
        is reused: the result equals a fresh build exactly."""
        self = cls()
        if like is not None and getattr(like, "_gen", None) is fast.gen:
            vars(self).update(like._structure, _structure=like._structure)
            out = self._fill(fast)
        else:
            out = self._fill(fast) if self._layout(fast) else None
        VectorPath.last_why = self.why
        return out

    def _layout(self, fast):
        """What of the matrix form the generated program fixes: the affine blocks, the levels
        of the nonlinear ones and their code, the z layout (each level's outputs one slice),
        where each coefficient of a block adds into W, the thresholds. -> True, or False
        (``why``)."""
        prog, gen = fast.program, fast.gen
        blocks = prog.blocks
        aff = {id(b): declares_affine(b.comp) for b in blocks}
        for b in blocks:
            relay = set(getattr(b.comp, "relay_states", ()) or ()) == set(range(b.nx))
            if b.nx and not aff[id(b)] and not relay:  # a relay's position has no rate
                self.why = f"{b.name}: its rates are not affine"
                return False
        for g in prog.groups:
            if g.loop and not all(aff[id(b)] for b in g.blocks):
                self.why = f"algebraic loop with a nonlinear member ({', '.join(g.names)})"
                return False
        ns = self.ns = prog.nstate
        self.nslot = prog.nslot
        clip = {int(s): float(v) for b in blocks
                for s, v in zip(b.out_slots.tolist(), b.limits.tolist())}
        # -- levels, in the compiled order: a signal's depth is that of the deepest nonlinear
        # output its nodes read at once (-1: none), a nonlinear block's level one more than its
        # feedthrough inputs' depth. A slot read before it is computed (outside its own loop)
        # can only come from a component whose declared feedthrough leaves out a port its
        # output reads at once (so the compiler saw no loop): not taken in matrix form
        depth, levels = {0: -1}, []
        for g in prog.groups:
            own = {int(s) for b in g.blocks for s in b.out_slots}
            reads = [int(b.in_slots[i]) for b in g.blocks for i in (
                [f.args[0] for f in leaves(b.comp.expressions("o") or ()) if f.op == "u"]
                if aff[id(b)] else [b.comp.index[p] for p in b.comp.feedthrough])]
            late = [prog.slot_names[q] for q in reads if q not in depth and q not in own]
            if late:
                self.why = f"nonlinear components read each other at once ({', '.join(late)})"
                return False
            d = max((depth.get(q, -1) for q in reads), default=-1)
            if not aff[id(g.blocks[0])]:
                d += 1
                while len(levels) <= d:
                    levels.append([])
                levels[d].append(g.blocks[0])
            depth.update(dict.fromkeys(own, d))
        # -- z layout: 1, states, each level's nonlinear outputs: clipped (what others read,
        # as the scalar program clips them), then raw where they limit (for lamp and peak)
        zslot, zraw, self._slices, self.level_code, self.level_helpers = {}, {}, [], [], set()
        for members in levels:
            start = 1 + ns + len(zslot) + len(zraw)
            slots = [int(s) for b in members for s in b.out_slots]
            zslot.update((s, start + i) for i, s in enumerate(slots))
            raws = [s for s in slots if math.isfinite(clip[s])]
            zraw.update((s, start + len(slots) + i) for i, s in enumerate(raws))
            self._slices.append(slice(start, start + len(slots) + len(raws)))
            xs = sorted({b.x0 + j for b in members for j in range(b.nx)})
            lines = [f"x{j} = z[{1 + j}]" for j in xs]  # a relay's position, read by its contact
            outs, used = [], set()
            for b in members:
                bl, exprs = gen.out_exprs[id(b)]
                lines += bl
                outs += list(exprs)
                used |= gen.params_used.get(id(b), set())
                self.level_helpers |= gen.helpers.get(id(b), set())
            for s in raws:  # raw r<s>, clipped s<s> as the scalar program clips them
                lines += [f"r{s} = {outs[slots.index(s)]}",
                          _CLIPS[gen.scalar, False].format(s=s, L=lit(clip[s]))]
                outs[slots.index(s)] = f"s{s}"
            outs += [f"r{s}" for s in raws]
            ins = sorted({int(q) for b in members for q in b.in_slots if int(q)})
            self.level_code.append((ins, sorted(used), lines, outs))
        self.nz = nz = 1 + ns + len(zslot) + len(zraw)
        self.source = level_text(self.level_code, self._slices, "def _levels(_t, z, P, R):",
                                 lambda k, ins: ["".join(f"s{q}, " for q in ins) +
                                                 f"= (R[{k}] @ z).tolist()"] if ins else [])
        names = dict(fast.ns)
        exec(compile(self.source, "<analogsim vector levels>", "exec"), names)  # noqa: S102
        self._levels = names["_levels"] if levels else None
        # -- the coefficients add into W = [[B, A], [D, Dy]] (rows: affine outputs, then
        # rates; columns: z, then affine outputs): y = A y + B z, dx/dt = D z + Dy y
        ai = {int(s): k for k, s in enumerate(s for b in blocks if aff[id(b)]
                                              for s in b.out_slots)}
        na = len(ai)
        self._maps, self._gate_slots = [], []  # rates switched by a logic level (mode control)
        for b in blocks:
            if not aff[id(b)]:
                continue
            cols = np.array([0] + [1 + b.x0 + j for j in range(b.nx)] + [  # -1: grounded
                -1 if q == 0 else nz + ai[q] if q in ai else zslot[q] for q in b.in_slots.tolist()])

            def place(rows, cols=cols):  # -> (rows, columns, kept) of every coefficient
                keep = np.tile(cols >= 0, len(rows))
                return np.repeat(rows, len(cols))[keep], np.tile(cols, len(rows))[keep], keep
            self._maps.append((b, "o", {}, place([ai[int(s)] for s in b.out_slots])))
            if b.nx:
                gate, fixed = getattr(b.comp, "rate_gate", None), {}
                if gate is not None:  # read off at an operating level, gated in ``rates``
                    port, fh, fl = gate
                    gi = b.comp.index[port]
                    fixed = {gi: 1.0 if fh else -1.0}
                    self._gate_slots.append((b.xs, int(b.in_slots[gi]), fh, fl))
                self._maps.append((b, "d", fixed, place(range(na + b.x0, na + b.x0 + b.nx))))
        self._known = {}  # (block, kind) -> (settings, coefficients) last read off
        # y = A y + B z is eliminated in the compiled order, group by group (their rows)
        self._grows = [(g.loop, rows) for g in prog.groups for rows in
                       [[ai[int(s)] for b in g.blocks if aff[id(b)] for s in b.out_slots]] if rows]
        # -- limited outputs (a limiting nonlinear one: its raw entry in z; its lamp is kept
        # here, first time at any stage, time over at step points: it never hands over, since
        # nothing linear changes form) and their thresholds (lamp threshold and clip limit)
        self._ai, self._zslot, self._lim_rows = ai, zslot, [
            (s, zraw.get(s)) for s, _ in gen.lim]
        self.nlk = np.array([k for k, (s, _) in enumerate(gen.lim) if s in zraw], dtype=np.intp)
        self.nl_thr = np.array([gen.lim[k][1] for k in self.nlk])
        self.nl_mask = np.isin(np.arange(len(gen.lim)), self.nlk)
        thr = [min(t_, clip[s]) for s, t_ in gen.lim]
        # a limited state whose own output is limited alike (the output node is the state)
        # is watched through that output, strictly inside (at the limit the scalar program
        # would clamp its rate)
        covered, lim_pos = set(), {s: k for k, (s, _) in enumerate(gen.lim)}
        for b in blocks:
            for j, port in enumerate(getattr(b.comp, "state_outputs", ()) or ()):
                o = b.comp.outputs.index(port)
                xj, k = b.x0 + j, lim_pos.get(int(b.out_slots[o]))
                lo_, hi_ = gen.state_lo[xj], gen.state_hi[xj]
                if k is not None and -lo_ == hi_ and thr[k] >= hi_ and aff[id(b)] and \
                        (b.comp.expressions("o") or ())[o:o + 1] == (state(j),):
                    thr[k] = math.nextafter(hi_, 0.0)
                    covered.add(xj)
        self.thr = np.array(thr)
        self.watch_x = np.array([j for j in range(ns) if j not in covered], dtype=np.intp)
        self.x_lo = np.array(gen.state_lo)[self.watch_x]
        self.x_hi = np.array(gen.state_hi)[self.watch_x]
        lo, hi = self.x_lo, self.x_hi
        self._xbox = float(hi[0]) if len(hi) and np.all(hi == hi[0]) and np.all(lo == -hi[0]) \
            else None
        self.thr_lamp = self.thr.copy()  # handover threshold, NL outputs at their lamp's
        self.thr_lamp[self.nlk] = self.nl_thr
        # the limited outputs in units of their thresholds: one max() tells whether all are in
        self.scale = np.where(self.thr_lamp > 0, self.thr_lamp, 1.0)
        self.hold_mask = np.array([0.0 if m else 1.0 for m in gen.mode])
        self._gen = gen
        self._structure = dict(vars(self))
        return True

    def _fill(self, fast):
        """The numbers: the coefficients read off the nodes (a component whose settings are
        unchanged: as before), the affine part eliminated, the matrices."""
        ns, nz, ai, na = self.ns, self.nz, self._ai, len(self._ai)
        W, fps = np.zeros((na + ns, nz + na)), {e[0]: e for e in fast._fingerprint}
        for b, kind, fixed, (rows, cols, keep) in self._maps:
            fp = fps.get(b.name)  # None: a block of no component
            got = self._known.get((b.name, kind), (None, None))
            if got[0] is None or got[0] != fp:
                nodes = b.comp.expressions(kind)
                row = None if nodes is None else _affine(nodes, len(b.in_slots), b.nx, fixed)
                if row is None:
                    self.why = f"{b.name}: its {'output' if kind == 'o' else 'rates'} not affine"
                    return None
                got = self._known[b.name, kind] = (fp, row[keep])
            np.add.at(W, (rows, cols), got[1])  # in order, one += per coefficient
        B, A, D, Dy = W[:na, :nz], W[:na, nz:], W[na:, :nz], W[na:, nz:]
        # y = A y + B z, eliminated in the compiled order: a plain block from the rows before
        # it, an algebraic loop by one small dense solve (a big LAPACK solve of I - A would
        # cost more than the whole patch, A being nearly triangular)
        Y = np.zeros((na, nz))
        for loop, rows in self._grows:
            Ar = A[rows]
            cols = np.flatnonzero(Ar.any(axis=0))
            rhs = B[rows] + Ar[:, cols] @ Y[cols]  # the members' own rows of Y are still zero
            if loop or Ar[:, rows].any():
                try:
                    rhs = np.linalg.solve(np.eye(len(rows)) - A[np.ix_(rows, rows)], rhs)
                except np.linalg.LinAlgError:
                    rhs = np.full_like(rhs, np.nan)
            Y[rows] = rhs
        if not np.all(np.isfinite(Y)):
            self.why = "a linear algebraic loop is singular"
            return None
        S = np.zeros((self.nslot, nz))
        for s, k in ai.items():
            S[s] = Y[k]
        for s, k in self._zslot.items():
            S[s, k] = 1.0
        self.S, self.Srec, self.Dz = S, np.ascontiguousarray(S[1:]), D + Dy @ Y
        self.Lz = np.zeros((len(self._lim_rows), nz))
        for k, (s, raw) in enumerate(self._lim_rows):
            self.Lz[k] = S[s] if raw is None else np.eye(1, nz, raw)[0]
        # rates and limited outputs from one product; a large patch couples each signal to
        # few others: sparse products for large matrices (scipy's product costs some
        # microseconds more per call, so not for small ones)
        self.M = _sparse_if_large(np.vstack([self.Dz, self.Lz / self.scale[:, None]]))
        self.Srec = _sparse_if_large(self.Srec)
        self.levels = [(k, _sparse_if_large(np.ascontiguousarray(S[ins])) if ins else None, sl)
                       for k, ((ins, _, _, _), sl) in enumerate(zip(self.level_code,
                                                                     self._slices))]
        self._rows = [r for _, r, _ in self.levels]
        self._gates = [(sl, np.ascontiguousarray(S[q]), fh, fl)
                       for sl, q, fh, fl in self._gate_slots]
        self._z = np.eye(1, nz)[0]
        return self

    # -- one evaluation ------------------------------------------------------------------------
    def _eval(self, t, x, z, P):
        """Fill z at (t, x); -> M @ z: the rates, then the limited outputs."""
        z[1:1 + self.ns] = x
        if self._levels is not None:
            self._levels(t, z, P, self._rows)
        return self.M @ z

    def rates(self, t, x, P):
        """(raw limited outputs, rates) at (t, x) in matrix form, or None where the matrix
        form does not hold: a linear amplifier beyond its threshold, an integrator at its
        swing, a value not finite (the scalar program evaluates there)."""
        z = self._z
        r = self._eval(t, x, z, P)
        a = r[self.ns:]
        if len(a) and not np.abs(a).max() <= 1.0:  # the usual case in one reduction
            over = ~(np.abs(a) <= 1.0)
            if (over & ~self.nl_mask).any() or not np.all(np.isfinite(a)):
                return None
        if len(self.watch_x):
            v = x[self.watch_x]
            if self._xbox is not None:  # every watched state within +-h: one reduction
                if not np.abs(v).max() < self._xbox:
                    return None
            elif not ((v > self.x_lo) & (v < self.x_hi)).all():
                return None
        d = r[:self.ns]  # a NaN here shows in the step's new state (the driver names it)
        for sl, row, fh, fl in self._gates:
            d[sl] *= fh if row @ z > 0 else fl
        return a * self.scale, d

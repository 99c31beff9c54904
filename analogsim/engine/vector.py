"""Compiled execution path, part 3: the patch as matrices, for RK4 segments within limits.

Most of an analog patch is linear: summers, inverters, pots, the reference and the integrator
outputs are affine in the signals they read, with coefficients the settings fix
(``Component.affine``), and an integrator's rate is affine in its inputs. Here the compile step
eliminates every such amplifier, with the algebraic loops patched of them (the mass-matrix
coupling of Figure 29) solved once and for all by a matrix inverse, so that every signal of the
patch is one row of a matrix ``S`` applied to the vector

    z = [1, x (states), outputs of the nonlinear components (multipliers, squarers, sources)]

The nonlinear components are evaluated in levels (a level reads only signals of earlier
levels), each level by its components' own scalar templates on the values ``S[inputs] @ z``.
Then the limited outputs are ``Lz @ z``, the rates ``Dz @ z``: ``rates`` gives the driver
(``engine/driver.py``) what the scalar program's ``evald`` gives, in two matrix products.

The matrices know nothing of limits, so an evaluation holds only while nothing is near one:
every amplifier lies within its reference (and lamp threshold) and every integrator strictly
within its swing. Where that fails (or a value is not finite) ``rates`` says so (None) and the
scalar program (``FastProgram``) evaluates that stage, limiting exactly as the reference does.
Within limits the two agree to rounding (matrix products sum in another order).

New settings of the same generated program (a study's cases, rep-op) refill the matrices:
``VectorPath.build(fast, like=last)`` keeps the last form's layout, the probe of every component
whose settings are unchanged, and its levels with their code where the new numbers leave the
levels as they were; the result equals a fresh build exactly.

``VectorPath.build(fast)`` returns None (with ``why``) when a patch does not qualify: a
stateful component whose rates are not affine (a realistic servo), or an algebraic loop with a
nonlinear member (division, square roots: the scalar program solves those by Newton).
"""
from __future__ import annotations

import math

import numpy as np

from .. import defaults
from .codegen import declares_affine, lit

def _sparse_if_large(m):
    if m.size < defaults.VECTOR_SPARSE_MIN:
        return m
    from scipy import sparse
    return sparse.csr_matrix(m)


def _probe(fn, nin, nx, nout):
    """Coefficients of an affine map fn(u, x): (base (nout,), U (nout, nin), X (nout, nx))."""
    u0, x0 = np.zeros(nin), np.zeros(nx)
    base = np.asarray(fn(u0, x0), dtype=float).reshape(nout)
    U = np.zeros((nout, nin))
    X = np.zeros((nout, nx))
    for i in range(nin):
        u = u0.copy()
        u[i] = 1.0
        U[:, i] = np.asarray(fn(u, x0), dtype=float).reshape(nout) - base
    for j in range(nx):
        x = x0.copy()
        x[j] = 1.0
        X[:, j] = np.asarray(fn(u0, x), dtype=float).reshape(nout) - base
    return base, U, X


class VectorPath:
    """The matrices of one compiled program (see the module notes)."""

    #: why the last ``build`` gave None
    last_why = ""

    def __init__(self):
        self.why = ""

    @classmethod
    def build(cls, fast, like=None):
        """The matrix form of ``fast``'s current settings. ``like``: the matrix form built
        before from the same generated program (``fast.gen``), whose structure (layout, probe
        of every component whose settings are unchanged, levels and their code) is reused
        where the new numbers leave it as it was: the result equals a fresh build exactly."""
        self = cls()
        if like is not None and getattr(like, "_gen", None) is not fast.gen:
            like = None
        out = self._build(fast, like)
        VectorPath.last_why = self.why
        return out

    def _layout(self, fast):
        """What of the matrix form the generated program fixes: the affine blocks, the z
        layout, and where each probed coefficient of a block adds into A, B, D, Dy."""
        prog = fast.program
        blocks = prog.blocks
        aff = {id(b): declares_affine(b.comp) for b in blocks}
        for b in blocks:
            relay = set(getattr(b.comp, "relay_states", ()) or ()) == set(range(b.nx))
            if b.nx and not aff[id(b)] and not relay:  # a relay's position has no rate
                self.why = f"{b.name}: its rates are not affine"
                return None
        for g in prog.groups:
            if g.loop and not all(aff[id(b)] for b in g.blocks):
                self.why = f"algebraic loop with a nonlinear member ({', '.join(g.names)})"
                return None
        ns = prog.nstate
        # -- z layout: 1, states, nonlinear outputs --------------------------------------------
        nl_blocks = [b for b in blocks if not aff[id(b)]]
        zslot = {}
        for b in nl_blocks:
            for s in b.out_slots:
                zslot[int(s)] = 1 + ns + len(zslot)
        clip = {int(s): float(v) for b in blocks
                for s, v in zip(b.out_slots.tolist(), b.limits.tolist())}
        # a nonlinear output that limits has two entries: clipped (what others read, as the
        # scalar program clips it) and raw (for its lamp and peak)
        zraw = {}
        for s in zslot:
            if math.isfinite(clip[s]):
                zraw[s] = 1 + ns + len(zslot) + len(zraw)
        nz = 1 + ns + len(zslot) + len(zraw)
        aff_slots = [int(s) for b in blocks if aff[id(b)] for s in b.out_slots]
        ai = {s: k for k, s in enumerate(aff_slots)}
        na = len(aff_slots)
        # the four matrices as one flat buffer: A (na, na), B (na, nz), D (ns, nz), Dy (ns, na)
        shapes = ((na, na), (na, nz), (ns, nz), (ns, na))
        offs = np.cumsum([0] + [r * c for r, c in shapes])
        A_, B_, D_, Dy_ = range(4)

        def targets(b, nout, Zm, Ym, first):
            """Flat buffer index of every entry of the block's probe (base, X, U row by row;
            -1: not added, a grounded input), in the order the probe's numbers add."""
            idx = []
            for o in range(nout):
                r = first[o]
                cz = offs[Zm] + r * shapes[Zm][1]
                cy = offs[Ym] + r * shapes[Ym][1]
                idx.append(cz)
                idx += [cz + 1 + b.x0 + j for j in range(b.nx)]
                for q in b.in_slots.tolist():
                    idx.append(-1 if q == 0 else cy + ai[q] if q in ai else cz + zslot[q])
            return np.array(idx, dtype=np.intp)

        probes, gates = [], []  # rates switched on and off by a logic level (electronic mode control)
        for b in blocks:
            if not aff[id(b)]:
                continue
            comp = b.comp
            nout = len(b.out_slots)
            probes.append((b, "o", (lambda u, x, comp=comp: comp.output(0.0, u, x)), nout,
                           targets(b, nout, B_, A_, [ai[int(s)] for s in b.out_slots])))
            if b.nx:
                gate = getattr(comp, "rate_gate", None)
                if gate is None:
                    def fn(u, x, comp=comp):
                        return comp.deriv(0.0, u, x)
                else:  # probed at an operating level, gated in ``rates``
                    port, fh, fl = gate
                    gi = comp.index[port]
                    level = 1.0 if fh else -1.0

                    def fn(u, x, comp=comp, gi=gi, level=level):
                        u = np.array(u, dtype=float)
                        u[gi] = level
                        return comp.deriv(0.0, u, x)
                    gates.append((slice(b.x0, b.x0 + b.nx), int(b.in_slots[gi]), fh, fl))
                probes.append((b, "d", fn, b.nx,
                               targets(b, b.nx, D_, Dy_, list(range(b.x0, b.x0 + b.nx)))))
        # y = A y + B z is eliminated in the compiled order, group by group (their rows)
        grows = []
        for g in prog.groups:
            rows = [ai[int(s)] for b in g.blocks if aff[id(b)] for s in b.out_slots]
            if rows:
                grows.append((g.loop, rows))
        self._lay = dict(aff=aff, nl_blocks=nl_blocks, zslot=zslot, clip=clip, zraw=zraw, nz=nz,
                         ai=ai, na=na, shapes=shapes, offs=offs, probes=probes, gates=gates,
                         grows=grows)
        return self._lay

    def _build(self, fast, like=None):
        prog, gen = fast.program, fast.gen
        blocks = prog.blocks
        lay = like._lay if like is not None else self._layout(fast)
        if lay is None:
            return None
        self._lay, self._gen = lay, gen
        aff, nl_blocks, zslot, clip, zraw, nz, ai, na = (
            lay[k] for k in ("aff", "nl_blocks", "zslot", "clip", "zraw", "nz", "ai", "na"))
        ns = prog.nstate
        nslot = prog.nslot
        # -- the affine maps, probed (a component whose settings are unchanged: as before) ----
        entry = {e[0]: e for e in fast._fingerprint}
        old = like._probed if like is not None else {}
        self._probed, vals, idx = {}, [], []
        for b, kind, fn, nout, tgt in lay["probes"]:
            key = (b.name, kind)
            got, fp = old.get(key), entry.get(b.name)  # fp None: a block of no component
            if got is None or fp is None or got[0] != fp:
                base, U, X = _probe(fn, len(b.in_slots), b.nx, nout)
                got = (fp, np.hstack([base[:, None], X, U]).ravel())
            self._probed[key] = got
            vals.append(got[1])
            idx.append(tgt)
        vals, idx = np.concatenate(vals), np.concatenate(idx)
        keep = idx >= 0
        buf = np.zeros(int(lay["offs"][-1]))
        np.add.at(buf, idx[keep], vals[keep])  # in order, as one += per coefficient
        A, B, D, Dy = (buf[lay["offs"][k]:lay["offs"][k + 1]].reshape(lay["shapes"][k])
                       for k in range(4))
        gates = lay["gates"]
        # y = A y + B z, eliminated in the compiled order: a plain block from the rows before
        # it, an algebraic loop by one small dense solve (a big LAPACK solve of I - A would
        # cost more than the whole patch, A being nearly triangular)
        Y = np.zeros((na, nz))
        for loop, rows in lay["grows"]:
            Ar = A[rows]
            cols = np.flatnonzero(Ar.any(axis=0))
            rhs = B[rows] + Ar[:, cols] @ Y[cols]  # the members' own rows of Y are still zero
            if loop:
                try:
                    rhs = np.linalg.solve(np.eye(len(rows)) - A[np.ix_(rows, rows)], rhs)
                except np.linalg.LinAlgError:
                    self.why = "a linear algebraic loop is singular"
                    return None
            elif A[rows][:, rows].any():
                rhs = np.linalg.solve(np.eye(len(rows)) - A[np.ix_(rows, rows)], rhs)
            Y[rows] = rhs
        if not np.all(np.isfinite(Y)):
            self.why = "a linear algebraic loop is singular"
            return None
        S = np.zeros((nslot, nz))
        for s, k in ai.items():
            S[s] = Y[k]
        for s, k in zslot.items():
            S[s, k] = 1.0
        self.S = S
        self.Srec = np.ascontiguousarray(S[1:])
        self._gate_slots = gates
        self.Dz = D + Dy @ Y
        # -- limited outputs and their thresholds (lamp threshold and clip limit) -------------
        lim_slots = [s for s, _ in gen.lim]
        Lz = S[lim_slots].copy() if lim_slots else np.zeros((0, nz))
        for k, s in enumerate(lim_slots):
            if s in zraw:
                Lz[k] = 0.0
                Lz[k, zraw[s]] = 1.0
        self.Lz = np.ascontiguousarray(Lz)
        thr = [min(t_, clip[s]) for s, t_ in gen.lim]
        # a limited state whose own output is limited alike is watched through that output,
        # strictly inside (at the limit the scalar program would clamp its rate)
        covered = set()
        lim_pos = {s: k for k, (s, _) in enumerate(gen.lim)}
        for b in blocks:
            for j, port in enumerate(getattr(b.comp, "state_outputs", ()) or ()):
                xj = b.x0 + j
                s = int(b.out_slots[b.comp.outputs.index(port)])
                lo_, hi_ = gen.state_lo[xj], gen.state_hi[xj]
                unit = np.zeros(nz)
                unit[1 + xj] = 1.0
                if s in lim_pos and -lo_ == hi_ and np.array_equal(S[s], unit) and \
                        thr[lim_pos[s]] >= hi_:
                    thr[lim_pos[s]] = math.nextafter(hi_, 0.0)
                    covered.add(xj)
        self.thr = np.array(thr)
        self.watch_x = np.array([j for j in range(ns) if j not in covered], dtype=np.intp)
        self.x_lo = np.array(gen.state_lo)[self.watch_x]
        self.x_hi = np.array(gen.state_hi)[self.watch_x]
        # rates and limited outputs from one product
        self.M = np.ascontiguousarray(np.vstack([self.Dz, self.Lz]))
        self.hold_mask = np.array([0.0 if m else 1.0 for m in gen.mode])
        self.nz, self.ns, self.nslot = nz, ns, nslot
        # -- nonlinear levels ------------------------------------------------------------------
        dep = {}  # nonlinear block -> z indices of nonlinear outputs it reads
        for b in nl_blocks:
            idx = set()
            for port, q in zip(b.comp.inputs, b.in_slots):
                q = int(q)
                if q and port in b.comp.feedthrough:
                    idx |= {k for k in np.flatnonzero(S[q]) if k > ns}
            dep[id(b)] = idx
        self._dep = dep
        if like is not None and like._dep == dep:  # the same levels: their code as it was
            self.level_helpers, self.level_code = like.level_helpers, like.level_code
            self.source = like.source
            self._levels_raw = like._levels_raw
            self.levels = [(fn, np.ascontiguousarray(S[code[0]]) if code[0] else None, zi)
                           for (fn, zi), code in zip(like._levels_raw, like.level_code)]
        else:
            owner = {zslot[int(s)]: b for b in nl_blocks for s in b.out_slots}
            level = {}

            # the level of a nonlinear block: one more than the deepest it reads. A cycle can only
            # come from a component whose declared feedthrough leaves out a port its output reads
            # at once (so the compiler saw no loop): not taken in matrix form
            import networkx as nx
            g = nx.DiGraph()
            g.add_nodes_from(id(b) for b in nl_blocks)
            g.add_edges_from((id(owner[k]), id(b)) for b in nl_blocks for k in dep[id(b)])
            if not nx.is_directed_acyclic_graph(g):
                cyc = {u for u, _ in nx.find_cycle(g)}
                names = sorted(b.name for b in nl_blocks if id(b) in cyc)
                self.why = f"nonlinear components read each other at once ({', '.join(names)})"
                return None
            for v in nx.topological_sort(g):
                level[v] = 1 + max((level[u] for u in g.predecessors(v)), default=-1)
            nlev = 1 + max(level.values(), default=-1)
            self.levels = []
            self.level_helpers = set()  # Python helpers the levels' text calls (native: none)
            self.level_code = []  # per level: (input slots, parameters, lines, output expressions)
            src = []
            for k in range(nlev):
                members = [b for b in nl_blocks if level[id(b)] == k]
                ins = sorted({int(q) for b in members for q in b.in_slots if int(q)})
                lines, outs, used = [], [], set()
                for b in members:
                    bl, exprs = gen.out_exprs[id(b)]
                    lines += bl
                    outs += list(exprs)
                    used |= gen.params_used.get(id(b), set())
                    self.level_helpers |= gen.helpers.get(id(b), set())
                used = sorted(used)
                f = [f"def _lv{k}(_t, _v, P, X):"]
                xs = sorted({b.x0 + j for b in members for j in range(b.nx)})
                if xs:  # a relay's position, read by its contact
                    f.append("    " + "".join(f"x{j}, " for j in xs) + "= " +
                             "".join(f"X[{j}], " for j in xs))
                if used:
                    f.append("    " + "".join(f"p{i}, " for i in used) + "= " +
                             "".join(f"P[{i}], " for i in used))
                if ins:
                    f.append("    " + "".join(f"s{q}, " for q in ins) + "= _v")
                f += ["    " + ln for ln in lines]
                slots = [int(s_) for b in members for s_ in b.out_slots]
                ret, raws, rdefs = [], [], []
                for i, (s_, e) in enumerate(zip(slots, outs)):
                    if s_ in zraw:
                        L = lit(clip[s_])
                        rdefs.append(f"_r{i} = {e}")
                        f.append(f"    _r{i} = {e}")
                        ret.append(f"({L} if _r{i} > {L} else (-{L} if _r{i} < -{L} else _r{i}))")
                        raws.append(f"_r{i}")
                    else:
                        ret.append(e)
                f.append("    return (" + "".join(f"{e}, " for e in ret + raws) + ")")
                self.level_code.append((ins, used, lines + rdefs, ret + raws))
                src += f
                rows = np.ascontiguousarray(S[ins]) if ins else None
                zi = np.array([zslot[s_] for s_ in slots] + [zraw[s_] for s_ in slots if s_ in zraw],
                              dtype=np.intp)
                self.levels.append((f"_lv{k}", rows, zi))
            ns_ = dict(fast.ns)
            exec(compile("\n".join(src), "<analogsim vector levels>", "exec"), ns_)  # noqa: S102
            self.levels = [(ns_[name], rows, zi) for name, rows, zi in self.levels]
            self._levels_raw = [(fn, zi) for fn, _, zi in self.levels]
            self.source = "\n".join(src)
        # the lamps of limiting nonlinear outputs are kept here (first time at any stage, time
        # over at step points); they never hand over, since nothing linear changes form
        self.nlk = np.array([k for k, (s_, _) in enumerate(gen.lim) if s_ in zraw], dtype=np.intp)
        self.nl_thr = np.array([gen.lim[k][1] for k in self.nlk])
        self.nl_mask = np.zeros(len(gen.lim), dtype=bool)
        self.nl_mask[self.nlk] = True
        self.thr_lamp = self.thr.copy()  # handover threshold, NL outputs at their lamp's
        self.thr_lamp[self.nlk] = self.nl_thr
        self._contiguous()
        self._gates = [(sl, np.ascontiguousarray(self.S[q]), fh, fl)
                       for sl, q, fh, fl in self._gate_slots]
        # limited outputs in units of their thresholds: one max() tells whether all are inside
        self.scale = np.where(self.thr_lamp > 0, self.thr_lamp, 1.0)
        ns_ = self.ns
        self.M = np.ascontiguousarray(np.vstack([self.M[:ns_], self.M[ns_:] / self.scale[:, None]]))
        # a large patch couples each signal to few others: sparse products for large matrices
        # (scipy's product costs some microseconds more per call, so not for small ones)
        self.M, self.Srec = _sparse_if_large(self.M), _sparse_if_large(self.Srec)
        lo, hi = np.asarray(self.x_lo, float), np.asarray(self.x_hi, float)
        self._xbox = float(hi[0]) if len(hi) and np.all(hi == hi[0]) and np.all(lo == -hi[0]) \
            else None
        self._z = np.zeros(self.nz)
        self._z[0] = 1.0
        self.levels = [(fn, None if rows is None else _sparse_if_large(rows), sl)
                       for fn, rows, sl in self.levels]
        return self

    def _contiguous(self):
        """Renumber z so that each level's outputs (clipped, then raw) are one slice: a level's
        answer is then stored by slice assignment."""
        order = list(range(1 + self.ns))
        for _, _, zi in self.levels:
            order += [int(k) for k in zi]
        seen = set(order)
        order += [k for k in range(self.nz) if k not in seen]
        new = np.empty(self.nz, dtype=np.intp)
        new[np.array(order)] = np.arange(self.nz)
        inv = np.array(order)
        for name in ("S", "Srec", "Dz", "Lz", "M"):
            setattr(self, name, np.ascontiguousarray(getattr(self, name)[:, inv]))
        levels = []
        for fn, rows, zi in self.levels:
            k = new[zi]
            assert np.array_equal(k, np.arange(k[0], k[0] + len(k)))
            levels.append((fn, None if rows is None else np.ascontiguousarray(rows[:, inv]),
                           slice(int(k[0]), int(k[0]) + len(k))))
        self.levels = levels

    # -- one evaluation ------------------------------------------------------------------------
    def _eval(self, t, x, z, P):
        """Fill z at (t, x); -> M @ z: the rates, then the limited outputs."""
        z[1:1 + self.ns] = x
        for fn, rows, zi in self.levels:
            z[zi] = fn(t, (rows @ z).tolist() if rows is not None else (), P, x)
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

"""The algebraic-loop solver, written once: Newton on the loop unknowns with the active set.

An algebraic loop (a high-gain amplifier with a multiplier or squarer in its feedback, a
mass-matrix loop of summers and pots) is solved at every evaluation for the loop members'
outputs z with z = G(z):

* **unknowns**: the member outputs that members read (``shape``); the others follow from them;
* **Newton** on the unlimited loop (a limit would zero the Jacobian and stall it), the
  finite-difference Jacobian kept between calls and taken afresh when a step stops contracting
  (|residual| not below a quarter of the last); a loop entering every member through
  ``linear_inputs`` is affine: unit steps (exact), fresh at every call (a multiplier's shaft
  may move its coefficients; one exact step makes the answer history-free on every path);
  three or more unknowns: columns no member reads together share an evaluation of G
  (``Loop.jacobian``) and LAPACK solves (gesv); one or two in closed form;
* **the active set**: members beyond their limit held there, as a real amplifier saturates,
  and the rest re-solved (at most n + 2 solves);
* **the first solve** starts out of RESET: each unknown at what it asks for with the others
  at 0 V, clipped (defaults.py, loops): the branch the machine settles on;
* **the cut form** (``full=``): Newton on the torn members of an affine loop only
  (``compiler.tear``), handing over to the full solver when a member lies beyond its limit;
* **failure**: one line naming the members (``compiler.loop_error``).

``solver`` writes this as source in two flavours: **scalar** (plain floats, straight-line over
the unknowns) and **batch** (N cases, every value an array (n, N): each case with its own
active set and convergence, converged cases frozen). ``Loop`` is a loop's state between
evaluations and holds the active set, compiled once per loop shape. Every path runs this code:
the reference (``runner.Program``, through ``build``) with G calling the components'
``output``, the generated programs (``codegen``) with G generated from the templates.
"""
from __future__ import annotations

import functools
import math

import numpy as np

from .. import defaults
from ..errors import LoopError
from .compiler import loop_error
from .expr import lit, tuple_text as _tuple


def shape(group):
    """(member slots: unknowns first, their limits, linear, number of unknowns) of a loop.

    The unknowns are the member outputs that members read; ``linear``: every member reads the
    loop only through its ``linear_inputs`` (the loop is affine in its unknowns)."""
    all_slots = [int(s) for b in group.blocks for s in b.out_slots]
    all_lim = {int(s): float(v) for b in group.blocks for s, v in zip(b.out_slots, b.limits)}
    member = set(all_slots)
    read = {int(s) for b in group.blocks for s in b.in_slots if int(s) in member}
    slots = [s for s in all_slots if s in read] + [s for s in all_slots if s not in read]
    linear = all(port in getattr(b.comp, "linear_inputs", ())
                 for b in group.blocks for port, s in zip(b.comp.inputs, b.in_slots)
                 if int(s) in member)
    return slots, [all_lim[s] for s in slots], linear, len(read)


class Loop:
    """One loop's state between evaluations: the last answer ``z`` (an array (n, N) in the
    batch flavour), ``started`` (solved once), the kept Jacobians (``jac0`` with no member held,
    ``jac`` per active set, ``jt`` of the cut form and its unknowns ``zt``); ``held(t, G, o,
    g)``, the active set (compiled once per loop shape, the rare case kept out of the
    evaluation's text). n unknowns, then the passive outputs; ``limits`` of them all."""

    def __init__(self, group, n, limits, linear, N=None, cut=0):
        self.group = group
        if any(math.isfinite(v) for v in limits[:n]):
            ns = dict(SCALAR if N is None else BATCH, _L0=self, _np=np, _N=N, _NAN=math.nan)
            exec(_held(n, tuple(limits), linear, N is not None), ns)  # noqa: S102  (numbers)
            self.held = ns["held"]
        self.N = N
        self.z = (0.0,) * n if N is None else np.zeros((n, N))
        self.zt = (0.0,) * cut
        self.Lo = np.array(limits[:n], dtype=float).reshape(-1, 1)  # batch: limit columns
        self.Lp = np.array(limits[n:], dtype=float).reshape(-1, 1)
        self.started = False
        self.jac = {}
        self.jac0 = self.jt = self._rc = None

    def jacobian(self, G, z, r, f, step, own):
        """The factored Jacobian of z - G(z) of n >= 3 unknowns (f: the held targets), the
        entries the scalar text writes for n <= 2: steps max(1, |z_j|) ``step``; ``own``: z
        are the group's own unknowns (``_colours``), else one evaluation of G a column."""
        n = len(z)
        J, h = [[0.0] * n for _ in range(n)], [0.0] * n
        for c, entries in self._colours(n, own and hasattr(self.group, "blocks")):
            zp = list(z)
            for j in c:
                h[j] = max(1.0, abs(z[j])) * step
                zp[j] = z[j] + h[j]
            q = G(tuple(zp))
            if f is not None:
                q = [q[i] if f[i] is None else f[i] for i in range(n)]
            for i, j in entries:
                J[i][j] = (zp[i] - q[i] - r[i]) / h[j]
        return _factor(J, probe=False)

    def _colours(self, n, own):
        """[(unknowns perturbed together, the entries (i, j) their evaluation gives)]: a
        colour's unknowns move disjoint rows (the residuals of the members that read them,
        ``shape``'s unknowns); not ``own``: every column alone, every entry."""
        if not own:
            return [([j], [(i, j) for i in range(n)]) for j in range(n)]
        if self._rc is None:
            slots, _, _, n = shape(self.group)
            at = {s: i for i, s in enumerate(slots[:n])}
            rows = [{j} for j in range(n)]
            for b in self.group.blocks:
                outs = {at[int(o)] for o in b.out_slots if int(o) in at}
                for s in (int(s) for s in b.in_slots if int(s) in at):
                    rows[at[s]] |= outs
            colour = []  # greedy: the lowest colour of no earlier unknown sharing a row
            for j in range(n):
                colour.append(min(set(range(n)) - {colour[k] for k in range(j)
                                                   if rows[k] & rows[j]}))
            self._rc = [([j for j in range(n) if colour[j] == c],
                         [(i, j) for j in range(n) if colour[j] == c for i in sorted(rows[j])])
                        for c in sorted(set(colour))]
        return self._rc

    def clear(self):
        """Jacobians taken afresh (a rep-op cycle changed the settings)."""
        self.jac.clear()
        self.jac0 = self.jt = None

    def fail(self, t, residual, cases=None):
        """The one-line LoopError; ``cases``: the batch cases that failed (the first named)."""
        if cases is None:
            return loop_error(self.group, t, float(residual))
        k = int(np.flatnonzero(cases)[0])
        tk = float(np.broadcast_to(np.asarray(t, dtype=float), (self.N,))[k])
        err = loop_error(self.group, tk, float(residual[k]))
        return LoopError(f"{err.message} (batch case {k + 1})", component=err.component)


# -- small dense solves seen by the generated solvers ------------------------------------------
def _finite(values):
    return all(math.isfinite(v) for v in values)


def _factor(a, probe=True):
    """A small dense matrix (lists) ready for LAPACK's LU solve (numpy's gesv: getrf and
    getrs); a singular one (a zero pivot, or an entry not finite) kept whole for least
    squares. numpy's own LAPACK: scipy.linalg stays out of the start-up. ``probe=False``:
    a zero pivot is found by the solve itself (``_lsolve``), one LU fewer."""
    m = np.array(a, dtype=float)
    try:
        if probe and np.isfinite(m).all():
            np.linalg.inv(m)  # raises on a zero pivot of the LU
    except np.linalg.LinAlgError:
        return ("lstsq", m)
    return ("lu", m) if np.isfinite(m).all() else ("lstsq", m)


def _lsolve(fact, b):
    """The solution of the factored system (``_factor``) for right-hand side b (a list)."""
    if fact[0] == "lu":
        try:
            return np.linalg.solve(fact[1], np.array(b, dtype=float)).tolist()
        except np.linalg.LinAlgError:
            pass
    return np.linalg.lstsq(fact[1], np.array(b, dtype=float), rcond=None)[0].tolist()


def _bsolve(J, r):
    """-J^-1 r for every case (J (N, n, n), r (n, N)): one unknown by division (0 where J is
    0), else one stacked solve, least squares where a case's J is singular."""
    if J.shape[1] == 1:
        with np.errstate(all="ignore"):
            return np.where(J[:, 0, 0] != 0.0, -r[0] / J[:, 0, 0], 0.0)[None, :]
    try:
        return np.linalg.solve(J, -r.T[:, :, None])[:, :, 0].T
    except np.linalg.LinAlgError:
        return np.array([np.linalg.lstsq(J[c], -r[:, c], rcond=None)[0]
                         for c in range(len(J))]).T


#: the names the generated solvers call, by flavour
SCALAR = {"_finite": _finite, "_factor": _factor, "_lsolve": _lsolve}
BATCH = {"_bsolve": _bsolve}


# -- the generated solver ------------------------------------------------------------------------
def _maxabs(fmt, R):
    items = [f"abs({fmt.format(i)})" for i in R]
    return items[0] if len(items) == 1 else f"max({', '.join(items)})"


def _clip(v, L, batch=False):
    """v clipped to [-L, L] (np.clip semantics: NaN stays NaN)."""
    if batch:
        return f"_np.minimum(_np.maximum({v}, -{L}), {L})"
    return f"({L} if {v} > {L} else (-{L} if {v} < -{L} else {v}))"


def _newton(batch, n, G, gall, zt, linear, get, put, held, own=True):
    """Newton from z (with g = G(z) known) to o, the members' own outputs at the answer, and
    g there. ``held``: the unknowns that may be held at their limit (f: the value held, None
    or NaN while free); ``get``/``put``: where the kept Jacobian is read and stored ("None"
    and None: taken fresh at every call). ``linear``: unit steps (exact for an affine loop).
    Batch flavour: z, g, ... are arrays (n, N); cases not in ``_a`` are frozen, each
    converges on its own."""
    R = range(n)
    tol = lit(defaults.LOOP_TOL)
    fd = "" if linear else f" * {lit(defaults.LOOP_FD_STEP)}"
    if batch:
        def target(g):
            return f"_np.where(f != f, {g}, f)" if held else g
        o = [f"r = z - {target(f'_gv[:{n}]')}", "_rm = _np.abs(r).max(0)", f"_J = {get}",
             "_fresh = False", "o, _Y = z, _gv",
             f"for _it in range({defaults.LOOP_MAX_ITER}):", "    if _J is None:",
             f"        _J = _np.empty((_N, {n}, {n}))", f"        for _j in range({n}):",
             f"            _h = _np.maximum(1.0, _np.abs(z[_j])){fd}",
             "            _zp = z.copy()", "            _zp[_j] += _h",
             f"            _J[:, :, _j] = ((_zp - {target(f'{G}(_zp)[:{n}]')} - r) / _h).T",
             "        _fresh = True"]
        o += [f"        {put} = _J"] if put else []
        o += ["    d = _np.where(_a, _bsolve(_J, r), 0.0)", "    z = z + d", f"    _gv = {G}(z)",
              f"    nn = z - {target(f'_gv[:{n}]')}", "    _rn = _np.abs(nn).max(0)",
              f"    _cv = _a & ((_np.abs(d).max(0) <= {tol} * (1.0 + _np.abs(z).max(0))) | "
              f"(_rn <= {tol}))",
              "    if _cv.any():", "        o = _np.where(_cv, z - nn, o)",
              "        _Y = _np.where(_cv, _gv, _Y)", "        _a = _a & ~_cv",
              "        if not _a.any():", "            break",
              "    _bad = _a & ~_np.isfinite(nn).all(0)",
              "    if _bad.any():", "        raise _LL.fail(_t, _rm, _bad)",
              "    if not _fresh and (_a & (_rn > 0.25 * _rm)).any():", "        _J = None",
              "    _fresh = False", "    r = nn", "    _rm = _np.where(_a, _rn, _rm)",
              "else:", "    raise _LL.fail(_t, _rm, _a)", "_gv = _Y"]
        return o

    def target(i, g):
        return f"({g}{i} if f{i} is None else f{i})" if i in held else f"{g}{i}"

    o = [f"r{i} = z{i} - {target(i, 'g')}" for i in R]
    o += ["_rm = " + _maxabs("r{}", R), f"_J = {get}", "_fresh = False"]
    o += [f"for _it in range({defaults.LOOP_MAX_ITER}):", "    if _J is None:"]
    for j in R if n <= 2 else ():
        o.append(f"        _h = max(1.0, abs(z{j})){fd}")
        args = _tuple(f"z{i} + _h" if i == j else f"z{i}" for i in R)
        o.append(f"        {_tuple(f'q{i}' for i in R)} = {G}({args})[:{n}]")
        for i in R:
            zi = f"(z{i} + _h)" if i == j else f"z{i}"
            o.append(f"        c{i}_{j} = ({zi} - {target(i, 'q')} - r{i}) / _h")
    if n == 1:
        o.append("        _J = c0_0")
    elif n == 2:
        o.append("        _J = (c0_0, c0_1, c1_0, c1_1, c0_0 * c1_1 - c0_1 * c1_0)")
    else:  # the same entries, written once (Loop.jacobian)
        f = _tuple(f"f{i}" if i in held else "None" for i in R) if held else "None"
        o.append(f"        _J = _LL.jacobian({G}, {zt}, {_tuple(f'r{i}' for i in R)}, {f}, "
                 f"{lit(1.0 if linear else defaults.LOOP_FD_STEP)}, {own})")
    o.append("        _fresh = True")
    o += [f"        {put} = _J"] if put else []
    if n == 1:
        o.append("    d0 = -r0 / _J if _J else 0.0")
    elif n == 2:
        o += ["    if _J[4]:",
              "        d0 = (-r0 * _J[3] + _J[1] * r1) / _J[4]",
              "        d1 = (-r1 * _J[0] + _J[2] * r0) / _J[4]",
              "    else:",
              "        d0, d1 = _lsolve(('lstsq', [_J[:2], _J[2:4]]), [-r0, -r1])"]
    else:
        o.append(f"    {_tuple(f'd{i}' for i in R)} = _lsolve(_J, [" +
                 ", ".join(f"-r{i}" for i in R) + "])")
    o += [f"    z{i} = z{i} + d{i}" for i in R]
    o.append(f"    {_tuple(gall)} = {G}({zt})")
    o += [f"    n{i} = z{i} - {target(i, 'g')}" for i in R]
    o.append("    _rn = " + _maxabs("n{}", R))
    o += [f"    if {_maxabs('d{}', R)} <= {tol} * (1.0 + {_maxabs('z{}', R)}) or "
          f"_rn <= {tol}:", "        break",
          "    _c = " + " + ".join(f"n{i}" for i in R),
          f"    if _c - _c != 0.0 and not _finite({_tuple(f'n{i}' for i in R)}):",
          "        raise _LL.fail(_t, _rm)",
          "    if not _fresh and _rn > 0.25 * _rm:", "        _J = None", "    _fresh = False"]
    o += [f"    r{i} = n{i}" for i in R]
    o += ["    _rm = _rn", "else:", "    raise _LL.fail(_t, _rm)"]
    return o + [f"o{i} = z{i} - n{i}" for i in R]


def _active_set(batch, n, G, gall, zt, linear, lim):
    """The active-set iterations after the first Newton solve (o, g known): members beyond
    their limit held there and the rest re-solved until the set stays (at most n + 2 solves).
    ``lim``: (unknown, its limit's text) of the unknowns with a finite limit."""
    key = "(f != f).tobytes()" if batch else _tuple(f"f{i} is None" for i, _ in lim)
    if batch:
        o = ["_done = _np.zeros(_N, dtype=bool)", f"f = _np.full(({n}, _N), _NAN)",
             "_O, _YS = o, _gv", f"for _k in range(1, {n + 3}):",
             f"    e = _np.where(_np.abs(_gv[:{n}]) > _Lo, _np.sign(_gv[:{n}]) * _Lo, _NAN)",
             "    _same = (((e != e) == (f != f)) & ((e == f) | (f != f))).all(0)",
             "    _fin = _same & ~_done", "    _O = _np.where(_fin, o, _O)",
             "    _YS = _np.where(_fin, _gv, _YS)", "    _done = _done | _same",
             "    if _done.all():", "        break", "    f = _np.where(_done, f, e)",
             f"    o = {_clip('o', '_Lo', True)}", f"    if _k == {n + 2}:",
             "        _O = _np.where(_done, _O, o)", "        _YS = _np.where(_done, _YS, _gv)",
             "        break", "    z = o", f"    _gv = {G}(z)", "    _a = ~_done"]
    else:
        fs, es = _tuple(f"f{i}" for i, _ in lim), _tuple(f"e{i}" for i, _ in lim)
        o = [f"{fs} = {_tuple('None' for _ in lim)}", f"for _k in range(1, {n + 3}):"]
        o += [f"    e{i} = ({L} if g{i} > 0 else -{L}) if abs(g{i}) > {L} else None"
              for i, L in lim]
        o += [f"    if {es} == {fs}:", "        break", f"    {fs} = {es}"]
        o += [f"    o{i} = {_clip(f'o{i}', L)}" for i, L in lim]
        o += [f"    if _k == {n + 2}:", "        break"]
        o += [f"    z{i} = o{i}" for i in range(n)] + [f"    {_tuple(gall)} = {G}({zt})"]
    if not linear:
        o.append(f"    _key = {key}")
    o += ["    " + ln for ln in _newton(batch, n, G, gall, zt, linear,
                                       "None" if linear else "_LL.jac.get(_key)",
                                       None if linear else "_LL.jac[_key]",
                                       {i for i, _ in lim})]
    return o + (["o, _gv = _O, _YS"] if batch else [])


def solver(gi, n, limits, linear, npass, batch=False, name=None, G=None, sig="_t", z="z",
           jac="jac0", full=None):
    """Source lines of ``name(sig)`` -> (raw outputs, limited outputs) of loop gi: n unknowns
    then npass outputs computed from them, G the loop function (unknowns -> every member's
    unlimited output, unknowns first), ``_L<gi>`` its ``Loop``. ``batch``: the batch flavour
    (every value an array (n, N), the outputs too).

    ``full=(solver, perm)``: the cut form (scalar flavour): its unknowns are ``Loop.zt``, its
    Jacobian ``Loop.jt`` (kept: the loop is affine); any member beyond its limit hands the
    evaluation to the full solver, whose outputs are taken in the order perm."""
    name = name or f"_S{gi}"
    G = G or f"_G{gi}"
    R = range(n)
    zt = "z" if batch else _tuple(f"z{i}" for i in R)
    gall = [f"g{i}" for i in R] + [f"w{i}" for i in range(npass)]
    gv = "_gv" if batch else _tuple(gall)
    lim = [(i, lit(v)) for i, v in enumerate(limits[:n]) if math.isfinite(v)]
    o = [f"def {name}({sig}):", f"    _LL = _L{gi}"] + (["    _Lo = _LL.Lo"] if batch else [])
    o += [f"    {zt} = _LL.{z}", f"    {gv} = {G}({zt})"]
    if z == "z":  # the loop's first solve starts out of RESET (defaults.py, loops)
        o += ["    if not _LL.started:", "        _LL.started = True"]
        if batch:
            o.append(f"        z = {_clip(f'_gv[:{n}]', '_Lo', True)}")
        else:
            o += [f"        z{i} = {_clip(f'g{i}', dict(lim)[i])}" if i in dict(lim) else
                  f"        z{i} = g{i}" for i in R]
        o.append(f"        {gv} = {G}({zt})")
    if batch:
        o.append("    _a = _np.ones(_N, dtype=bool)")
    # an affine loop whose coefficients may move (a multiplier's shaft) takes a fresh exact
    # Jacobian at every call, the cut form (constant coefficients) and others the kept one
    fresh = linear and full is None
    o += ["    " + ln for ln in _newton(batch, n, G, gall, zt, linear,
                                       "None" if fresh else f"_LL.{jac}",
                                       None if fresh else f"_LL.{jac}", (), z == "z")]
    if full is not None:
        solver_, perm = full
        over = [f"abs(g{i}) > {L}" for i, L in lim] + [
            f"abs(w{i}) > {lit(v)}" for i, v in enumerate(limits[n:]) if math.isfinite(v)]
        if over:
            o.append("    if " + " or ".join(over) + ":")
            o.append(f"        _ra, _sa = {solver_}(_t)")
            o.append(f"        _LL.{z} = " + _tuple(f"_sa[{perm[i]}]" for i in R))
            o.append("        return " + _tuple(f"_ra[{k}]" for k in perm) + ", " +
                     _tuple(f"_sa[{k}]" for k in perm))
        lim = []  # nothing beyond a limit: every output is its own value
    if lim:  # a member beyond its limit: the active set (Loop.held)
        o.append(f"    if (_np.abs(_gv[:{n}]) > _Lo).any():" if batch else
                 "    if " + " or ".join(f"abs(g{i}) > {L}" for i, L in lim) + ":")
        o.append(f"        return _LL.held(_t, {G}, {'o' if batch else _tuple(f'o{i}' for i in R)}"
                 f", {gv})")
    return o + _tail(batch, n, limits, lim, gall, z)


def _tail(batch, n, limits, lim, gall, z):
    """Every output clipped at its limit, the answer kept, (raw, limited) returned."""
    if batch:
        o = [f"    o = {_clip('o', '_Lo', True)}", "    _LL.z = o"]
        if len(limits) == n:
            return o + ["    return _gv, o"]
        return o + [f"    return _gv, _np.vstack((o, {_clip(f'_gv[{n}:]', '_LL.Lp', True)}))"]
    o = [f"    o{i} = {_clip(f'o{i}', L)}" for i, L in lim]
    outs = [f"o{i}" for i in range(n)]
    for i, v in enumerate(limits[n:]):
        outs.append(_clip(f"w{i}", lit(v)) if math.isfinite(v) else f"w{i}")
    return o + [f"    _LL.{z} = {_tuple(f'o{i}' for i in range(n))}",
                f"    return {_tuple(gall)}, {_tuple(outs)}"]


@functools.lru_cache(maxsize=256)
def _held(n, limits, linear, batch):
    """The code of ``Loop.held(t, G, o, g)``: the active set from the first solve's answer."""
    zt = _tuple(f"z{i}" for i in range(n))
    gall = [f"g{i}" for i in range(n)] + [f"w{i}" for i in range(len(limits) - n)]
    lim = [(i, lit(v)) for i, v in enumerate(limits[:n]) if math.isfinite(v)]
    if batch:
        o = ["def held(_t, _G, o, _gv):", "    _LL = _L0", "    _Lo = _LL.Lo"]
    else:
        o = ["def held(_t, _G, _o, _g):", "    _LL = _L0",
             f"    {_tuple(f'o{i}' for i in range(n))} = _o", f"    {_tuple(gall)} = _g"]
    o += ["    " + ln for ln in _active_set(batch, n, "_G", gall, zt, linear, lim)]
    return _code("\n".join(o + _tail(batch, n, limits, lim, gall, "z")))


def build(group, n, limits, linear, npass, N=None):
    """(``fn(t, G)`` -> (raw outputs, limited outputs), its ``Loop``): the solver of one loop
    compiled on its own, scalar flavour (N None) or batch flavour for N cases; G as in
    ``solver`` (the reference path's G calls the members' ``output``)."""
    loop = Loop(group, n, limits, linear, N)
    ns = dict(SCALAR if N is None else BATCH, _L0=loop, _np=np, _N=N, _NAN=math.nan)
    src = "\n".join(solver(0, n, limits, linear, npass, batch=N is not None, sig="_t, _G0"))
    exec(_code(src), ns)  # noqa: S102  (text written here, from numbers)
    return ns["_S0"], loop


@functools.lru_cache(maxsize=256)
def _code(text):
    return compile(text + "\n", "<analogsim loop solver>", "exec")


def inline(gi, u, others, tb, limits):
    """A cut loop with one unknown u, written into the evaluation itself (``tb``: the cut
    loop's body from s<u>): one Newton step with the kept slope from the last answer, checked
    by a second pass; ``_ok`` is False (and ``_U<gi>`` then does the whole solve) when there is
    no kept slope yet, the residual is not within the loop tolerance (in volts: a small step is
    not enough where a high-gain member multiplies what is left), or a member lies beyond its
    limit."""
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
          f"    if -{tol} <= _n <= {tol}" + "".join(f" and {w}" for w in within) + ":",
          "        _ok = True", f"        _LL.zt = (_g{u},)", f"        s{u} = _g{u}"]
    o += [f"        r{v} = s{v}" for v in [u] + others]
    return o

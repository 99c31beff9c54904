"""The algebraic-loop solver, written once: Newton on the loop unknowns with the active set.

An algebraic loop (a high-gain amplifier with a multiplier or squarer in its feedback, a
mass-matrix loop of summers and pots) is solved at every evaluation for the loop members'
outputs z with z = G(z):

* **unknowns**: the member outputs that members read (``shape``); the others follow from them;
* **Newton** on the unlimited loop (a limit would zero the Jacobian and stall it), the
  finite-difference Jacobian kept between calls and taken afresh when a step stops contracting
  (|residual| not below a quarter of the last); a loop that enters every member through
  ``linear_inputs`` is affine in its unknowns: its Jacobian is taken with unit steps (exact)
  and fresh at every call (a multiplier's shaft may move its coefficients);
* **the active set**: members whose answer lies beyond their limit are held at the limit, as
  a real amplifier saturates, and the rest re-solved (at most n + 2 solves);
* **the first solve** starts out of RESET: each unknown at what it asks for with the others
  at 0 V, clipped (defaults.py, loops): the branch the machine settles on;
* **the cut form** (``full=``): Newton on the torn members of an affine loop only
  (``compiler.tear``), handing over to the full solver when a member lies beyond its limit;
* **failure**: one line naming the members (``compiler.loop_error``).

``solver`` writes this as straight-line source (no interpreter loop over the unknowns) in two
flavours from the one description: **scalar** (one case, plain floats; the reference path and
the generated scalar program) and **batch** (N cases, every value a row of shape (N,): each case
with its own active set and convergence, converged cases frozen). ``Loop`` is a loop's state
between evaluations (last answer, kept Jacobians). Every path calls the function ``solver``
wrote: the reference (``runner.Program``) with G calling the components' ``output``, the
generated programs (``codegen``) with G generated from the templates.
"""
from __future__ import annotations

import functools
import math

import numpy as np

from .. import defaults
from ..errors import LoopError
from .compiler import loop_error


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
    """One loop's state between evaluations: the last answer ``z`` (rows of N in the batch
    flavour), ``started`` (solved once), the kept Jacobians (``jac0`` with no member held,
    ``jac`` per active set, ``jt`` of the cut form and its unknowns ``zt``); ``held(t, G, o,
    g)``, the active set (compiled once per loop shape, the rare case kept out of the
    evaluation's text). n unknowns, then the passive outputs; ``limits`` of them all."""

    def __init__(self, group, n, limits, linear, N=None, cut=0):
        self.group = group
        if any(math.isfinite(v) for v in limits[:n]):
            ns = dict(SCALAR if N is None else BATCH, _L0=self, _np=np, _N=N, _NAN=math.nan)
            exec(_held(n, tuple(limits), linear, N is not None), ns)  # noqa: S102  (numbers)
            self.held = ns["held"]
        zero = 0.0 if N is None else np.zeros(N)
        self.N = N
        self.z = (zero,) * n
        self.zt = (zero,) * cut
        self.started = False
        self.jac = {}
        self.jac0 = self.jt = None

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


def _lu(a):
    """LU with partial pivoting of a small dense matrix (lists); None if singular."""
    n = len(a)
    a = [row[:] for row in a]
    piv = list(range(n))
    for k in range(n):
        p = max(range(k, n), key=lambda i: abs(a[i][k]))
        if a[p][k] == 0.0 or a[p][k] != a[p][k]:
            return None
        if p != k:
            a[k], a[p] = a[p], a[k]
            piv[k], piv[p] = piv[p], piv[k]
        akk = a[k][k]
        for i in range(k + 1, n):
            f = a[i][k] / akk
            if f:
                a[i][k] = f
                ri, rk = a[i], a[k]
                for j in range(k + 1, n):
                    ri[j] -= f * rk[j]
            else:
                a[i][k] = 0.0
    return a, piv


def _factor(a):
    return _lu(a) or ("lstsq", np.array(a))


def _lsolve(fact, b):
    """The solution of the factored system (``_factor``) for right-hand side b."""
    if fact[0] == "lstsq":
        return np.linalg.lstsq(fact[1], np.array(b), rcond=None)[0].tolist()
    a, piv = fact
    n = len(a)
    y = [b[p] for p in piv]
    for i in range(n):
        ai = a[i]
        s = y[i]
        for j in range(i):
            s -= ai[j] * y[j]
        y[i] = s
    for i in range(n - 1, -1, -1):
        ai = a[i]
        s = y[i]
        for j in range(i + 1, n):
            s -= ai[j] * y[j]
        y[i] = s / ai[i]
    return y


def _lsq2(J, r0, r1):
    a = np.array([[J[0], J[1]], [J[2], J[3]]])
    return np.linalg.lstsq(a, -np.array([r0, r1]), rcond=None)[0].tolist()


def _bdiv(r, j):
    """-r / j for each case, 0 where j is 0 (batch flavour, one unknown)."""
    with np.errstate(all="ignore"):
        return np.where(j != 0.0, -r / j, 0.0)


def _bfactor(rows):
    """The Jacobians of every case, (N, n, n), from rows of entries of shape (N,)."""
    return np.moveaxis(np.array(rows, dtype=float), 2, 0)


def _bsolve(J, r):
    """Rows of -J^-1 r for every case (least squares where a case's J is singular)."""
    b = -np.array(r, dtype=float).T
    try:
        return list(np.linalg.solve(J, b[:, :, None])[:, :, 0].T)
    except np.linalg.LinAlgError:
        return list(np.array([np.linalg.lstsq(J[c], b[c], rcond=None)[0]
                              for c in range(len(b))]).T)


#: the names the generated solvers call, by flavour
SCALAR = {"_finite": _finite, "_factor": _factor, "_lsolve": _lsolve, "_lsq2": _lsq2}
BATCH = {"_bdiv": _bdiv, "_bfactor": _bfactor, "_bsolve": _bsolve}


# -- the generated solver ------------------------------------------------------------------------
def _tuple(names):
    return "(" + "".join(f"{n}, " for n in names) + ")"


class _Flavour:
    """How the solver's arithmetic is spelled: plain floats, or rows of N (numpy)."""

    def __init__(self, batch):
        self.batch = batch
        self.abs = "_np.abs({})" if batch else "abs({})"

    def max(self, items):
        items = list(items)
        if not self.batch:
            return items[0] if len(items) == 1 else f"max({', '.join(items)})"
        out = items[0]
        for v in items[1:]:
            out = f"_np.maximum({out}, {v})"
        return out

    def maxabs(self, fmt, R):
        return self.max(self.abs.format(fmt.format(i)) for i in R)

    def clip(self, v, L):
        if self.batch:
            return f"_np.minimum(_np.maximum({v}, -{L}), {L})"
        return f"({L} if {v} > {L} else (-{L} if {v} < -{L} else {v}))"


def _newton(F, n, G, gall, zt, linear, get, put, held):
    """Newton from z (with g = G(z) known) to o, the members' own outputs at the answer, and
    g there. ``held``: {unknown: its fixed value's name} (held at the limit while the name is
    not None / not NaN); ``get``/``put``: where the kept Jacobian is read and stored ("None"
    and None: taken fresh at every call). ``linear``: unit steps (exact for an affine loop).
    Batch flavour: cases not in ``_a`` are frozen, each converges on its own."""
    from .codegen import lit
    R = range(n)
    tol = lit(defaults.LOOP_TOL)

    def target(i, g):
        f = held.get(i)
        if f is None:
            return f"{g}{i}"
        if F.batch:
            return f"_np.where({f} != {f}, {g}{i}, {f})"
        return f"({g}{i} if {f} is None else {f})"

    o = [f"r{i} = z{i} - {target(i, 'g')}" for i in R]
    o += ["_rm = " + F.maxabs("r{}", R), f"_J = {get}", "_fresh = False"]
    if F.batch:
        o += [f"o{i} = z{i}" for i in R] + [f"y{k} = {v}" for k, v in enumerate(gall)]
    o += [f"for _it in range({defaults.LOOP_MAX_ITER}):", "    if _J is None:"]
    for j in R:
        step = (f"_np.maximum(1.0, _np.abs(z{j}))" if F.batch else f"max(1.0, abs(z{j}))")
        if not linear:
            step += f" * {lit(defaults.LOOP_FD_STEP)}"
        o.append(f"        _h = {step}")
        args = _tuple(f"z{i} + _h" if i == j else f"z{i}" for i in R)
        o.append(f"        {_tuple(f'q{i}' for i in R)} = {G}({args})[:{n}]")
        for i in R:
            zi = f"(z{i} + _h)" if i == j else f"z{i}"
            o.append(f"        c{i}_{j} = ({zi} - {target(i, 'q')} - r{i}) / _h")
    rows = ", ".join("(" + ", ".join(f"c{i}_{j}" for j in R) + ")" for i in R)
    if n == 1:
        o.append("        _J = c0_0")
    elif F.batch:
        o.append(f"        _J = _bfactor(({rows}))")
    elif n == 2:
        o.append("        _J = (c0_0, c0_1, c1_0, c1_1, c0_0 * c1_1 - c0_1 * c1_0)")
    else:
        o.append(f"        _J = _factor([{rows.replace('(', '[').replace(')', ']')}])")
    o.append("        _fresh = True")
    if put:
        o.append(f"        {put} = _J")
    dz = _tuple(f"d{i}" for i in R)
    if F.batch:
        o.append("    d0 = _bdiv(r0, _J)" if n == 1 else
                 f"    {dz} = _bsolve(_J, {_tuple(f'r{i}' for i in R)})")
        o += [f"    d{i} = _np.where(_a, d{i}, 0.0)" for i in R]
    elif n == 1:
        o.append("    d0 = -r0 / _J if _J else 0.0")
    elif n == 2:
        o += ["    if _J[4]:",
              "        d0 = (-r0 * _J[3] + _J[1] * r1) / _J[4]",
              "        d1 = (-r1 * _J[0] + _J[2] * r0) / _J[4]",
              "    else:",
              "        d0, d1 = _lsq2(_J, r0, r1)"]
    else:
        o.append(f"    {dz} = _lsolve(_J, [" + ", ".join(f"-r{i}" for i in R) + "])")
    o += [f"    z{i} = z{i} + d{i}" for i in R]
    o.append(f"    {_tuple(gall)} = {G}({zt})")
    o += [f"    n{i} = z{i} - {target(i, 'g')}" for i in R]
    o.append("    _rn = " + F.maxabs("n{}", R))
    small = f"{F.maxabs('d{}', R)} <= {tol} * (1.0 + {F.maxabs('z{}', R)})"
    if F.batch:
        o += [f"    _cv = _a & (({small}) | (_rn <= {tol}))", "    if _cv.any():"]
        o += [f"        o{i} = _np.where(_cv, z{i} - n{i}, o{i})" for i in R]
        o += [f"        y{k} = _np.where(_cv, {v}, y{k})" for k, v in enumerate(gall)]
        o += ["        _a = _a & ~_cv", "        if not _a.any():", "            break",
              "    _bad = _a & ~(" + " & ".join(f"_np.isfinite(n{i})" for i in R) + ")",
              "    if _bad.any():", "        raise _LL.fail(_t, _rm, _bad)",
              "    if not _fresh and (_a & (_rn > 0.25 * _rm)).any():"]
    else:
        o += [f"    if {small} or _rn <= {tol}:", "        break",
              "    _c = " + " + ".join(f"n{i}" for i in R),
              f"    if _c - _c != 0.0 and not _finite({_tuple(f'n{i}' for i in R)}):",
              "        raise _LL.fail(_t, _rm)",
              "    if not _fresh and _rn > 0.25 * _rm:"]
    o += ["        _J = None", "    _fresh = False"] + [f"    r{i} = n{i}" for i in R]
    o += ["    _rm = _np.where(_a, _rn, _rm)" if F.batch else "    _rm = _rn",
          "else:", "    raise _LL.fail(_t, _rm" + (", _a)" if F.batch else ")")]
    if F.batch:
        o += [f"{_tuple(gall)} = {_tuple(f'y{k}' for k in range(len(gall)))}"]
    else:
        o += [f"o{i} = z{i} - n{i}" for i in R]
    return o


def _active_set(F, n, G, gall, zt, linear, lim):
    """The active-set iterations after the first Newton solve (o, g known): members beyond
    their limit held there and the rest re-solved until the set stays (at most n + 2 solves).
    ``lim``: (unknown, its limit's text) of the unknowns with a finite limit."""
    held = {i: f"f{i}" for i, _ in lim}
    fs, es = _tuple(f"f{i}" for i, _ in lim), _tuple(f"e{i}" for i, _ in lim)
    key = (f"_np.isnan(_np.array({fs})).tobytes()" if F.batch else
           _tuple(f"f{i} is None" for i, _ in lim))
    outs = [f"o{i}" for i in range(n)] + list(gall)
    saved = [f"O{i}" for i in range(n)] + [f"Y{k}" for k in range(len(gall))]
    if F.batch:
        o = ["_done = _np.zeros(_N, dtype=bool)"] + [f"f{i} = _np.full(_N, _NAN)"
                                                     for i, _ in lim]
        o += [f"{a} = {b}" for a, b in zip(saved, outs)]
    else:
        o = [f"{fs} = {_tuple('None' for _ in lim)}"]
    o.append(f"for _k in range(1, {n + 3}):")
    if F.batch:
        o += [f"    e{i} = _np.where(_np.abs(g{i}) > {L}, _np.sign(g{i}) * {L}, _NAN)"
              for i, L in lim]
        o.append("    _same = " + " & ".join(
            f"((e{i} != e{i}) == (f{i} != f{i})) & ((e{i} == f{i}) | (f{i} != f{i}))"
            for i, _ in lim))
        o.append("    _fin = _same & ~_done")
        o += [f"    {a} = _np.where(_fin, {b}, {a})" for a, b in zip(saved, outs)]
        o += ["    _done = _done | _same", "    if _done.all():", "        break"]
        o += [f"    f{i} = _np.where(_done, f{i}, e{i})" for i, _ in lim]
    else:
        o += [f"    e{i} = ({L} if g{i} > 0 else -{L}) if abs(g{i}) > {L} else None"
              for i, L in lim]
        o += [f"    if {es} == {fs}:", "        break", f"    {fs} = {es}"]
    o += [f"    o{i} = {F.clip(f'o{i}', L)}" for i, L in lim]
    o.append(f"    if _k == {n + 2}:")
    if F.batch:
        o += [f"        {a} = _np.where(_done, {a}, {b})" for a, b in zip(saved, outs)]
    o.append("        break")
    o += [f"    z{i} = o{i}" for i in range(n)] + [f"    {_tuple(gall)} = {G}({zt})"]
    if F.batch:
        o.append("    _a = ~_done")
    if not linear:
        o.append(f"    _key = {key}")
    o += ["    " + ln for ln in _newton(F, n, G, gall, zt, linear,
                                       "None" if linear else "_LL.jac.get(_key)",
                                       None if linear else "_LL.jac[_key]", held)]
    if F.batch:
        o += [f"{b} = {a}" for a, b in zip(saved, outs)]
    return o


def solver(gi, n, limits, linear, npass, batch=False, name=None, G=None, sig="_t", z="z",
           jac="jac0", full=None):
    """Source lines of ``name(sig)`` -> (raw outputs, limited outputs) of loop gi: n unknowns
    then npass outputs computed from them, G the loop function (unknowns -> every member's
    unlimited output, unknowns first), ``_L<gi>`` its ``Loop``. ``batch``: the batch flavour.

    ``full=(solver, perm)``: the cut form (scalar flavour): its unknowns are ``Loop.zt``, its
    Jacobian ``Loop.jt`` (kept: the loop is affine); any member beyond its limit hands the
    evaluation to the full solver, whose outputs are taken in the order perm."""
    from .codegen import lit
    F = _Flavour(batch)
    name = name or f"_S{gi}"
    G = G or f"_G{gi}"
    R = range(n)
    zt = _tuple(f"z{i}" for i in R)
    gall = [f"g{i}" for i in R] + [f"w{i}" for i in range(npass)]
    lim = [(i, lit(v)) for i, v in enumerate(limits[:n]) if math.isfinite(v)]
    o = [f"def {name}({sig}):", f"    _LL = _L{gi}", f"    {zt} = _LL.{z}",
         f"    {_tuple(gall)} = {G}({zt})"]
    if z == "z":  # the loop's first solve starts out of RESET (defaults.py, loops)
        o += ["    if not _LL.started:", "        _LL.started = True"]
        o += [f"        z{i} = {F.clip(f'g{i}', dict(lim)[i])}" if i in dict(lim) else
              f"        z{i} = g{i}" for i in R]
        o.append(f"        {_tuple(gall)} = {G}({zt})")
    if batch:
        o.append("    _a = _np.ones(_N, dtype=bool)")
    # an affine loop whose coefficients may move (a multiplier's shaft) takes a fresh exact
    # Jacobian at every call, the cut form (constant coefficients) and others the kept one
    fresh = linear and full is None
    o += ["    " + ln for ln in _newton(F, n, G, gall, zt, linear,
                                       "None" if fresh else f"_LL.{jac}",
                                       None if fresh else f"_LL.{jac}", {})]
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
        over = [f"{F.abs.format(f'g{i}')} > {L}" for i, L in lim]
        o.append("    if (" + " | ".join(f"({c})" for c in over) + ").any():" if batch else
                 "    if " + " or ".join(over) + ":")
        o.append(f"        return _LL.held(_t, {G}, {_tuple(f'o{i}' for i in R)}, "
                 f"{_tuple(gall)})")
    return o + _tail(F, n, limits, lim, gall, z)


def _tail(F, n, limits, lim, gall, z):
    """Every output clipped at its limit, the answer kept, (raw, limited) returned."""
    from .codegen import lit
    o = [f"    o{i} = {F.clip(f'o{i}', L)}" for i, L in lim]
    outs = [f"o{i}" for i in range(n)]
    for i, v in enumerate(limits[n:]):
        outs.append(F.clip(f"w{i}", lit(v)) if math.isfinite(v) else f"w{i}")
    return o + [f"    _LL.{z} = {_tuple(f'o{i}' for i in range(n))}",
                f"    return {_tuple(gall)}, {_tuple(outs)}"]


@functools.lru_cache(maxsize=256)
def _held(n, limits, linear, batch):
    """The code of ``Loop.held(t, G, o, g)``: the active set from the first solve's answer."""
    from .codegen import lit
    F = _Flavour(batch)
    zt = _tuple(f"z{i}" for i in range(n))
    gall = [f"g{i}" for i in range(n)] + [f"w{i}" for i in range(len(limits) - n)]
    lim = [(i, lit(v)) for i, v in enumerate(limits[:n]) if math.isfinite(v)]
    o = ["def held(_t, _G, _o, _g):", "    _LL = _L0", f"    {_tuple(f'o{i}' for i in range(n))} = _o",
         f"    {_tuple(gall)} = _g"]
    o += ["    " + ln for ln in _active_set(F, n, "_G", gall, zt, linear, lim)]
    return _code("\n".join(o + _tail(F, n, limits, lim, gall, "z")))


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
    from .codegen import lit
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

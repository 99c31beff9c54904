"""One Runge-Kutta step written out from a tableau, for the generated scalar program.

The driver (``engine/driver.py``) steps every backend through ``Driver._step``: numpy arrays,
one tableau (data) for every method. Called per stage on a small patch, numpy's per-operation
cost dominates, so for the generated scalar program the same step is also written out as
straight-line source from the same tableau (with the evaluation for states within their
limits, ``CodeGen.bodyc``: a step's states are clamped) (the stage states, the limited-state clamps, the
stage lamps, the error estimate), with the component evaluation inline. The driver still owns
the step control, the events and the records: these functions take one step and stop, except
``kint``, the driver's fixed-step loop over whole record intervals for a run where no event can
fall (no call per step). The arithmetic is the driver's, in its order (``(h * a) * k`` summed
stage by stage), so they agree to the last bit on the same evaluation.

* ``kstep_<method>_<hold>(tab, t, X, h, hold, k0, L)`` -> (new state, error or None): one step
  from (t, X) given k0 = (raw limited outputs, unclamped rates) there (``Driver._step``);
* ``kpost_<hold>(t0, t1, X, hold, L)`` -> ((raw, rates), signals, finite): the evaluation at
  the step point and, with ``L``, its overload-lamp step (``driver.lamp_step``; ``Driver._post``);
* ``kint_<method>_<hold>(t, grid, m, X, L, rows)`` -> (t, state, intervals done): the
  driver's ``interval_kernel`` protocol (``Driver.segment``, fixed steps where no event can
  fall), ``m`` steps and their step points per interval of ``grid``, one record row
  (t, signals) per interval.

They read the parameters from the namespace's ``P`` (``FastProgram`` keeps it current). ``L``
is the lamp record's rows (``driver.Lamps``, as its ``lists``); None in a trial step (the
namespace's scratch ``_S`` takes the lamps then).
"""
from __future__ import annotations

from .expr import lit, tuple_text as _tuple


def _clampx(gen, j, expr, target):
    if j in gen.limited_state:
        lo, hi = lit(gen.state_lo[j]), lit(gen.state_hi[j])
        return [f"_v = {expr}", f"{target} = {hi} if _v > {hi} else ({lo} if _v < {lo} else _v)"]
    return [f"{target} = {expr}"]


def _load(names, arr):
    return ["".join(f"{n}, " for n in names) + f"= {arr}"] if names else []


def _store(names, arr):
    return [f"{arr}[:] = (" + "".join(f"{n}, " for n in names) + ")"] if names else []


def _stage_lamps(gen):
    out = []
    for k, (slot, lim) in enumerate(gen.lim):
        L = lit(lim)
        r = f"r{slot}"  # comparisons: cheaper than abs()
        out += [f"if {r} > pk{k} or -{r} > pk{k}:", f"    pk{k} = abs({r})",
                f"    if pk{k} > {L} and fi{k} != fi{k}:", f"        fi{k} = _t"]
    return out


def _clamp_derivs(gen, stage, hold, push):
    out = []
    slim_q = {j: q for q, (j, _, _) in enumerate(gen.slim)}
    for j in sorted(gen.limited_state):
        if hold and gen.mode[j]:
            continue
        lo, hi = lit(gen.state_lo[j]), lit(gen.state_hi[j])
        k = f"k{stage}_{j}"
        out.append(f"if (x{j} >= {hi} and {k} > 0.0) or (x{j} <= {lo} and {k} < 0.0):")
        if push:
            q = slim_q[j]
            out += [f"    if sf{q} != sf{q}:", f"        sf{q} = _t", f"    so{q} += h"]
        out.append(f"    {k} = 0.0")
    return out


def _multiples(tab):
    """The distinct nonzero numbers of the tableau (nodes, coefficients, weights) -> the name
    of h times each: h * w is formed once per step (these lines), not per state."""
    ws = {w for row in tab.a for w in row} | set(tab.b) | set(tab.c) | set(tab.e or ())
    hw = {w: f"_h{k}" for k, w in enumerate(sorted(w for w in ws if w))}
    return hw, [f"{name} = h * {lit(w)}" for w, name in hw.items()]


def _weighted(j, weights, base, hw):
    terms = "".join(f" + {hw[w]} * k{m}_{j}" for m, w in enumerate(weights) if w)
    return f"{base}{terms}"


def _step_body(gen, tab, hold, new="n", fresh=True):
    """One step of ``tab`` from (t, b<j>) with the raw outputs r<slot> and the rates k0_<j>
    there, stage lamps included: -> the new state in <new><j> (clamped). ``fresh``: set x<j>
    to b<j> first (else they hold it already)."""
    ns, hw = gen.nstate, _multiples(tab)[0]
    body = [f"x{j} = b{j}" for j in range(ns)] if fresh else []
    body += ["_t = t"] + _stage_lamps(gen) + _clamp_derivs(gen, 0, hold, True)
    for i in range(1, len(tab.c)):
        for j in range(ns):
            body += _clampx(gen, j, _weighted(j, tab.a[i], f"b{j}", hw), f"x{j}")
        body.append(f"_t = t + {hw[tab.c[i]]}")
        body += gen.bodyc + _stage_lamps(gen)
        body += gen._derivs(bool(hold), f"k{i}_{{}}")
        body += _clamp_derivs(gen, i, hold, False)
    for j in range(ns):
        body += _clampx(gen, j, _weighted(j, tab.b, f"b{j}", hw), f"{new}{j}")
    return body


def _lamp_lists(gen, store=False):
    """Load (store) the lamp record's locals: peak, first time, first time and time over of
    the limited states."""
    nl, nq = len(gen.lim), len(gen.slim)
    names = [([f"pk{k}" for k in range(nl)], "_PK"), ([f"fi{k}" for k in range(nl)], "_FI"),
             ([f"sf{q}" for q in range(nq)], "_SF"), ([f"so{q}" for q in range(nq)], "_SO")]
    return [ln for v, arr in names for ln in (_store if store else _load)(v, arr)]


def step_source(gen, tab, hold):
    """``kstep_<tab.name>_<hold>`` for the CodeGen ``gen`` (scalar flavour)."""
    ns = gen.nstate
    f = gen._prologue(f"kstep_{tab.name}_{hold}", "tab, t, X, h, hold, k0, L")
    body = ["R0, K0 = k0", "_PK, _FI, _OV, _PV, _SF, _SO = _S if L is None else L"]
    body += _lamp_lists(gen)
    body += _load([f"b{j}" for j in range(ns)], "X")
    body += _load([f"r{s}" for s, _ in gen.lim], "R0")
    hw, hlines = _multiples(tab)
    body += _load([f"k0_{j}" for j in range(ns)], "K0") + hlines
    body += _step_body(gen, tab, hold) + _lamp_lists(gen, store=True)
    err = "None" if tab.e is None else _tuple(_weighted(j, tab.e, "0.0", hw)
                                                  for j in range(ns))
    body.append(f"return {_tuple(f'n{j}' for j in range(ns))}, {err}")
    return f + ["    " + ln for ln in body]


def _point_eval(gen, hold, t1, rates="d{}"):
    """The evaluation at the step point t1 (states x<j>): signals s<i>, raw r<slot>, rates
    (``rates``, a format of j), and ``_c``, finite exactly when every state and signal is."""
    chk = [f"x{j}" for j in range(gen.nstate)] + [f"s{i}" for i in range(1, gen.nslot)]
    return ([f"_t = {t1}"] + gen.bodyc + gen._derivs(bool(hold), rates) +
            ["_c = " + (" + ".join(chk) if chk else "0.0")])


def _point_lamps(gen, t0, first):
    """The lamp step of every limited output from t0 to the point ``_t`` (previous raw values
    in pv<k>, kept with their sign; ``first``: the first-time's place, a format of k)."""
    out = []
    for k, (slot, lim) in enumerate(gen.lim):
        L_, r, p, fk = lit(lim), f"r{slot}", f"pv{k}", first.format(k)
        out += [f"if {r} > {L_} or {r} < -{L_} or {p} > {L_} or {p} < -{L_}:",
                f"    _OV[{k}], {fk} = _lstep(abs({r}), abs({p}), {L_}, {t0}, _t, _OV[{k}], "
                f"{fk})"]
    return out


def intervals_source(gen, tab, hold):
    """``kint_<tab.name>_<hold>(t, grid, m, X, L, rows)`` -> (t, state, intervals done):
    whole record intervals of ``m`` fixed steps each, as the driver's fixed-step path takes
    them when no event can fall (``Driver.segment``: the same steps, step points, lamps and
    records, to the bit), with no call per step. One row (t, every signal from slot 1) is
    appended per interval. A state or signal that is not finite ends it at the start of that
    interval (the driver retakes it and names the component)."""
    ns, nl, tup = gen.nstate, len(gen.lim), _tuple
    bs, pv, raws = [f"b{j}" for j in range(ns)], [f"pv{k}" for k in range(nl)], \
        [f"r{s}" for s, _ in gen.lim]
    save = _lamp_lists(gen, store=True) + _store([f"abs({p})" for p in pv], "_PV")
    body = ["_PK, _FI, _OV, _PV, _SF, _SO = L"] + _lamp_lists(gen) + _load(pv, "_PV")
    body += _load(bs, "X") + [f"x{j} = b{j}" for j in range(ns)]
    body += _point_eval(gen, hold, "t", "k0_{}")
    body += ["tp = t", "_k = 0", "_steps = range(m)", "for tg in grid:", "    h = (tg - tp) / m"]
    body += ["    " + ln for ln in _multiples(tab)[1]]
    body += ["    a" + "".join(f", a{j}" for j in range(ns)) + " = t" +
             "".join(f", b{j}" for j in range(ns)), "    for _i in _steps:"]
    # x<j> hold b<j> at every step's start, the step writes its new state there and the step
    # point's rates are the next step's k0
    loop = _step_body(gen, tab, hold, new="x", fresh=False)
    loop += _point_eval(gen, hold, "t + h", "k0_{}")
    loop += ["if _c - _c != 0.0:"] + ["    " + ln for ln in save]
    loop += ["    return a, " + tup(f"a{j}" for j in range(ns)) + ", _k"]
    loop += _point_lamps(gen, "t", "fi{}") + [f"pv{k} = {r}" for k, r in enumerate(raws)]
    loop += ["t += h"] + [f"b{j} = x{j}" for j in range(ns)]
    body += ["        " + ln for ln in loop]
    # the record at tg: the last step point's signals, re-evaluated there when the steps'
    # sum of h missed tg by a rounding (the raw values and rates stay the step point's)
    rec = ["if t != tg:", "    _R = " + tup(raws), "    _t = tg"]
    rec += ["    " + ln for ln in gen.bodyc + _load(raws, "_R")]
    rec += ["t = tp = tg", "rows.append((t, " + "".join(f"s{i}, " for i in range(1, gen.nslot))
            + "))", "_k += 1"]
    body += ["    " + ln for ln in rec] + save + [f"return t, {tup(bs)}, _k"]
    f = gen._prologue(f"kint_{tab.name}_{hold}", "t, grid, m, X, L, rows")
    return f + ["    " + ln for ln in body]


def post_source(gen, hold):
    """``kpost_<hold>``: the step-point evaluation at t1 (states X), its finiteness and, with
    lamps ``L``, the lamp step from t0."""
    ns, nl = gen.nstate, len(gen.lim)
    body = _load([f"x{j}" for j in range(ns)], "X") + _point_eval(gen, hold, "t1")
    if nl:
        body += ["if L is not None:", "    _FI, _OV, _PV = L[1], L[2], L[3]"]
        body += ["    " + ln for ln in _load([f"pv{k}" for k in range(nl)], "_PV") +
                 _point_lamps(gen, "t0", "_FI[{}]") +
                 _store([f"abs(r{s})" for s, _ in gen.lim], "_PV")]
    body.append(f"return ({gen._raws()}, {_tuple(f'd{j}' for j in range(ns))}), "
                f"{gen._signals()}, _c - _c == 0.0")
    return gen._prologue(f"kpost_{hold}", "t0, t1, X, hold, L") + ["    " + ln for ln in body]


def kernel_source(gen, tableaux):
    """Every step and post function of the scalar program: name -> source text."""
    out = {}
    for hold in (0, 1):
        for tab in tableaux:
            out[f"kstep_{tab.name}_{hold}"] = step_source(gen, tab, hold)
            if tab.e is None:
                out[f"kint_{tab.name}_{hold}"] = intervals_source(gen, tab, hold)
        out[f"kpost_{hold}"] = post_source(gen, hold)
    return {name: "\n".join(lines) + "\n" for name, lines in out.items()}

"""Compiled execution path, part 3: a batch of cases of one patch structure, one array program.

``run_batch(patches)`` runs patches of identical structure (the same components, types and
wiring, the same ``run:`` section apart from ``step``) together: every signal is a numpy
array with one entry per case, every state and lamp a 2-D array (n, case). The cases may
differ in anything that is a parameter of the generated program: pot settings, input gains,
ICs, source frequencies and amplitudes, limiter levels, open-loop gains, repop ``vary``
values (a time scale, a mode or a function generator's breakpoints is structure). Each case
gets the result its own single run would give: its own RK4 step (cases whose steps differ take
zero-length steps at the start of each record interval, which change nothing), its own lamps,
its own active sets in the algebraic loops, and with ``method: adaptive`` its own step sizes.

``load_batch(path, overrides_list)`` loads one patch file once per set of ``--set`` overrides.

A patch with ``hold_on`` or comparator relays (a case may stop or switch at its own instant),
or run by the adaptive method, runs its cases one after the other through the single-case
compiled path. Every run goes through the one driver (``engine/driver.py``).
"""
from __future__ import annotations

import math

import numpy as np

from .. import defaults
from ..errors import PatchError, RunError
from . import newton
from .codegen import CodeGen
from .compiled import FastProgram, _floats, _interp, settings_fingerprint
from .compiler import compile_patch, reset_error
from .driver import Driver, auto_step, has_events, integration_method

def load_batch(path, overrides_list):
    """One Patch per entry of ``overrides_list`` (parameter name -> value, as ``--set``)."""
    from ..patch import load_patch
    return [load_patch(path, overrides=dict(o or {})) for o in overrides_list]


def run_batch(patches, method=None, step=None):
    """Run patches of identical structure together; -> one Result per patch, in order."""
    return BatchProgram(patches).run(method=method, step=step)


# =============================================================================================
# helpers seen by the generated code (batch flavour)
# =============================================================================================
def _helpers(N):
    """What the generated batch functions call: rows of N, and components without a template
    called with the batch axis (or case by case where their settings differ)."""
    def rows(vals, n=None):
        out = np.empty((len(vals) if n is None else n, N))
        for i, v in enumerate(vals):
            out[i] = v
        return out

    def call(comps, meth, t, u, x):
        ua, xa = rows(u), rows(x)
        if isinstance(comps, list):
            tt = np.broadcast_to(np.asarray(t, dtype=float), (N,))
            outs = [_floats(getattr(c, meth)(float(tt[k]), ua[:, k], xa[:, k]))
                    for k, c in enumerate(comps)]
            return np.array(outs, dtype=float).T
        out = getattr(comps, meth)(t, ua, xa)
        return [np.broadcast_to(np.asarray(v, dtype=float), (N,)) for v in out]

    return {
        "_rows": rows,
        "_fbo": lambda c, t, u, x: call(c, "output", t, u, x),
        "_fbd": lambda c, t, u, x: call(c, "deriv", t, u, x),
        "_fbr": lambda c, t, u, x: call(c, "reset_state", t, u, x),
        "_np": np, "_m": math, "_INF": math.inf, "_NAN": math.nan, "_N": N, "_interp": _interp,
    }


# =============================================================================================
# the batch program
# =============================================================================================
_RUN_FIELDS = ("duration", "modes", "method", "record_interval", "repop_cycles", "hold_on",
               "rtol", "atol")


def _wiring(patch):
    return sorted((w.src, w.src_port, w.dst, w.dst_port) for w in patch.wires)


def _check_same_structure(patches):
    if not patches:
        raise PatchError("run_batch needs at least one patch")
    first = patches[0]
    names = [(n, c.type_name) for n, c in first.components.items()]
    for k, p in enumerate(patches[1:], 2):
        where = f"batch case {k} ({p.file})"
        other = [(n, c.type_name) for n, c in p.components.items()]
        if other != names:
            diff = sorted(set(other) ^ set(names)) or ["order"]
            raise PatchError(f"{where}: its components differ from case 1 ({first.file}): "
                             f"{', '.join(map(str, diff[:4]))}", file=p.file)
        if _wiring(p) != _wiring(first):
            diff = sorted(set(_wiring(p)) ^ set(_wiring(first)))[0]
            raise PatchError(f"{where}: its wiring differs from case 1: "
                             f"{diff[0]}.{diff[1]} -> {diff[2]}.{diff[3]}", file=p.file)
        for fld in _RUN_FIELDS:
            a, b = getattr(first.run, fld, None), getattr(p.run, fld, None)
            if a != b:
                raise PatchError(f"{where}: run.{fld} is {b!r}, case 1 has {a!r}; a batch "
                                 f"shares its run section (only step may differ)", file=p.file,
                                 field=f"run.{fld}")
        va, vb = first.run.repop_vary or {}, p.run.repop_vary or {}
        if sorted(va) != sorted(vb):
            raise PatchError(f"{where}: repop varies {sorted(vb)}, case 1 varies {sorted(va)}",
                             file=p.file, field="run.repop.vary")


class BatchProgram:
    """Patches of one structure compiled to one batch array program; ``run()`` -> [Result]."""

    def __init__(self, patches):
        patches = list(patches)
        _check_same_structure(patches)
        self.patches = patches
        self.N = len(patches)
        self.programs = [compile_patch(p) for p in patches]
        prog = self.programs[0]
        self.program = prog
        self.slot_names = prog.slot_names
        self.nslot = prog.nslot
        self.nstate = prog.nstate
        self.v_ref = prog.v_ref
        self.hold_on = getattr(patches[0].run, "hold_on", None)
        self._key = None
        if not self.hold_on:
            self._build()

    # -- code ----------------------------------------------------------------------------------
    def _build(self):
        N = self.N
        fp = tuple(settings_fingerprint(p) for p in self.patches)
        if fp == getattr(self, "_fingerprint", None):
            return
        self._fingerprint = fp
        gens = [CodeGen(p, scalar=False, nbatch=N) for p in self.programs]
        key = gens[0].structure_key()
        for k, g in enumerate(gens[1:], 2):
            if g.structure_key() != key:
                raise PatchError(f"batch case {k} ({self.patches[k - 1].file}) differs in "
                                 f"structure from case 1: {_first_difference(gens[0], g)}",
                                 file=self.patches[k - 1].file)
        gen = gens[0]
        if key != self._key:
            ns = _helpers(N)
            ns.update(gen.arrays)
            for name in gen.fallback:
                comps = [g.fallback[name] for g in gens]
                same = all(c.params == comps[0].params and type(c) is type(comps[0])
                           for c in comps)
                ns[name] = comps[0] if same else comps
            ns.update(newton.BATCH)
            self.loops = [newton.Loop(g, nvar, limits, linear, N=N) for gi, g, slots, limits, linear, nvar
                          in gen.loops]
            ns.update({f"_L{lp[0]}": bl for lp, bl in zip(gen.loops, self.loops)})
            code = compile(gen.source, f"<analogsim batch {self.patches[0].file}>", "exec")
            exec(code, ns)  # noqa: S102  (text generated here from component templates)
            self.ns, self.gen, self._key = ns, gen, key
        else:
            for name in gen.fallback:
                comps = [g.fallback[name] for g in gens]
                same = all(c.params == comps[0].params for c in comps)
                self.ns[name] = comps[0] if same else comps
        vals = np.array([g.param_values for g in gens], dtype=float).reshape(N, -1)
        self.P = np.ascontiguousarray(vals.T)

    @property
    def source(self):
        return self.gen.source

    def _rows(self, vals):
        return self.ns["_rows"](vals)

    # -- evaluation ----------------------------------------------------------------------------
    def evaluate(self, t, x):
        s, _ = self.ns["evaluate"](t, x, self.P)
        return self._rows(s)

    def reset(self, t=0.0, x=None):
        N, ns = self.N, self.nstate
        x = np.zeros((ns, N)) if x is None else np.array(x, dtype=float)
        for bi, b in enumerate(self.program.blocks):
            if b.nx and not b.comp.mode_controlled:
                for c, prog in enumerate(self.programs):
                    if not np.any(x[b.xs, c]):
                        x[b.xs, c] = prog.blocks[bi].comp.initial_state()
        fn = self.ns["reset"]
        atol = defaults.IC_TOL * self.v_ref
        done = np.zeros(N, dtype=bool)
        out = x.copy()
        for _ in range(defaults.IC_MAX_PASSES):
            _, _, new = fn(t, x, self.P)
            new = self._rows(new) if ns else np.zeros((0, N))
            settled = (np.abs(new - x) <= atol).all(axis=0) & ~done
            out[:, settled] = new[:, settled]
            done |= settled
            if done.all():
                return out
            x = np.where(done, out, new)
        raise reset_error(self.program)

    def deriv(self, t, x):
        _, _, d = self.ns["evald"](t, x, self.P)
        return self._rows(d) if self.nstate else np.zeros((0, self.N))

    def auto_steps(self):
        """driver.auto_step for every case (its own step, or from its own Jacobian)."""
        N, n = self.N, self.nstate
        given = [getattr(p.run, "step", None) for p in self.patches]
        jac = [np.zeros((0, 0))] * N
        if n and not all(given):
            x = self.reset(0.0)
            try:
                f0 = self.deriv(0.0, x)
                jac = np.empty((N, n, n))
                for j in range(n):
                    d = defaults.LOOP_FD_STEP * np.maximum(1.0, np.abs(x[j])) * 100.0
                    d = np.where(x[j] > 0, -d, d)
                    xp = x.copy()
                    xp[j] += d
                    jac[:, :, j] = ((self.deriv(0.0, xp) - f0) / d).T
            except Exception:  # noqa: BLE001  (a failing loop fails again, with its message)
                jac = [None] * N
        return np.array([float(given[c]) if given[c] else
                         auto_step(self.programs[c].stateful, jac[c]) for c in range(N)])

    def _nan_error(self, t, x, cases=None):
        N = self.N
        x = np.asarray(x, dtype=float)
        s = self.evaluate(t, x)
        tt = np.broadcast_to(np.asarray(t, dtype=float), (N,))
        for c in range(N):
            if cases is not None and not cases[c]:
                continue
            for g in self.program.groups:
                for b in g.blocks:
                    if not (np.all(np.isfinite(s[b.out_slots, c])) and
                            np.all(np.isfinite(x[b.xs, c]))):
                        raise RunError(f"signal became NaN or infinite at t={tt[c]:.6g} s "
                                       f"(batch case {c + 1})", component=b.name)
        raise RunError(f"signal became NaN or infinite at t={float(np.max(tt)):.6g} s")

    # -- the backend protocol of the driver (engine/driver.py), with a batch axis -----------
    def rates(self, t, x):
        _, raw, d = self.ns["evald"](t, x, self.P)
        n = self.nstate
        return self._rows(raw), (self._rows(d) if n else np.zeros((0, self.N)))

    def signals(self, t, x):
        return self.evaluate(t, x)

    auto_step = auto_steps
    nan_error = _nan_error

    def begin_cycle(self, cycle):
        for p in self.patches:
            for key, values in (p.run.repop_vary or {}).items():
                cname, fld = key.split(".", 1)
                p.components[cname].set_param(fld, values[cycle % len(values)])
        self._build()
        for lp in self.loops:
            lp.clear()

    # -- a whole run ---------------------------------------------------------------------------
    def run(self, method=None, step=None):
        """-> one Result per case. Fixed-step RK4 runs every case at once (each with its own
        step); a patch with events (relays, corners: they fall at other instants in each case) or
        the adaptive method runs its cases one after the other, each through the driver."""
        method = integration_method(self.patches[0], method)
        why = ("hold_on" if self.hold_on else f"method {method}" if method != "rk4" else
               "events (relays, corners)" if has_events(self.program) else None)
        if why:
            out = [FastProgram(p).run(method=method, step=step) for p in self.patches]
            for r in out:
                r.path += f"; the batch ran case by case ({why})"
            return out
        self._build()
        return Driver(self).run(method, step)


def _first_difference(g1, g2):
    """Name the first component whose generated text differs between two cases."""
    for b1, b2 in zip(g1.prog.blocks, g2.prog.blocks):
        e1, e2 = g1.out_exprs.get(id(b1)), g2.out_exprs.get(id(b2))
        if e1 != e2:
            return f"component {b1.name} (a setting that is structure, such as a time scale)"
    if g1.arrays != g2.arrays:
        return "function generator breakpoints"
    return "settings that are structure (time scales, modes)"


__all__ = ["BatchProgram", "run_batch", "load_batch"]

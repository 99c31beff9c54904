"""Compiled execution path, part 3: a batch of cases of one patch structure, one array program.

``run_batch(patches)`` runs patches of identical structure (the same components, types, wiring
and gains, the same ``run:`` section apart from ``step``) together: every signal is a numpy
array with one entry per case, every state and lamp a 2-D array (n, case). The cases may
differ in anything that is a parameter of the generated program: pot settings, ICs, source
frequencies and amplitudes, limiter levels, open-loop gains, repop ``vary`` values. Each case
gets the result its own single run would give: its own RK4 step (cases whose steps differ take
zero-length steps at the start of each record interval, which change nothing), its own lamps,
its own active sets in the algebraic loops, and with ``method: adaptive`` its own step sizes.

``load_batch(path, overrides_list)`` loads one patch file once per set of ``--set`` overrides.

A patch with ``hold_on`` (a case may stop before the others) runs its cases one after the
other through the single-case compiled path.
"""
from __future__ import annotations

import math

import numpy as np

from .. import defaults
from ..errors import LoopError, PatchError, RunError
from .codegen import CodeGen
from .compiled import FastProgram, _floats, _interp, settings_fingerprint
from .compiler import compile_patch, loop_error
from .result import Result
from .runner import Program, _Lamps

_TOL = defaults.LOOP_TOL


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
def _helpers(gen, N):
    lo = np.array(gen.state_lo, dtype=float).reshape(-1, 1)
    hi = np.array(gen.state_hi, dtype=float).reshape(-1, 1)
    has_lim = bool(gen.slim)
    limc = np.array([lim for _, lim in gen.lim], dtype=float).reshape(-1, 1)

    def rows(vals, n=None):
        out = np.empty((len(vals) if n is None else n, N))
        for i, v in enumerate(vals):
            out[i] = v
        return out

    def _clamp(a):
        if has_lim:
            np.maximum(a, lo, out=a)
            np.minimum(a, hi, out=a)

    # every state limited, symmetrically: one reduction tells whether any sits at a limit
    symmetric = has_lim and len(gen.slim) == gen.nstate and \
        all(a == -b for _, a, b in gen.slim)
    hmin = min(b for _, _, b in gen.slim) if has_lim else math.inf
    tmp = np.empty((gen.nstate, N))

    def at_limit(x):
        if symmetric:
            np.abs(x, out=tmp)
            return tmp.max() >= hmin
        return True

    def _clampd(x, k):
        if has_lim and at_limit(x):
            up, down = x >= hi, x <= lo
            if up.any() or down.any():
                k[(up & (k > 0)) | (down & (k < 0))] = 0.0

    def _spush(x, k, h, t, sf, so, mask=None):
        """Lamp the integrators held at their swing while pushed on; clamp the derivative."""
        if has_lim and at_limit(x):
            up, down = x >= hi, x <= lo
            if up.any() or down.any():
                push = (up & (k > 0)) | (down & (k < 0))
                if mask is not None:
                    push &= mask
                if push.any():
                    np.copyto(sf, np.broadcast_to(t, sf.shape), where=push & np.isnan(sf))
                    so += np.where(push, h, 0.0)
                    if mask is None:
                        k[push] = 0.0

    def _lfirst(ab, fi, t):
        new = (ab > limc) & np.isnan(fi)
        np.copyto(fi, np.broadcast_to(t, fi.shape), where=new)

    def _lstepb(a, b, ov, fi, t0, t1, mask):
        """runner._Lamps.step, every limited output and case at once (mask: cases stepping)."""
        h = t1 - t0
        o0, o1 = b > limc, a > limc
        if mask is not None:
            o0 &= mask
            o1 &= mask
        with np.errstate(all="ignore"):
            both = o0 & o1
            if both.any():
                ov += np.where(both, h, 0.0)
            up = ~o0 & o1
            if up.any():
                frac = (limc - b) / np.maximum(a - b, 1e-300)
                tc = t0 + np.clip(frac, 0.0, 1.0) * h
                ov += np.where(up, t1 - tc, 0.0)
                np.copyto(fi, np.broadcast_to(tc, fi.shape), where=up & (np.isnan(fi) | (fi > tc)))
            down = o0 & ~o1
            if down.any():
                frac = (b - limc) / np.maximum(b - a, 1e-300)
                ov += np.where(down, np.clip(frac, 0.0, 1.0) * h, 0.0)

    def _differ(a, b):
        return bool(np.any(a != b))

    def _rec(t, vals):
        out = np.empty((len(vals) + 1, N))
        out[0] = t
        for i, v in enumerate(vals, 1):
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
        "_clamp": _clamp, "_clampd": _clampd, "_spush": _spush, "_lfirst": _lfirst,
        "_lstepb": _lstepb, "_differ": _differ, "_rec": _rec, "_rows": rows,
        "_LIMMIN": float(limc.min()) if len(limc) else math.inf, "_LIMC": limc,
        "_fbo": lambda c, t, u, x: call(c, "output", t, u, x),
        "_fbd": lambda c, t, u, x: call(c, "deriv", t, u, x),
        "_fbr": lambda c, t, u, x: call(c, "reset_state", t, u, x),
        "_np": np, "_m": math, "_INF": math.inf, "_NAN": math.nan, "_N": N, "_interp": _interp,
    }


# =============================================================================================
# algebraic loops, every case at once
# =============================================================================================
class BatchLoop:
    """ScalarLoop's algorithm (runner._solve_loop) with one column per case: each case has its
    own active set, convergence and Jacobian; cases that have converged are frozen."""

    def __init__(self, group, limits, linear, nvar, N):
        self.group = group
        self.L = np.array(limits[:nvar], dtype=float).reshape(-1, 1)
        self.LP = np.array(limits[nvar:], dtype=float).reshape(-1, 1)
        self.n = nvar
        self.N = N
        self.linear = linear
        self.z = np.zeros((nvar, N))
        self.jac = {}

    def clear(self):
        self.jac.clear()

    def _fail(self, t, residual, cases):
        k = int(np.flatnonzero(cases)[0])
        tk = float(np.broadcast_to(np.asarray(t, dtype=float), (self.N,))[k])
        err = loop_error(self.group, tk, float(residual[k]))
        return LoopError(f"{err.message} (batch case {k + 1})", component=err.component)

    def solve(self, G, t):
        n, L = self.n, self.L
        z = np.minimum(np.maximum(self.z, -L), L)
        fixed = np.full((n, self.N), np.nan)
        z, raw = self._newton(G, z, fixed, t, None)
        if np.any(np.abs(raw[:n]) > L):
            z, raw = self._outer(G, z, raw, fixed, t)
        s = np.minimum(np.maximum(z, -L), L)
        self.z = s.copy()
        if len(self.LP):
            s = np.vstack([s, np.minimum(np.maximum(raw[n:], -self.LP), self.LP)])
        return raw, s

    def _outer(self, G, z, raw, fixed, t):
        n, L = self.n, self.L
        done = np.zeros(self.N, dtype=bool)
        out_z, out_raw = z.copy(), raw.copy()
        k = 1
        while True:
            g = raw[:n]
            new_fixed = np.where(np.abs(g) > L, np.sign(g) * L, np.nan)
            same = ((np.isnan(new_fixed) == np.isnan(fixed)) &
                    ((new_fixed == fixed) | np.isnan(fixed))).all(axis=0)
            fin = same & ~done
            out_z[:, fin], out_raw[:, fin] = z[:, fin], raw[:, fin]
            done |= same
            if done.all():
                break
            fixed = np.where(done, fixed, new_fixed)
            z = np.minimum(np.maximum(z, -L), L)
            if k >= n + 2:
                out_z[:, ~done], out_raw[:, ~done] = z[:, ~done], raw[:, ~done]
                break
            z, raw = self._newton(G, z, fixed, t, ~done)
            k += 1
        return out_z, out_raw

    def _solve_lin(self, J, r):
        n = self.n
        if n == 1:
            j = J[:, 0, 0]
            with np.errstate(all="ignore"):
                return np.where(j != 0.0, -r[0] / j, 0.0)[None, :]
        try:
            return np.linalg.solve(J, -r.T[:, :, None])[:, :, 0].T
        except np.linalg.LinAlgError:
            out = np.empty_like(r)
            for c in range(self.N):
                out[:, c] = np.linalg.lstsq(J[c], -r[:, c], rcond=None)[0]
            return out

    def _newton(self, G, z, fixed, t, active):
        n = self.n
        free = np.isnan(fixed)
        anyfixed = not free.all()

        def resid(zz):
            g = G(zz)
            gv = g[:n]
            return g, zz - (np.where(free, gv, fixed) if anyfixed else gv)

        g, r = resid(z)
        key = free.tobytes()
        J = None if self.linear else self.jac.get(key)
        act = np.ones(self.N, dtype=bool) if active is None else active.copy()
        zres, gres = z.copy(), g.copy()
        rmax = np.abs(r).max(axis=0)
        fresh = False
        for _ in range(defaults.LOOP_MAX_ITER):
            if J is None:
                J = np.empty((self.N, n, n))
                for j in range(n):
                    h = np.maximum(1.0, np.abs(z[j]))
                    if not self.linear:
                        h = h * defaults.LOOP_FD_STEP
                    zp = z.copy()
                    zp[j] += h
                    _, rp = resid(zp)
                    J[:, :, j] = ((rp - r) / h).T
                fresh = True
                if not self.linear:
                    self.jac[key] = J
            dz = self._solve_lin(J, r)
            dz[:, ~act] = 0.0
            z = z + dz
            g, rn = resid(z)
            rnm = np.abs(rn).max(axis=0)
            small = np.abs(dz).max(axis=0) <= _TOL * (1.0 + np.abs(z).max(axis=0))
            conv = act & (small | (rnm <= _TOL))
            if conv.any():
                zres[:, conv] = (z - rn)[:, conv]
                gres[:, conv] = g[:, conv]
                act &= ~conv
                if not act.any():
                    return zres, gres
            bad = act & ~np.isfinite(rn).all(axis=0)
            if bad.any():
                raise self._fail(t, rmax, bad)
            if not fresh and np.any(act & (rnm > 0.25 * rmax)):
                J = None
            fresh = False
            r, rmax = rn, np.where(act, rnm, rmax)
        raise self._fail(t, rmax, act)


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
            ns = _helpers(gen, N)
            ns.update(gen.arrays)
            for name in gen.fallback:
                comps = [g.fallback[name] for g in gens]
                same = all(c.params == comps[0].params and type(c) is type(comps[0])
                           for c in comps)
                ns[name] = comps[0] if same else comps
            self.loops = [BatchLoop(g, limits, linear, nvar, N)
                          for gi, g, slots, limits, linear, nvar in gen.loops]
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
        raise RunError("RESET: the integrator initial conditions did not settle (an IC network"
                       " depends on an integrator output in a loop)")

    def deriv(self, t, x):
        _, _, d = self.ns["evald"](t, x, self.P)
        return self._rows(d) if self.nstate else np.zeros((0, self.N))

    def auto_steps(self):
        """runner.Program.auto_step for every case (its own step, or from its own Jacobian)."""
        N, n = self.N, self.nstate
        given = [getattr(p.run, "step", None) for p in self.patches]
        rate = np.zeros(N)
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
                rate = np.max(np.abs(np.linalg.eigvals(jac)), axis=1)
            except Exception:  # noqa: BLE001  (a failing loop fails again, with its message)
                rate = np.array([max([b.comp.rate_hint() for b in p.stateful] + [0.0])
                                 for p in self.programs])
        steps = []
        for c in range(N):
            if given[c]:
                steps.append(float(given[c]))
                continue
            h = defaults.RK4_MAX_STEP
            if rate[c] > 0:
                h = min(h, 1.0 / (defaults.RK4_STEPS_PER_TIME_CONSTANT * float(rate[c])))
            steps.append(h)
        return np.array(steps)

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

    # -- a whole run ---------------------------------------------------------------------------
    def run(self, method=None, step=None):
        if self.hold_on:  # cases may stop at different times: one after the other
            return [FastProgram(p).run(method=method, step=step) for p in self.patches]
        patches = self.patches
        run = patches[0].run
        N = self.N
        method = method or getattr(run, "method", None) or "rk4"
        if method not in ("rk4", "adaptive"):
            raise RunError(f"unknown integration method {method!r} (rk4 or adaptive)",
                           file=patches[0].file, field="run.method")
        self._build()
        h = np.full(N, float(step)) if step else self.auto_steps()
        nl, ns_ = len(self.gen.lim), self.nstate
        LS = [np.zeros((nl, N)), np.full((nl, N), np.nan), np.zeros((nl, N)), np.zeros((nl, N)),
              np.full((ns_, N), np.nan), np.zeros((ns_, N))]
        rec, cycles = [], []
        cycles_n = int(getattr(run, "repop_cycles", 1) or 1)
        t = 0.0
        x = None
        for cycle in range(cycles_n):
            for p in patches:
                for key, values in (p.run.repop_vary or {}).items():
                    cname, fld = key.split(".", 1)
                    p.components[cname].set_param(fld, values[cycle % len(values)])
            if run.repop_vary:
                self._build()
            for lp in self.loops:
                lp.clear()
            x = self.reset(t, x if cycle else None)
            n0 = len(rec)
            s, raw = self.ns["evaluate"](t, x, self.P)
            rec.append(self.ns["_rec"](t, s[1:]))
            self._stage0(t, raw, LS)
            for hold, dur in Program._mode_segments(run):
                if dur <= 0:
                    if hold:
                        s, _ = self.ns["evaluate"](t, x, self.P)
                        rec.append(self.ns["_rec"](t, s[1:]))
                    continue
                t, x = self._segment(t, x, dur, hold, LS, rec, method, h)
            cycles += [cycle] * (len(rec) - n0)
        return self._results(np.array(rec), LS, cycles, x)

    def _stage0(self, t, raw, LS):
        if not self.gen.lim:
            return
        PK, FI, OV, PV = LS[:4]
        a = np.abs(self._rows(raw))
        np.maximum(PK, a, out=PK)
        self.ns["_lfirst"](a, FI, t)
        np.copyto(PV, a)

    def _results(self, arr, LS, cycles, x):
        out = []
        PK, FI, OV, PV, SF, SO = LS
        sidx = [j for j, _, _ in self.gen.slim]
        self.final_state = x
        for c, (patch, prog) in enumerate(zip(self.patches, self.programs)):
            tt = arr[:, 0, c].copy()
            signals = {name: arr[:, i, c].copy() for i, name in enumerate(self.slot_names) if i}
            lamps = _Lamps(prog)
            lamps.peak[:] = PK[:, c]
            lamps.first[:] = FI[:, c]
            lamps.time_over[:] = OV[:, c]
            lamps.s_first[:] = SF[sidx, c]
            lamps.s_over[:] = SO[sidx, c]
            beta = float(getattr(patch, "beta", 1.0) or 1.0)
            result = Result(t=tt, t_problem=tt / beta, signals=signals,
                            overloads=lamps.report(), peaks=lamps.peaks(self.slot_names),
                            patch=patch, cycle=np.array(cycles), stopped_by=None,
                            v_ref=self.v_ref, path="batch array program (numpy)")
            result.printouts = Program._printouts(prog, result)
            out.append(result)
        return out

    def _segment(self, t0, x, duration, hold, LS, rec, method, h):
        run = self.patches[0].run
        interval = float(getattr(run, "record_interval", None) or defaults.RECORD_INTERVAL)
        n_rec = max(1, int(round(duration / interval)))
        if method == "adaptive":  # t0 may differ between cases here
            t0a = np.asarray(t0, dtype=float)
            grid = [t0a + duration * k / n_rec for k in range(1, n_rec + 1)]
            return self._adaptive(t0, x, hold, LS, rec, h, interval, grid)
        t_end = t0 + duration
        grid = (t0 + duration * np.arange(1, n_rec + 1) / n_rec).tolist()
        m = np.maximum(1, np.ceil(interval / h - 1e-9)).astype(int)
        M = int(m.max())
        uniform = bool(np.all(m == M))
        hsteps = []
        for tg_prev, tg in zip([t0] + grid[:-1], grid):
            hs = (tg - tg_prev) / m
            if uniform:
                hsteps.append([float(hs[0])] * M)
            else:  # cases with fewer steps idle (h = 0) at the start of the interval
                hsteps.append([np.where(k >= M - m, hs, 0.0) for k in range(M)])
        code, t, xs = self.ns[f"seg_rk4_{int(hold)}"](t0, grid, hsteps, x, self.P, LS, rec)
        if code == 1:
            self._nan_error(t, xs)
        return t_end, xs

    def _adaptive(self, t, x, hold, LS, rec, h, interval, grid):
        run = self.patches[0].run
        ns, N = self.ns, self.N
        rtol = float(getattr(run, "rtol", None) or defaults.ADAPTIVE_RTOL)
        atol = float(getattr(run, "atol", None) or defaults.ADAPTIVE_ATOL)
        dp = ns[f"dp_one_{int(hold)}"]
        post = ns["post"]
        SF, SO = LS[4], LS[5]
        t = np.array(np.broadcast_to(np.asarray(t, dtype=float), (N,)))
        hh = np.minimum(h, interval)
        steps = np.zeros(N, dtype=np.int64)
        for tg in grid:
            while True:
                active = t < tg - 1e-12 * np.maximum(1.0, np.abs(tg))
                if not active.any():
                    break
                hs = np.where(active, np.minimum(hh, tg - t), 0.0)
                xn, err, k1 = dp(t, hs, x, self.P, LS)
                if self.nstate:
                    scale = atol + rtol * np.maximum(np.abs(x), np.abs(xn))
                    e = np.sqrt(np.mean((err / scale) ** 2, axis=0))
                else:
                    e = np.zeros(N)
                steps += active
                if np.any(steps > defaults.ADAPTIVE_MAX_STEPS):
                    raise RunError("adaptive run took too many steps; try method: rk4")
                acc = active & ((e <= 1.0) | (hs <= 1e-12))
                if acc.any():
                    ns["_spush"](x, k1.copy(), hs, t, SF, SO, mask=acc)
                    t1 = np.where(acc, t + hs, t)
                    xa = np.where(acc, xn, x)
                    s = post(t, t1, xa, self.P, LS, acc)
                    s = self._rows(s)
                    ok = np.isfinite(xa).all(axis=0) & np.isfinite(s).all(axis=0)
                    if not np.all(ok | ~acc):
                        self._nan_error(t1, xa, acc & ~ok)
                    t, x = t1, xa
                fac = 0.9 * (1.0 / np.maximum(e, 1e-10)) ** 0.2
                hh = np.where(active, np.minimum(interval, hs * np.minimum(5.0, np.maximum(
                    0.2, fac))), hh)
            s, _ = ns["evaluate"](t, x, self.P)
            rec.append(ns["_rec"](t, s[1:]))
        return t, x


def _first_difference(g1, g2):
    """Name the first component whose generated text differs between two cases."""
    for b1, b2 in zip(g1.prog.blocks, g2.prog.blocks):
        e1, e2 = g1.out_exprs.get(id(b1)), g2.out_exprs.get(id(b2))
        if e1 != e2:
            return f"component {b1.name} (a setting that is structure, such as a gain)"
    if g1.arrays != g2.arrays:
        return "function generator breakpoints"
    return "settings that are structure (gains, time scales, modes)"


__all__ = ["BatchProgram", "BatchLoop", "run_batch", "load_batch"]

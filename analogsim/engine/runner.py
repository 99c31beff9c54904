"""Run step: RESET, OPERATE, HOLD, rep-op, on the compiled Program (component by component).

This is the reference execution path: every evaluation calls each component's ``output`` in
the compiled order and solves each algebraic loop by Newton's method. Limiting is applied to
every limited output at every evaluation (RK stages included) and every evaluation updates the
overload lamps and the peak |V| of each amplifier, so neither is missed between steps.
"""
from __future__ import annotations

import math

import numpy as np

from .. import defaults
from ..errors import RunError
from .compiler import loop_error
from .result import Overload, Printout, Result


def integration_method(patch, method=None):
    """The run's integration method: the caller's, else the patch's, else RK4 (checked)."""
    method = method or getattr(patch.run, "method", None) or "rk4"
    if method not in ("rk4", "adaptive"):
        raise RunError(f"unknown integration method {method!r} (rk4 or adaptive)",
                       file=patch.file, field="run.method")
    return method


class _Lamps:
    """Overload lamps and the scaling indicator (peak |V|) of every limited signal."""

    def __init__(self, program):
        self.slots = []
        self.limit = []
        self.owner = []
        for b in program.blocks:
            for port, slot, lim in zip(b.comp.outputs, b.out_slots, b.limits):
                if np.isfinite(lim):
                    self.slots.append(slot)
                    self.limit.append(lim * defaults.OVERLOAD_FRACTION)
                    self.owner.append((b.name, port))
        self.slots = np.array(self.slots, dtype=np.intp)
        self.limit = np.array(self.limit)
        n = len(self.slots)
        self.peak = np.zeros(n)
        self.first = np.full(n, np.nan)
        self.time_over = np.zeros(n)
        self.prev_raw = None
        # states that are amplifier outputs (integrator capacitors)
        self.state_idx, self.state_owner, self.state_lo, self.state_hi = [], [], [], []
        for b in program.blocks:
            outs = tuple(getattr(b.comp, "state_outputs", ()) or ())
            for j, (lo, hi) in enumerate(getattr(b.comp, "state_limits", ()) or ()):
                port = outs[j] if j < len(outs) else b.comp.default_output
                self.state_idx.append(b.x0 + j)
                self.state_owner.append((b.name, port))
                self.state_lo.append(lo)
                self.state_hi.append(hi)
        self.state_idx = np.array(self.state_idx, dtype=np.intp)
        self.state_lo = np.array(self.state_lo, dtype=float)
        self.state_hi = np.array(self.state_hi, dtype=float)
        m = len(self.state_idx)
        self.s_first = np.full(m, np.nan)
        self.s_over = np.zeros(m)

    def stage(self, t, raw):
        """Any evaluation (RK stage): peaks, and a lamp lit at t if a limit is exceeded."""
        a = np.abs(raw[self.slots])
        np.maximum(self.peak, a, out=self.peak)
        over = a > self.limit
        if over.any():
            new = over & np.isnan(self.first)
            self.first[new] = t

    def step(self, t0, t1, raw):
        """Step point: time over the limit, first crossing interpolated within the step."""
        a = np.abs(raw[self.slots])
        if self.prev_raw is not None:
            b = self.prev_raw
            over0, over1 = b > self.limit, a > self.limit
            h = t1 - t0
            both = over0 & over1
            self.time_over[both] += h
            up = ~over0 & over1
            if up.any():
                frac = (self.limit[up] - b[up]) / np.maximum(a[up] - b[up], 1e-300)
                tc = t0 + np.clip(frac, 0.0, 1.0) * h
                self.time_over[up] += t1 - tc
                first = self.first[up]
                self.first[up] = np.where(np.isnan(first) | (first > tc), tc, first)
            down = over0 & ~over1
            if down.any():
                frac = (b[down] - self.limit[down]) / np.maximum(b[down] - a[down], 1e-300)
                self.time_over[down] += np.clip(frac, 0.0, 1.0) * h
        self.prev_raw = a

    def state_push(self, t, x, dx, h):
        """Integrator capacitors held at the amplifier swing while their input pushes on."""
        if not len(self.state_idx):
            return
        xi, di = x[self.state_idx], dx[self.state_idx]
        pushing = ((xi >= self.state_hi) & (di > 0)) | ((xi <= self.state_lo) & (di < 0))
        if pushing.any():
            new = pushing & np.isnan(self.s_first)
            self.s_first[new] = t
            self.s_over[pushing] += h

    def report(self):
        out = {}
        for i, (name, port) in enumerate(self.owner):
            if not np.isnan(self.first[i]):
                out[(name, port)] = Overload(name, port, float(self.first[i]),
                                             float(self.time_over[i]), float(self.peak[i]))
        for i, (name, port) in enumerate(self.state_owner):
            if not np.isnan(self.s_first[i]):
                prev = out.get((name, port))
                first = float(self.s_first[i])
                over = float(self.s_over[i])
                if prev is not None:
                    first = min(first, prev.first_time)
                    over = max(over, prev.time_over)
                out[(name, port)] = Overload(name, port, first, over, float(self.state_hi[i]))
        return sorted(out.values(), key=lambda o: (o.first_time, o.component))

    def peaks(self, names):
        return {f"{n}.{p}": float(v) for (n, p), v in zip(self.owner, self.peak)}


class Program:
    """A compiled patch: the evaluation order, loop groups, slots and state layout."""

    def __init__(self, patch, blocks, groups, slot_names, nstate, graph):
        self.patch = patch
        self.blocks = blocks
        self.groups = groups
        self.slot_names = slot_names
        self.nstate = nstate
        self.graph = graph
        self.nslot = len(slot_names)
        self.slot_index = {n: i for i, n in enumerate(slot_names)}
        self.stateful = [b for b in blocks if b.nx]
        self.mode_mask = np.zeros(nstate, dtype=bool)
        for b in self.stateful:
            if b.comp.mode_controlled:
                self.mode_mask[b.xs] = True
        self._loop_jac = {}
        self._last_key = None
        for b in blocks:
            b.xslice = b.xs
            b.single = len(b.out_slots) == 1
            b.slot = int(b.out_slots[0]) if b.single else -1
            b.lim = float(b.limits[0]) if b.single else 0.0
        self.s = np.zeros(self.nslot)
        self.raw = np.zeros(self.nslot)
        self.v_ref = float(getattr(getattr(patch, "machine", None), "v_ref", defaults.V_REF))

    # -- one evaluation of every output -------------------------------------------------------
    def _eval_block(self, b, t, x, s, raw):
        out = b.comp.output(t, s[b.in_slots], x[b.xslice])
        if b.single:
            v = float(out[0])
            slot = b.slot
            raw[slot] = v
            lim = b.lim
            s[slot] = v if -lim <= v <= lim else (lim if v > 0 else -lim)
        else:
            vals = np.asarray(out, dtype=float).reshape(-1)
            raw[b.out_slots] = vals
            s[b.out_slots] = np.minimum(np.maximum(vals, -b.limits), b.limits)

    def evaluate(self, t, x):
        """Every signal at time t and state x (limited values in ``self.s``, raw in ``raw``).

        The last evaluation is remembered: RK4's first stage, the lamps' step point and the
        recorder all ask for the same (t, x) and get it once."""
        key = (t, x.tobytes())
        if key == self._last_key:
            return self.s
        s, raw = self.s, self.raw
        for g in self.groups:
            if g.loop:
                self._solve_loop(g, t, x, s, raw)
            else:
                self._eval_block(g.blocks[0], t, x, s, raw)
        self._last_key = key
        return s

    def _loop_residual(self, g, slots, z, t, x, s, raw, fixed):
        """z - G(z) for the loop members' outputs; saturated members are held at the limit.

        Newton works on the unlimited loop (a limit would zero the Jacobian and stall it);
        members whose solution lies beyond their limit are then fixed at the limit, as a real
        amplifier saturates, and the rest re-solved (an active-set iteration)."""
        s[slots] = z
        new = np.empty_like(z)
        pos = 0
        for b in g.blocks:
            vals = np.asarray(b.comp.output(t, s[b.in_slots], x[b.xslice]), dtype=float).reshape(-1)
            n = len(vals)
            raw[b.out_slots] = vals
            new[pos:pos + n] = vals
            pos += n
        new = np.where(np.isnan(fixed), new, fixed)
        return z - new

    def _solve_loop(self, g, t, x, s, raw):
        """Newton on the loop members' outputs, with the Jacobian kept between calls."""
        slots = np.concatenate([b.out_slots for b in g.blocks])
        limits = np.concatenate([b.limits for b in g.blocks])
        fixed = np.full(len(slots), np.nan)
        z = np.clip(s[slots], -limits, limits)
        for _ in range(len(slots) + 2):
            z = self._newton(g, slots, z, t, x, s, raw, fixed)
            g_raw = raw[slots].copy()  # what each member asks for, given the others
            over = np.abs(g_raw) > limits
            new_fixed = np.where(over, np.sign(g_raw) * np.where(over, limits, 0.0), np.nan)
            if np.array_equal(np.isnan(new_fixed), np.isnan(fixed)) and \
                    np.all((new_fixed == fixed) | np.isnan(fixed)):
                s[slots] = np.clip(z, -limits, limits)
                return
            fixed = new_fixed
            z = np.clip(z, -limits, limits)
        s[slots] = np.clip(z, -limits, limits)

    def _newton(self, g, slots, z, t, x, s, raw, fixed):
        key = (id(g), tuple(np.isnan(fixed)))
        r = self._loop_residual(g, slots, z, t, x, s, raw, fixed)
        jac = self._loop_jac.get(key)
        fresh = False
        n = len(z)
        for _ in range(defaults.LOOP_MAX_ITER):
            if jac is None:
                jac = np.empty((n, n))
                h = defaults.LOOP_FD_STEP * np.maximum(1.0, np.abs(z))
                for j in range(n):
                    zp = z.copy()
                    zp[j] += h[j]
                    jac[:, j] = (self._loop_residual(g, slots, zp, t, x, s, raw, fixed) - r) / h[j]
                fresh = True
                self._loop_jac[key] = jac
            try:
                dz = np.linalg.solve(jac, -r)
            except np.linalg.LinAlgError:
                dz = np.linalg.lstsq(jac, -r, rcond=None)[0]
            z = z + dz
            r_new = self._loop_residual(g, slots, z, t, x, s, raw, fixed)
            small = np.max(np.abs(dz)) <= defaults.LOOP_TOL * (1.0 + np.max(np.abs(z)))
            if small or np.max(np.abs(r_new)) <= defaults.LOOP_TOL:
                return z - r_new  # the members' own outputs at the converged point
            if not np.all(np.isfinite(r_new)):
                break
            if not fresh and np.max(np.abs(r_new)) > 0.25 * np.max(np.abs(r)):
                jac = None  # the kept Jacobian no longer contracts: take a fresh one
            fresh = False
            r = r_new
        raise loop_error(g, t, float(np.max(np.abs(r))))

    def deriv(self, t, x, hold=False):
        """dx/dt (machine seconds) at t, x; HOLD freezes the mode-controlled states."""
        s = self.evaluate(t, x)
        dx = np.zeros(self.nstate)
        for b in self.stateful:
            dx[b.xslice] = b.comp.deriv(t, s[b.in_slots], x[b.xslice])
        if hold:
            dx[self.mode_mask] = 0.0
        return dx

    def _clamp_deriv(self, x, dx, lamps):
        idx = lamps.state_idx
        if len(idx):
            xi, di = x[idx], dx[idx]
            stop = ((xi >= lamps.state_hi) & (di > 0)) | ((xi <= lamps.state_lo) & (di < 0))
            if stop.any():
                dx[idx[stop]] = 0.0
        return dx

    def _clamp_state(self, x, lamps):
        idx = lamps.state_idx
        if len(idx):
            x[idx] = np.clip(x[idx], lamps.state_lo, lamps.state_hi)
        return x

    # -- RESET ----------------------------------------------------------------------------------
    def reset(self, t=0.0, x=None):
        """RESET (IC) mode: the IC networks charge every integrator until nothing changes."""
        x = np.zeros(self.nstate) if x is None else x.copy()
        for b in self.stateful:
            if not b.comp.mode_controlled and not np.any(x[b.xs]):
                x[b.xs] = b.comp.initial_state()
        for _ in range(defaults.IC_MAX_PASSES):
            s = self.evaluate(t, x)
            new = x.copy()
            for b in self.stateful:
                # integrators take their IC; servos (which run in every mode) settle on their
                # inputs as the real ones do while the machine sits in RESET
                if b.comp.mode_controlled or getattr(b.comp, "settles_in_reset", False):
                    new[b.xs] = b.comp.reset_state(t, s[b.in_slots], x[b.xs])
            if np.allclose(new, x, rtol=0.0, atol=defaults.IC_TOL * self.v_ref):
                self.evaluate(t, new)
                return new
            x = new
        raise RunError("RESET: the integrator initial conditions did not settle (an IC network"
                       " depends on an integrator output in a loop)")

    def static_check(self, t=0.0):
        """Every output in RESET at t: the values an analog programmer computed by hand."""
        self.reset(t)
        return {name: float(self.s[i]) for i, name in enumerate(self.slot_names) if i}

    # -- stepping ---------------------------------------------------------------------------------
    def auto_step(self, x=None):
        """The fixed RK4 step: from the fastest rate of the patched circuit at its RESET state
        (spectral radius of the finite-difference Jacobian), so that h * rate stays near
        1 / RK4_STEPS_PER_TIME_CONSTANT; the components' own rate hints bound it when the
        Jacobian cannot be formed. Capped at RK4_MAX_STEP."""
        run = self.patch.run
        if getattr(run, "step", None):
            return float(run.step)
        rate = 0.0
        if self.nstate:
            x = self.reset(0.0) if x is None else x
            try:
                rate = self.spectral_radius(0.0, x)
            except Exception:  # a loop that fails here fails again, with its message, in run
                rate = max([b.comp.rate_hint() for b in self.stateful] + [0.0])
        h = defaults.RK4_MAX_STEP
        if rate > 0:
            h = min(h, 1.0 / (defaults.RK4_STEPS_PER_TIME_CONSTANT * rate))
        return h

    def spectral_radius(self, t, x):
        """Largest |eigenvalue| of d(dx/dt)/dx at (t, x), by finite differences."""
        x = np.array(x, dtype=float)  # a copy: an evaluation may reuse the caller's buffer
        f0 = np.array(self.deriv(t, x), dtype=float)
        n = len(x)
        jac = np.empty((n, n))
        for j in range(n):
            d = defaults.LOOP_FD_STEP * max(1.0, abs(x[j])) * 100.0
            d = -d if x[j] > 0 else d  # perturb away from the nearer limit
            xp = x.copy()
            xp[j] += d
            jac[:, j] = (self.deriv(t, xp) - f0) / d
        return float(np.max(np.abs(np.linalg.eigvals(jac)))) if n else 0.0

    def _check_finite(self, t, x):
        if np.all(np.isfinite(x)) and np.all(np.isfinite(self.s)):
            return
        for g in self.groups:
            for b in g.blocks:
                if not (np.all(np.isfinite(self.s[b.out_slots])) and np.all(np.isfinite(x[b.xs]))):
                    raise RunError(f"signal became NaN or infinite at t={t:.6g} s",
                                   component=b.name)
        raise RunError(f"signal became NaN or infinite at t={t:.6g} s")

    def _rk4(self, t, x, h, hold, lamps):
        def f(tt, xx, first=False):
            d = self.deriv(tt, xx, hold)
            lamps.stage(tt, self.raw)
            if first:
                lamps.state_push(tt, xx, d, h)
            return self._clamp_deriv(xx, d, lamps)
        k1 = f(t, x, True)
        k2 = f(t + h / 2, self._clamp_state(x + h / 2 * k1, lamps))
        k3 = f(t + h / 2, self._clamp_state(x + h / 2 * k2, lamps))
        k4 = f(t + h, self._clamp_state(x + h * k3, lamps))
        return self._clamp_state(x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4), lamps)

    # Dormand-Prince 5(4) tableau
    _DP_C = (0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0, 1.0)
    _DP_A = ((), (1 / 5,), (3 / 40, 9 / 40), (44 / 45, -56 / 15, 32 / 9),
             (19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729),
             (9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656),
             (35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84))
    _DP_B = (35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84, 0.0)
    _DP_E = (71 / 57600, 0.0, -71 / 16695, 71 / 1920, -17253 / 339200, 22 / 525, -1 / 40)

    def _dp_step(self, t, x, h, hold, lamps):
        ks = []
        for i in range(7):
            xi = x.copy()
            for a, k in zip(self._DP_A[i], ks):
                if a:
                    xi += h * a * k
            xi = self._clamp_state(xi, lamps)
            ti = t + self._DP_C[i] * h
            d = self.deriv(ti, xi, hold)
            lamps.stage(ti, self.raw)
            if i == 0:
                d0 = d.copy()
            ks.append(self._clamp_deriv(xi, d, lamps))
        xn = x + h * sum(b * k for b, k in zip(self._DP_B, ks))
        err = h * sum(e * k for e, k in zip(self._DP_E, ks))
        return self._clamp_state(xn, lamps), err, d0

    def _segment(self, t0, x, duration, hold, lamps, rec, method, h, watch=None):
        """Integrate one mode segment from t0 for ``duration``; record on the record grid."""
        run = self.patch.run
        interval = float(getattr(run, "record_interval", None) or defaults.RECORD_INTERVAL)
        t_end = t0 + duration
        n_rec = max(1, int(round(duration / interval)))
        grid = t0 + duration * np.arange(1, n_rec + 1) / n_rec
        t = t0
        if method == "adaptive":
            rtol = float(getattr(run, "rtol", None) or defaults.ADAPTIVE_RTOL)
            atol = float(getattr(run, "atol", None) or defaults.ADAPTIVE_ATOL)
            hh = min(h, interval)
            steps = 0
            for tg in grid:
                while t < tg - 1e-12 * max(1.0, abs(tg)):
                    hs = min(hh, tg - t)
                    xn, err, k1 = self._dp_step(t, x, hs, hold, lamps)
                    scale = atol + rtol * np.maximum(np.abs(x), np.abs(xn))
                    e = float(np.sqrt(np.mean((err / scale) ** 2))) if len(x) else 0.0
                    steps += 1
                    if steps > defaults.ADAPTIVE_MAX_STEPS:
                        raise RunError("adaptive run took too many steps; try method: rk4")
                    if e <= 1.0 or hs <= 1e-12:
                        lamps.state_push(t, x, k1, hs)
                        stop = self._advance(t, x, t + hs, xn, lamps, watch)
                        if stop is not None:
                            return stop
                        t, x = t + hs, xn
                    fac = 0.9 * (1.0 / max(e, 1e-10)) ** 0.2
                    hh = min(interval, hs * min(5.0, max(0.2, fac)))
                rec(t, x, hold)
            return t, x, False
        m = max(1, int(math.ceil(interval / h - 1e-9)))
        for tg_prev, tg in zip(np.concatenate([[t0], grid[:-1]]), grid):
            hs = (tg - tg_prev) / m
            for _ in range(m):
                xn = self._rk4(t, x, hs, hold, lamps)
                stop = self._advance(t, x, t + hs, xn, lamps, watch, hold=hold)
                if stop is not None:
                    return stop
                t, x = t + hs, xn
            t = tg
            rec(t, x, hold)
        return t_end, x, False

    def _advance(self, t0, x0, t1, x1, lamps, watch, hold=False):
        """After a step: lamps at the step point, NaN check, the HOLD-on-comparator watch."""
        self.evaluate(t1, x1)
        self._check_finite(t1, x1)
        lamps.step(t0, t1, self.raw)
        if watch is not None and self.s[watch] > 0 >= self._watch_prev:
            lo, hi = 0.0, t1 - t0  # bisect the switching instant within the step
            for _ in range(40):
                mid = 0.5 * (lo + hi)
                xm = self._rk4(t0, x0, mid, hold, lamps)
                self.evaluate(t0 + mid, xm)
                if self.s[watch] > 0:
                    hi = mid
                else:
                    lo = mid
            xs = self._rk4(t0, x0, hi, hold, lamps) if hi > 0 else x0
            self.evaluate(t0 + hi, xs)
            return t0 + hi, xs, True
        if watch is not None:
            self._watch_prev = self.s[watch]
        return None

    # -- a whole run ----------------------------------------------------------------------------
    def run(self, method=None, step=None):
        """RESET, then the mode sequence of the patch, for every rep-op cycle. -> Result."""
        patch = self.patch
        run = patch.run
        method = integration_method(patch, method)
        h = float(step) if step else self.auto_step()
        lamps = _Lamps(self)
        times, samples, cycles, modes_rec = [], [], [], []
        cycles_n = int(getattr(run, "repop_cycles", 1) or 1)
        vary = getattr(run, "repop_vary", None) or {}
        watch = None
        hold_on = getattr(run, "hold_on", None)
        if hold_on:
            comp = patch.components[hold_on]
            port = "state" if "state" in comp.outputs else comp.default_output
            watch = self.slot_index[f"{hold_on}.{port}"]
        stopped_by = None
        t = 0.0
        x = None
        for cycle in range(cycles_n):
            for key, values in vary.items():
                cname, field = key.split(".", 1)
                patch.components[cname].set_param(field, values[cycle % len(values)])
            self._loop_jac.clear()
            self._last_key = None
            x = self.reset(t, x if cycle else None)
            lamps.prev_raw = None

            def rec(tt, xx, hold, cycle=cycle):
                self.evaluate(tt, xx)
                times.append(tt)
                samples.append(self.s.copy())
                cycles.append(cycle)

            rec(t, x, False)
            lamps.stage(t, self.raw)
            lamps.step(t, t, self.raw)
            self._watch_prev = self.s[watch] if watch is not None else 0.0
            for hold, dur in self._mode_segments(run):
                if dur <= 0:
                    if hold:
                        rec(t, x, True)
                    continue
                t, x, stopped = self._segment(t, x, dur, hold, lamps, rec, method, h,
                                              watch=None if hold else watch)
                if stopped:
                    stopped_by = hold_on
                    rec(t, x, True)
                    break
        signals_arr = np.array(samples)
        tt = np.array(times)
        signals = {name: signals_arr[:, i].copy() for i, name in enumerate(self.slot_names) if i}
        beta = float(getattr(patch, "beta", 1.0) or 1.0)
        result = Result(t=tt, t_problem=tt / beta, signals=signals, overloads=lamps.report(),
                        peaks=lamps.peaks(self.slot_names), patch=patch,
                        cycle=np.array(cycles), stopped_by=stopped_by, v_ref=self.v_ref)
        result.printouts = self._printouts(result)
        self.final_state = x
        return result

    @staticmethod
    def _mode_segments(run):
        """The run's OPERATE and HOLD segments, in order: (hold, machine seconds). IC/RESET are
        the cycle start; an OPERATE without a time runs ``run.duration``, a HOLD without one
        is a single record."""
        out = []
        for mode, dur in Program._mode_items(run):
            if mode in ("IC", "RESET"):
                continue
            hold = mode == "HOLD"
            if dur is None:
                dur = float(run.duration) if not hold else 0.0
            out.append((hold, dur))
        return out

    @staticmethod
    def _mode_items(run):
        items = []
        for m in getattr(run, "modes", None) or ["IC", "OPERATE", "HOLD"]:
            if isinstance(m, dict):
                (k, v), = m.items()
                items.append((str(k).upper(), float(v)))
            else:
                items.append((str(m).upper(), None))
        return items

    def _printouts(self, result):
        spec = (getattr(self.patch, "recorders", None) or {}).get("printout")
        if not spec:
            return []
        refs = [result.ref(s) for s in spec.get("signals", [])]
        out = []
        for at in spec.get("at", ["end"]):
            if at == "end":
                tm = float(result.t[-1])
                vals = [(r, float(result.signals[r][-1])) for r in refs]
            else:
                tm = float(at)
                vals = [(r, float(np.interp(tm, result.t, result.signals[r]))) for r in refs]
            out.append(Printout(tm, vals))
        return out

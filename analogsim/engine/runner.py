"""The reference backend: the compiled Program evaluated component by component.

Every evaluation calls each component's ``output`` in the compiled order and solves each
algebraic loop with the one loop solver (``engine/newton.py``, G calling the members'
``output``); limiting is applied to every limited output at every evaluation. RESET (the IC
networks) is here too. The run itself (modes, steps, events, lamps, records) is the driver's
(``engine/driver.py``).
"""
from __future__ import annotations

import numpy as np

from .. import defaults
from ..errors import RunError
from .compiler import reset_error
from . import newton
from .driver import Driver, Lamps, _radius, auto_step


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
        self._last_key = None
        self._loops = {}  # id(loop group) -> its solver (_loop_solver)
        for b in blocks:
            b.xslice = b.xs
            b.single = len(b.out_slots) == 1
            b.slot = int(b.out_slots[0]) if b.single else -1
            b.lim = float(b.limits[0]) if b.single else 0.0
        self.s = np.zeros(self.nslot)
        self.raw = np.zeros(self.nslot)
        self.v_ref = float(getattr(getattr(patch, "machine", None), "v_ref", defaults.V_REF))
        self._lamp_slots = Lamps(self).slots

    def _loop_solver(self, g):
        """(its solver, its Loop, unknown slots, member slots, order of the members' outputs
        in ``slots``) of loop group g: the one solver (engine/newton.py), scalar flavour, built
        on the loop's first solve."""
        slots, limits, linear, nvar = newton.shape(g)
        pos = {int(v): k for k, v in enumerate(np.concatenate([b.out_slots for b in g.blocks]))}
        self._loops[id(g)] = newton.build(g, nvar, limits, linear, len(slots) - nvar) + (
            np.array(slots[:nvar], dtype=int), np.array(slots, dtype=int),
            np.array([pos[v] for v in slots], dtype=int))
        return self._loops[id(g)]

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

    def _solve_loop(self, g, t, x, s, raw):
        """The loop's solver (engine/newton.py) with G calling the members' ``output``."""
        fn, _, unknowns, slots, order = self._loops.get(id(g)) or self._loop_solver(g)

        def G(z):
            s[unknowns] = z
            vals = [np.asarray(b.comp.output(t, s[b.in_slots], x[b.xslice]),
                               dtype=float).reshape(-1) for b in g.blocks]
            return tuple(np.concatenate(vals)[order].tolist())

        raw[slots], s[slots] = fn(t, G)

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
        raise reset_error(self.program)

    def static_check(self, t=0.0):
        """Every output in RESET at t: the values an analog programmer computed by hand."""
        self.reset(t)
        return {name: float(self.s[i]) for i, name in enumerate(self.slot_names) if i}

    # -- stepping ---------------------------------------------------------------------------------
    def auto_step(self, x=None):
        """The fixed RK4 step (``driver.auto_step``): from the circuit's Jacobian at its RESET
        state (finite differences); the components' own rate hints when the Jacobian cannot
        be formed."""
        run = self.patch.run
        if getattr(run, "step", None):
            return float(run.step)
        jac = np.zeros((0, 0))
        if self.nstate:
            x = self.reset(0.0) if x is None else x
            try:
                jac = self.jacobian(0.0, x)
            except Exception:  # a loop that fails here fails again, with its message, in run
                jac = None
        return auto_step(self.stateful, jac)

    def jacobian(self, t, x):
        """d(dx/dt)/dx at (t, x), by finite differences."""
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
        return jac

    def spectral_radius(self, t, x):
        """Largest |eigenvalue| of d(dx/dt)/dx at (t, x), by finite differences."""
        return _radius(self.jacobian(t, x))

    # -- the backend protocol of the driver (engine/driver.py) -------------------------------
    def rates(self, t, x):
        """(raw values of the limited outputs, unclamped state derivatives) at (t, x)."""
        d = self.deriv(t, x)
        return self.raw[self._lamp_slots].copy(), d

    def signals(self, t, x):
        return self.evaluate(t, x)

    @property
    def program(self):
        return self

    #: the signals at a step point come with its evaluation (the driver checks them all)
    signals_free = True

    def describe(self):
        return "reference (component by component)"

    def begin_cycle(self, cycle):
        """A rep-op cycle starts: its ``vary`` settings; loop Jacobians taken afresh."""
        for key, values in (getattr(self.patch.run, "repop_vary", None) or {}).items():
            cname, field = key.split(".", 1)
            self.patch.components[cname].set_param(field, values[cycle % len(values)])
        for lp in self._loops.values():
            lp[1].clear()
        self._last_key = None

    def nan_error(self, t, x):
        """Name the first component (in evaluation order) whose output or state is not
        finite."""
        s = self.evaluate(t, x)
        for g in self.groups:
            for b in g.blocks:
                if not (np.all(np.isfinite(s[b.out_slots])) and np.all(np.isfinite(x[b.xs]))):
                    raise RunError(f"signal became NaN or infinite at t={t:.6g} s",
                                   component=b.name)
        raise RunError(f"signal became NaN or infinite at t={t:.6g} s")

    def run(self, method=None, step=None, budget=None):
        """RESET, then the mode sequence of the patch, for every rep-op cycle. -> Result.
        ``budget``: see ``Driver.run``."""
        return Driver(self).run(method, step, budget)

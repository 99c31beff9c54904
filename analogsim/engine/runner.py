"""The reference backend: the compiled Program evaluated component by component, and what
every backend shares (``Backend``).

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
from .driver import Driver, Lamps, auto_step


class Backend:
    """What every backend shares around its evaluation (``signals``, ``deriv`` and one RESET
    pass ``_reset_pass``): RESET, rep-op settings, the automatic step, naming a NaN, the run.
    With a batch (``N`` cases, ``patches``/``programs`` one per case) states carry a trailing
    axis: x has shape (n, N)."""

    N = None  # cases of a batch (None: one case, no batch axis)
    _drv = None
    #: the signals at a step point come with its evaluation (the driver checks them all)
    signals_free = False

    def kernel(self):
        """The generated scalar steps (``compiled._Kernel``), or None: the driver's own."""

    def interval_kernel(self, hold):
        """Whole record intervals in generated code (``Driver.segment``), or None."""

    def _build(self):
        """Take the components' current settings (the generated backends regenerate)."""

    def reset(self, t=0.0, x=None):
        """RESET (IC) mode: the IC networks charge every integrator until nothing changes
        (every case of a batch on its own: a case keeps the pass it settled in)."""
        n, N = self.nstate, self.N or 1
        shape = (n,) if self.N is None else (n, N)
        x = np.zeros((n, N)) if x is None else np.array(x, dtype=float).reshape(n, N)
        for c, prog in enumerate(self.programs):
            for b in prog.stateful:
                if not b.comp.mode_controlled and not x[b.xs, c].any():
                    x[b.xs, c] = b.comp.initial_state()
        atol = defaults.IC_TOL * self.v_ref
        cases, done = x.T.tolist(), [False] * N  # a case keeps the pass it settled in
        for _ in range(defaults.IC_MAX_PASSES):
            new = self._reset_pass(t, x.reshape(shape))  # an array, (n,) or (n, N)
            for c, v in enumerate(new.reshape(n, N).T.tolist()):
                if not done[c]:
                    done[c] = all(abs(a - b) <= atol for a, b in zip(v, cases[c]))
                    cases[c] = v
            x = np.array(cases, dtype=float).T  # (N, n) read as (n, N)
            if all(done):
                return np.ascontiguousarray(x).reshape(shape)
        raise reset_error(self.program)

    def static_check(self, t=0.0):
        """Every output in RESET at t: the values an analog programmer computed by hand."""
        s = self.signals(t, self.reset(t))
        return {name: float(s[i]) for i, name in enumerate(self.slot_names) if i}

    def begin_cycle(self, cycle):
        """A rep-op cycle starts: its ``vary`` settings; loop Jacobians taken afresh."""
        for p in self.patches:
            for key, values in (getattr(p.run, "repop_vary", None) or {}).items():
                cname, fld = key.split(".", 1)
                p.components[cname].set_param(fld, values[cycle % len(values)])
        self._build()
        for lp in self.loops:
            lp.clear()

    def auto_step(self):
        """The fixed RK4 step of every case (``driver.auto_step``): its own ``run.step``, else
        from the circuit's Jacobian at its RESET state (finite differences); the components'
        own rate hints when the Jacobian cannot be formed. An array of N with a batch."""
        n, N = self.nstate, self.N or 1
        given = [getattr(p.run, "step", None) for p in self.patches]
        jac = np.zeros((n, n, N))
        if n and not all(given):
            x = self.reset(0.0)
            try:
                jac = self.jacobian(0.0, x).reshape(n, n, N)
            except Exception:  # noqa: BLE001  (a loop that fails here fails again in run)
                jac = None
        steps = [float(given[c]) if given[c] else
                 auto_step(prog.stateful, None if jac is None else jac[:, :, c])
                 for c, prog in enumerate(self.programs)]
        return steps[0] if self.N is None else np.array(steps)

    def jacobian(self, t, x):
        """d(dx/dt)/dx at (t, x), by finite differences: (n, n), or (n, n, N) with a batch."""
        x = np.array(x, dtype=float)  # a copy: an evaluation may reuse the caller's buffer
        f0 = np.array(self.deriv(t, x), dtype=float)
        jac = np.empty((len(x),) + x.shape)
        d = defaults.LOOP_FD_STEP * np.maximum(1.0, np.abs(x)) * 100.0
        d = np.where(x > 0, -d, d)  # perturb away from the nearer limit
        for j in range(len(x)):
            xp = x.copy()
            xp[j] += d[j]
            jac[:, j] = (self.deriv(t, xp) - f0) / d[j]
        return jac

    def nan_error(self, t, x):
        """Name the first component (in evaluation order, of the first such case) whose
        output or state is not finite."""
        N = self.N or 1
        x = np.asarray(x, dtype=float)
        s = np.asarray(self.signals(t, x), dtype=float).reshape(self.nslot, N)
        xs = x.reshape(self.nstate, N)
        tt = np.broadcast_to(np.asarray(t, dtype=float), (N,))
        case = "" if self.N is None else " (batch case {})"
        for c in range(N):
            for g in self.groups:
                for b in g.blocks:
                    if not (np.all(np.isfinite(s[b.out_slots, c])) and
                            np.all(np.isfinite(xs[b.xs, c]))):
                        raise RunError(f"signal became NaN or infinite at t={tt[c]:.6g} s"
                                       + case.format(c + 1), component=b.name)
        raise RunError(f"signal became NaN or infinite at t={float(np.max(tt)):.6g} s")

    # -- a whole run, or one made period by period (the mooring commands) ------------------
    def _driver(self):
        if self._drv is None:
            self._drv = Driver(self)
        return self._drv

    def run(self, method=None, step=None, budget=None):
        """RESET, then the mode sequence of the patch, for every rep-op cycle. -> Result
        (one per case with a batch). ``budget``: see ``Driver.run``."""
        self._build()
        return self._driver().run(method, step, budget)

    def start(self):
        """RESET at t = 0 and its record: -> (x, lamps, rec) for :meth:`advance`."""
        self._build()
        return self._driver().start()

    def advance(self, t, x, duration, lamps, rec, h):
        """OPERATE from (t, x) for ``duration`` machine seconds, RK4 step h, recording into
        rec. -> (t, x); a NaN names the first component."""
        return self._driver().advance(t, np.asarray(x, dtype=float), duration, lamps, rec, h)

    def finish(self, lamps, rec):
        """The Result of a run made with :meth:`start` and :meth:`advance`."""
        return self._driver().finish(lamps, rec)


class Program(Backend):
    """A compiled patch: the evaluation order, loop groups, slots and state layout."""

    def __init__(self, patch, blocks, groups, slot_names, nstate, graph):
        self.patch = patch
        self.patches, self.programs = [patch], [self]
        self.blocks = blocks
        self.groups = groups
        self.slot_names = slot_names
        self.nstate = nstate
        self.graph = graph
        self.nslot = len(slot_names)
        self.slot_index = {n: i for i, n in enumerate(slot_names)}
        self.stateful = [b for b in blocks if b.nx]
        self._last_key = None
        self._loops = {}  # id(loop group) -> its solver (_loop_solver)
        for b in blocks:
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

    @property
    def loops(self):
        return [lp[1] for lp in self._loops.values()]

    def _build(self):
        self._last_key = None  # new settings: the remembered evaluation is stale

    # -- one evaluation of every output -------------------------------------------------------
    def _eval_block(self, b, t, x, s, raw):
        out = b.comp.output(t, s[b.in_slots], x[b.xs])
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

    signals = evaluate

    def _solve_loop(self, g, t, x, s, raw):
        """The loop's solver (engine/newton.py) with G calling the members' ``output``."""
        fn, _, unknowns, slots, order = self._loops.get(id(g)) or self._loop_solver(g)

        def G(z):
            s[unknowns] = z
            vals = [np.asarray(b.comp.output(t, s[b.in_slots], x[b.xs]),
                               dtype=float).reshape(-1) for b in g.blocks]
            return tuple(np.concatenate(vals)[order].tolist())

        raw[slots], s[slots] = fn(t, G)

    def deriv(self, t, x):
        """dx/dt (machine seconds) at t, x."""
        s = self.evaluate(t, x)
        dx = np.zeros(self.nstate)
        for b in self.stateful:
            dx[b.xs] = b.comp.deriv(t, s[b.in_slots], x[b.xs])
        return dx

    def _reset_pass(self, t, x):
        s = self.evaluate(t, x)
        new = x.copy()
        for b in self.stateful:
            # integrators take their IC; servos (which run in every mode) settle on their
            # inputs as the real ones do while the machine sits in RESET
            if b.comp.mode_controlled or getattr(b.comp, "settles_in_reset", False):
                new[b.xs] = b.comp.reset_state(t, s[b.in_slots], x[b.xs])
        return new

    # -- the backend protocol of the driver (engine/driver.py) -------------------------------
    def rates(self, t, x):
        """(raw values of the limited outputs, unclamped state derivatives) at (t, x)."""
        d = self.deriv(t, x)
        return self.raw[self._lamp_slots].copy(), d

    @property
    def program(self):
        return self

    signals_free = True

    def describe(self):
        return "reference (component by component)"

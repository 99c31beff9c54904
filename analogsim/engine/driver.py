"""The one driver: RESET, OPERATE, HOLD, rep-op, steps, record grid, events, lamps, results.

Every execution path of the engine (the reference ``runner.Program``, the generated scalar
program ``compiled.FastProgram``, its matrix form ``vector.VectorPath`` and the batch program
``batch.BatchProgram``) is a *backend*: it only evaluates the patched circuit at a given time
and state. This module owns everything else, once:

* the integration methods, as Butcher tableaux held as data (:data:`RK4`, :data:`DP54`);
* step control: fixed steps (an integer number per record interval) or adaptive steps
  (Dormand-Prince 5(4) error estimate) landing on the record grid;
* events: each comparator's relay is a discrete state of the program (its state variable
  holds +1 or -1 and has no derivative). After every accepted step the relays' switching
  functions are checked; a sign change against the relay's position is located in time
  (regula falsi with the Illinois modification, bracketed, to ``defaults.EVENT_TIME_TOL``)
  by re-taking the step from its start to trial lengths, the state is advanced to the
  instant and the relay thrown there; the step then restarts from the event. A rejected
  adaptive trial step or a loop iterate never moves a relay, so a hysteresis made by positive
  feedback is exact. A relay whose switching function is exactly zero keeps its position;
  a relay thrown back within ``defaults.RELAY_CHATTER_TIME`` of its last throw is chattering
  (a sliding mode: dry friction at rest, a comparator held on its switching point): it is held
  in the sliding mode, its position the duty-cycle average that keeps the switching function
  on zero (see :meth:`Driver._slide`), until that average leaves [-1, 1];
* ``hold_on``: the comparator's relay thrown to +1 at a located event puts the machine in HOLD;
* overload lamps (:class:`Lamps`, optionally with a trailing batch axis), records, results.

The backend protocol is ``runner.Backend`` (x: states, shape (n,) or (n, N) with a batch
axis): ``reset``, ``rates(t, x) -> (raw, dx)`` (the raw values of the limited outputs in lamp
order and the unclamped state derivatives), ``signals(t, x)`` (every slot, limited),
``auto_step``, ``begin_cycle``, ``nan_error`` (raises, naming the first component).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import defaults
from ..errors import RunError
from .codegen import has_template
from .result import Overload, Printout, Result


# =============================================================================================
# integration methods as data
# =============================================================================================
@dataclass(frozen=True)
class Tableau:
    """An explicit Runge-Kutta method: nodes c, coefficients a (lower triangle), weights b and,
    for an embedded pair, the error weights e (b minus the lower order's weights)."""

    name: str
    c: tuple
    a: tuple
    b: tuple
    e: tuple | None = None
    order: int = 4

    def arrays(self):
        """(A, b, c) as arrays: the coefficients square (zero above the diagonal), weights
        and nodes (the native kernel's form)."""
        A = np.zeros((len(self.c), len(self.c)))
        for i, row in enumerate(self.a):
            A[i, :len(row)] = row
        return A, np.array(self.b, dtype=float), np.array(self.c, dtype=float)


RK4 = Tableau("rk4", (0.0, 0.5, 0.5, 1.0), ((), (0.5,), (0.0, 0.5), (0.0, 0.0, 1.0)),
              (1 / 6, 1 / 3, 1 / 3, 1 / 6))

DP54 = Tableau(
    "adaptive", (0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0, 1.0),
    ((), (1 / 5,), (3 / 40, 9 / 40), (44 / 45, -56 / 15, 32 / 9),
     (19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729),
     (9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656),
     (35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84)),
    (35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84, 0.0),
    (71 / 57600, 0.0, -71 / 16695, 71 / 1920, -17253 / 339200, 22 / 525, -1 / 40), order=5)

METHODS = {"rk4": RK4, "adaptive": DP54}


def integration_method(patch, method=None):
    """The run's integration method: the caller's, else the patch's, else RK4 (checked)."""
    method = method or getattr(patch.run, "method", None) or "rk4"
    if method not in METHODS:
        raise RunError(f"unknown integration method {method!r} (rk4 or adaptive)",
                       file=patch.file, field="run.method")
    return method


def settling(blocks):
    """{global state index: rate} of the states the components declare self-settling
    (``settling_rates()``: (local index, 1/s) pairs): a state that follows its inputs on its
    own, stably, at a known rate at most (a servo shaft: wn; an amplifier's overload recovery:
    1/windup time)."""
    out = {}
    for b in blocks:
        rates = getattr(b.comp, "settling_rates", None)
        if b.nx and rates is not None:
            out.update((b.x0 + int(j), float(r)) for j, r in rates())
    return out


def auto_step(blocks, jac=None):
    """The automatic fixed RK4 step of a circuit whose stateful blocks are ``blocks``, from its
    Jacobian ``jac`` at RESET (None: from the components' rate hints).

    Accuracy on the slow modes: h * rate <= 1 / RK4_STEPS_PER_TIME_CONSTANT, the rate the
    spectral radius of the slow subsystem with the self-settling states (``settling``) slaved
    to their inputs (the Schur complement J_ss - J_sf J_ff^-1 J_fs: the circuit as if its
    servos were ideal). Stability on every mode: h * max(spectral radius of the whole
    Jacobian, the declared settling rates) <= RK4_STABILITY_RADIUS / RK4_FAST_STATE_MARGIN.
    Without self-settling states the rule is the first alone. Then RK4_STEP_SLACK longer, capped
    at RK4_MAX_STEP."""
    fast_rate = settling(blocks)
    fast = np.array(sorted(fast_rate), dtype=np.intp)
    if jac is None:  # a block whose states all settle on their own hints at their rate
        slow_rate = max([float(b.comp.rate_hint()) for b in blocks
                         if not set(range(b.x0, b.x0 + b.nx)) <= set(fast_rate)] + [0.0])
        all_rate = slow_rate
    else:
        jac = np.asarray(jac, dtype=float)
        slow = np.setdiff1d(np.arange(len(jac)), fast)
        red = jac[np.ix_(slow, slow)]
        if len(fast) and len(slow):
            slaved = np.linalg.lstsq(jac[np.ix_(fast, fast)], jac[np.ix_(fast, slow)],
                                     rcond=None)[0]
            red = red - jac[np.ix_(slow, fast)] @ slaved
        slow_rate, all_rate = _radius(red), _radius(jac)
    h = math.inf
    if slow_rate > 0:
        h = 1.0 / (defaults.RK4_STEPS_PER_TIME_CONSTANT * slow_rate)
    all_rate = max([all_rate] + list(fast_rate.values()))
    if len(fast) and all_rate > 0:
        h = min(h, defaults.RK4_STABILITY_RADIUS / (defaults.RK4_FAST_STATE_MARGIN * all_rate))
    return min(defaults.RK4_MAX_STEP, h * (1.0 + defaults.RK4_STEP_SLACK))


def _radius(m):
    """Spectral radius of a square matrix (0 when empty)."""
    return float(np.max(np.abs(np.linalg.eigvals(m)))) if len(m) else 0.0


def mode_segments(run):
    """The run's OPERATE and HOLD segments, in order: (hold, machine seconds). IC/RESET are
    the cycle start; an OPERATE without a time runs ``run.duration``, a HOLD without one is a
    single record."""
    out = []
    for m in getattr(run, "modes", None) or ["IC", "OPERATE", "HOLD"]:
        if isinstance(m, dict):
            (mode, dur), = m.items()
            mode, dur = str(mode).upper(), float(dur)
        else:
            mode, dur = str(m).upper(), None
        if mode in ("IC", "RESET"):
            continue
        hold = mode == "HOLD"
        if dur is None:
            dur = float(run.duration) if not hold else 0.0
        out.append((hold, dur))
    return out


def printouts(patch, result):
    """The typewriter read-outs the patch asks for, from a finished Result."""
    spec = (getattr(patch, "recorders", None) or {}).get("printout")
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


# =============================================================================================
# overload lamps (one record; optional trailing batch axis)
# =============================================================================================
def lamp_step(a, b, lim, t0, t1, over, first):
    """One limited output's lamp over a step t0..t1 (|raw| b before, a after): the time over
    the limit, the first crossing interpolated within the step. -> (over, first)."""
    h = t1 - t0
    o0, o1 = b > lim, a > lim
    if o0 and o1:
        over += h
    elif o1:
        tc = t0 + min(max((lim - b) / max(a - b, 1e-300), 0.0), 1.0) * h
        over += t1 - tc
        if first != first or first > tc:
            first = tc
    elif o0:
        over += min(max((b - lim) / max(b - a, 1e-300), 0.0), 1.0) * h
    return over, first


class Lamps:
    """Overload lamps and the scaling indicator (peak |V|) of every limited signal.

    ``stage`` sees every evaluation (each RK stage): peaks, and a lamp lit at t when a limit
    is exceeded. ``step`` at step points: the time over the limit, the first crossing
    interpolated within the step. ``state_push``: an integrator capacitor held at the
    amplifier swing while its input pushes on. With ``N`` every array has a trailing axis of
    N cases and times may be arrays of N."""

    def __init__(self, program, N=None):
        slots, limit, self.owner = [], [], []
        for b in program.blocks:
            for port, slot, lim in zip(b.comp.outputs, b.out_slots, b.limits):
                if np.isfinite(lim):
                    slots.append(slot)
                    limit.append(lim * defaults.OVERLOAD_FRACTION)
                    self.owner.append((b.name, port))
        self.slots = np.array(slots, dtype=np.intp)
        sidx, self.state_owner, slo, shi = [], [], [], []
        for b in program.blocks:
            outs = tuple(getattr(b.comp, "state_outputs", ()) or ())
            for j, (lo, hi) in enumerate(getattr(b.comp, "state_limits", ()) or ()):
                sidx.append(b.x0 + j)
                self.state_owner.append((b.name, outs[j] if j < len(outs)
                                         else b.comp.default_output))
                slo.append(lo)
                shi.append(hi)
        self.state_idx = np.array(sidx, dtype=np.intp)
        col = (-1,) if N is None else (-1, 1)  # limits as columns with a batch axis
        self.limit, self.state_lo, self.state_hi = (np.array(a, dtype=float).reshape(col)
                                                    for a in (limit, slo, shi))
        tail = () if N is None else (N,)
        n, m = len(self.slots), len(self.state_idx)
        self.peak = np.zeros((n,) + tail)
        self.first = np.full((n,) + tail, np.nan)
        self.time_over = np.zeros((n,) + tail)
        self.s_first = np.full((m,) + tail, np.nan)
        self.s_over = np.zeros((m,) + tail)
        self.prev = np.zeros((n,) + tail)  # |raw| at the last step point
        self.lmin = float(np.min(self.limit)) if n else math.inf
        # every state limited alike (+-h): one reduction tells whether all lie strictly inside
        lo, hi = np.ravel(self.state_lo), np.ravel(self.state_hi)
        self.box = float(hi[0]) if m and m == program.nstate and \
            np.array_equal(self.state_idx, np.arange(m)) and np.all(hi == hi[0]) and \
            np.all(lo == -hi[0]) else None

    def inside(self, x):
        """Every limited state strictly inside its limits (nothing to clamp, stop or lamp)."""
        if not len(self.state_idx):
            return True
        return self.box is not None and bool(np.abs(x).max() < self.box)

    def stage(self, t, raw):
        if not len(self.slots):
            return
        a = np.abs(raw)
        np.maximum(self.peak, a, out=self.peak)
        if a.max() > self.lmin:
            over = a > self.limit
            self.first = np.where(over & np.isnan(self.first), t, self.first)

    def step(self, t0, t1, raw):
        if not len(self.slots):
            return
        a = np.abs(raw)
        b = self.prev
        self.prev = a
        near = (b > self.limit) | (a > self.limit)
        if not near.any():
            return
        lim = np.broadcast_to(self.limit, a.shape)
        t0s = np.broadcast_to(t0, a.shape)
        t1s = np.broadcast_to(t1, a.shape)
        for i in zip(*np.nonzero(near)):
            self.time_over[i], self.first[i] = lamp_step(
                float(a[i]), float(b[i]), float(lim[i]), float(t0s[i]), float(t1s[i]),
                float(self.time_over[i]), float(self.first[i]))

    def _pushing(self, x, dx):
        """The limited states at a limit whose rates push on beyond it."""
        xi, di = x[self.state_idx], dx[self.state_idx]
        return ((xi >= self.state_hi) & (di > 0)) | ((xi <= self.state_lo) & (di < 0))

    def state_push(self, t, x, dx, h):
        if self.inside(x):
            return
        pushing = self._pushing(x, dx)
        if pushing.any():
            self.s_first = np.where(pushing & np.isnan(self.s_first), t, self.s_first)
            self.s_over = self.s_over + np.where(pushing, h, 0.0)

    def clamp_state(self, x):
        if not self.inside(x):
            x[self.state_idx] = np.clip(x[self.state_idx], self.state_lo, self.state_hi)
        return x

    def clamp_deriv(self, x, dx):
        if not self.inside(x):
            stop = self._pushing(x, dx)
            if stop.any():
                dx[self.state_idx] = np.where(stop, 0.0, dx[self.state_idx])
        return dx

    def __iter__(self):
        """The record's rows, in the order the generated steps (stepgen) and the native
        intervals read them: peak, first time, time over, |raw| at the last step point of
        every limited output, first time and time over of every limited state."""
        return iter((self.peak, self.first, self.time_over, self.prev, self.s_first,
                     self.s_over))

    def lists(self):
        """The rows as lists of floats (what the generated code computes fastest on)."""
        return [a.tolist() for a in self]

    def absorb(self, L):
        """The rows back from ``lists`` (or a snapshot)."""
        for a, v in zip(self, L):
            a[...] = v

    @staticmethod
    def _case(a, c):
        return a if c is None else a[:, c]

    def report(self, c=None):
        """The lit lamps (of batch case c), sorted by first time."""
        first, over, peak, sf, so = (self._case(a, c) for a in (
            self.first, self.time_over, self.peak, self.s_first, self.s_over))
        hi = self.state_hi.reshape(-1)
        out = {}
        for i, (name, port) in enumerate(self.owner):
            if not np.isnan(first[i]):
                out[(name, port)] = Overload(name, port, float(first[i]), float(over[i]),
                                             float(peak[i]))
        for i, (name, port) in enumerate(self.state_owner):
            if not np.isnan(sf[i]):
                prev = out.get((name, port))
                f, o = float(sf[i]), float(so[i])
                if prev is not None:
                    f, o = min(f, prev.first_time), max(o, prev.time_over)
                out[(name, port)] = Overload(name, port, f, o, float(hi[i]))
        return sorted(out.values(), key=lambda o: (o.first_time, o.component))

    def peaks(self, c=None):
        return {f"{n}.{p}": float(v) for (n, p), v in zip(self.owner, self._case(self.peak, c))}


def has_kinks(comp):
    """The component declares corners of its own output (``kinks``, component.py)."""
    return getattr(comp, "kinks", None) is not None and has_template(comp, "kinks", "output")


def has_events(program):
    """Relays to throw or corners to locate: the run needs the driver's event path."""
    return any(getattr(b.comp, "relay_states", ()) or has_kinks(b.comp) for b in program.blocks)


def _snapshot(L):
    """A copy of the lamp record's rows (``Lamps`` or its ``lists``)."""
    return [v.copy() for v in L]


def _restore(L, snap):
    for v, old in zip(L, snap):
        v[:] = old


# =============================================================================================
# the driver
# =============================================================================================
class Driver:
    """Runs a backend through the patch's run section; see the module notes."""

    def __init__(self, backend):
        self.be = backend
        prog = backend.program
        self.program = prog
        self.patch = prog.patch
        self.N = backend.N
        self.mode_mask = np.zeros(prog.nstate, dtype=bool)
        self.relays = []  # (block, global state indices of its relays)
        for b in prog.blocks:
            if b.nx and b.comp.mode_controlled:
                self.mode_mask[b.xs] = True
            rs = tuple(getattr(b.comp, "relay_states", ()) or ())
            if rs:
                self.relays.append((b, np.array([b.x0 + j for j in rs], dtype=np.intp)))
        self.relay_idx = np.concatenate([r for _, r in self.relays]) if self.relays else \
            np.zeros(0, dtype=np.intp)
        self.hold_on = getattr(self.patch.run, "hold_on", None)
        self.hold_relay = next((int(idx[0]) for b, idx in self.relays if b.name == self.hold_on),
                               None)
        # electronic mode control: integrators re-set from their IC network when the relay
        # driving their mc input is thrown into a RESET level: (block, relay k, levels)
        self.mode_resets = []
        owner = {int(b.out_slots[list(b.comp.outputs).index("state")]): k
                 for k, (b, _) in enumerate(self.relays) if "state" in b.comp.outputs}
        for b in prog.blocks:
            levels = getattr(b.comp, "reset_levels", ())
            if levels:
                k = owner[int(b.in_slots[b.comp.index["mc"]])]
                self.mode_resets.append((b, k, levels))
        # corners located like throws (limiters, function generators), without a throw
        self.kinked = [b for b in prog.blocks if has_kinks(b.comp)]
        self.events = bool(self.relays or self.kinked)
        self.limits = Lamps(prog, self.N)  # the limits the steps clamp to
        if self.N is not None:  # HOLD's mask as a column: every case alike
            self.mode_mask = self.mode_mask[:, None]
        self.signals_free = backend.signals_free
        if self.events and self.N is not None:
            raise RunError("a batch cannot locate comparator events case by case; run the "
                           "cases one by one")

    # -- stepping (numpy; the generated scalar program writes the same step out: stepgen) --
    def _f(self, t, x, hold, lamps=None):
        """(raw limited outputs, rates) at (t, x), HOLD freezing the mode-controlled states;
        the lamps see the evaluation when given."""
        raw, dx = self.be.rates(t, x)
        if hold:
            dx = np.where(self.mode_mask, 0.0, dx)
        if lamps is not None:
            lamps.stage(t, raw)
        return raw, dx

    def _step(self, tab, t, x, h, hold, k0, lamps):
        """One step of the tableau from (t, x), step h, given k0 = (raw, rates) at (t, x).
        -> (x_new, error estimate or None). ``lamps`` None: a trial (event location)."""
        lim = self.limits
        raw0, d0 = k0
        if lamps is not None:
            lamps.stage(t, raw0)
            lamps.state_push(t, x, d0, h)
        ks = [d0 if lim.inside(x) else lim.clamp_deriv(x, d0.copy())]
        for i in range(1, len(tab.c)):
            xi = None
            for a, k in zip(tab.a[i], ks):
                if a:
                    if xi is None:
                        xi = x + (h * a) * k
                    else:
                        xi += (h * a) * k
            inside = lim.inside(xi)
            if not inside:
                lim.clamp_state(xi)
            _, d = self._f(t + tab.c[i] * h, xi, hold, lamps)
            ks.append(d if inside else lim.clamp_deriv(xi, d.copy()))
        xn = x.copy()
        for bw, k in zip(tab.b, ks):
            if bw:
                xn += (h * bw) * k
        lim.clamp_state(xn)
        err = None if tab.e is None else sum((h * e) * k for e, k in zip(tab.e, ks) if e)
        return xn, err

    def _post(self, t0, t1, x, hold, lamps):
        """The step point t1: ((raw, rates) there, signals or None, all finite); the lamps'
        step from t0 when lamps are given."""
        k = self._f(t1, x, hold)
        s = self.be.signals(t1, x) if self.signals_free else None
        ok = bool(np.all(np.isfinite(x)) and np.all(np.isfinite(k[0])) and
                  (s is None or np.all(np.isfinite(s))))
        if lamps is not None:
            lamps.step(t0, t1, k[0])
        return k, s, ok

    @staticmethod
    def _error(x, xn, err, rtol, atol):
        """The RMS of the error estimate in units of the tolerance."""
        x, xn, err = np.asarray(x), np.asarray(xn), np.asarray(err)
        if not len(x):
            return 0.0
        scale = atol + rtol * np.maximum(np.abs(x), np.abs(xn))
        return float(np.sqrt(np.mean((err / scale) ** 2)))

    # -- events ----------------------------------------------------------------------------
    def _switching(self, t, x, s, kinks=False):
        """Each relay's switching function (``kinks``: each corner's) at (t, x), given the
        signals s there."""
        return np.concatenate([np.atleast_1d(np.asarray(
            b.comp.kinks(t, s[b.in_slots], x[b.xs]) if kinks else
            b.comp.switching(t, s[b.in_slots], x[b.xs]), dtype=float))
            for b in (self.kinked if kinks else [b for b, _ in self.relays])])

    def _pending(self, t, x, s):
        """Signed distance of each relay from switching: > 0 where its position disagrees
        with its switching function (a throw is due), else <= 0, sliding relays never; then
        of each corner: > 0 where it has been crossed since the step's start."""
        x, s = np.asarray(x, dtype=float), np.asarray(s, dtype=float)
        d = np.zeros(0)
        if self.relays:
            g = self._switching(t, x, s)
            d = np.where(x[self.relay_idx] > 0, -g, g)
            d[self.sliding] = -1.0
        if self.kinked:
            d = np.concatenate([d, -self._switching(t, x, s, True) * self.kink_sign])
        return d

    def _corners(self, t, x, s):
        """The side of every corner at a step point (0: on it), for the next step's check;
        s: the signals there (None: evaluated here)."""
        if self.kinked:
            s = self.be.signals(t, x) if s is None else s
            self.kink_sign = np.sign(self._switching(t, np.asarray(x, dtype=float),
                                                     np.asarray(s, dtype=float), True))

    def _locate(self, tab, step, t0, x0, h, hold, k0, dend):
        """The instant within (t0, t0 + h] where a relay's throw first falls due ->
        (theta h, pending distances there). Regula falsi (Illinois) on the largest pending
        distance, bracketed, to EVENT_TIME_TOL; each trial re-takes the step from t0."""
        def dist(th):
            xs, _ = step(tab, t0, x0, th, hold, k0, None)
            return self._pending(t0 + th, xs, self.be.signals(t0 + th, xs))
        lo, hi = 0.0, h
        dlo, dhi = self._pending(t0, x0, self.be.signals(t0, x0)), dend
        j = int(np.argmax(dhi))
        flo, fhi = float(dlo[j]), float(dhi[j])
        side = 0
        tol = defaults.EVENT_TIME_TOL * max(1.0, abs(t0))
        while hi - lo > tol:
            if fhi > flo and flo <= 0.0:
                mid = lo + (hi - lo) * (-flo) / (fhi - flo)
                mid = min(max(mid, lo + 0.01 * (hi - lo)), hi - 0.01 * (hi - lo))
            else:
                mid = 0.5 * (lo + hi)
            dm = dist(mid)
            if dm.max() > 0.0:
                hi, dhi = mid, dm
                j = int(np.argmax(dm))
                fhi, flo = float(dm[j]), float(dlo[j]) * (0.5 if side == 1 else 1.0)
                side = 1
            else:
                lo, dlo = mid, dm
                flo = float(dm[j])
                fhi *= 0.5 if side == -1 else 1.0
                side = -1
        return hi, dhi

    def _event(self, tab, step, post, L, t, x, h, hold, k0, due):
        """A throw fell due within the step from t: step to its instant, throw the relays
        due there. -> (t_event, x, (raw, rates) after the throw, stopped by hold_on)."""
        th, due = self._locate(tab, step, t, x, h, hold, k0, due)
        xe, _ = step(tab, t, x, th, hold, k0, L)
        te = t + th
        _, _, ok = post(t, te, xe, hold, L)
        if not ok:
            self.be.nan_error(te, xe)
        xa = np.array(xe, dtype=float)
        stop = False
        if self.hold_relay is not None and not hold:
            k = int(np.flatnonzero(self.relay_idx == self.hold_relay)[0])
            stop = bool(due[k] > 0 and xa[self.hold_relay] < 0)
        if self.relays:
            self._throw(te, xa, due[:len(self.relay_idx)] > 0)
        xe = self._conv(xa)
        k0, s, _ = post(te, te, xe, hold, L)  # a lamp lit by the throw lights at te
        self._corners(te, xe, s)
        return te, xe, k0, stop

    def _throw(self, t, x, due):
        """Throw the relays whose throws are due at (t, x); note chattering ones. An
        integrator under mode control whose relay is thrown into a RESET level is charged
        from its IC network as it reads at t, before the throw."""
        if self.mode_resets:
            s = np.array(self.be.signals(t, x), dtype=float)
            for b, k, levels in self.mode_resets:
                if due[k] and (x[self.relay_idx[k]] < 0) in levels:  # thrown high / low
                    x[b.xs] = np.asarray(b.comp.reset_state(t, s[b.in_slots], x[b.xs]),
                                         dtype=float).reshape(-1)
        for k in np.flatnonzero(due):
            j = self.relay_idx[k]
            if t - self.last_throw[k] < defaults.RELAY_CHATTER_TIME:
                self.sliding[k] = True
            x[j] = -1.0 if x[j] > 0 else 1.0
            self.last_throw[k] = t
        if self.sliding.any():
            self._slide(t, x)

    def _slide(self, t, x):
        """A chattering relay held in its sliding mode: its position q in [-1, 1] (the output
        b + (a - b)(q + 1)/2, the duty-cycle average of a relay chattering fast) is set so that
        its switching function g stays on zero: dg/dt + g / tau = 0 (tau = RELAY_SLIDE_STEPS
        steps), dg/dt taken along the circuit's flow at q = +1 and q = -1 (g is affine in q
        when the circuit is). When the average leaves [-1, 1] the relay leaves the sliding mode
        at that end."""
        be = self.be
        dt = defaults.RELAY_SLIDE_PROBE
        for k in np.flatnonzero(self.sliding):
            j = self.relay_idx[k]
            rate, now = [], []
            for q in (1.0, -1.0):
                xq = x.copy()
                xq[j] = q
                _, d = be.rates(t, xq)
                x1 = xq + dt * d
                g0 = self._switching(t, xq, be.signals(t, xq))[k]
                g1 = self._switching(t + dt, x1, be.signals(t + dt, x1))[k]
                rate.append((g1 - g0) / dt)
                now.append(g0)
            gp, gm = rate
            target = -0.5 * (now[0] + now[1]) / (defaults.RELAY_SLIDE_STEPS * self._h)
            if gm == gp:  # the relay does not steer its own switching function: no sliding
                q = 1.0 if gp > 0 else (-1.0 if gp < 0 else x[j])
            else:
                q = 1.0 - 2.0 * (target - gp) / (gm - gp)
            if not -1.0 < q < 1.0:
                self.sliding[k] = False
                q = 1.0 if not q <= -1.0 else -1.0
            x[j] = q

    # -- one mode segment ------------------------------------------------------------------
    def segment(self, t0, x, duration, hold, lamps, rec, method, h):
        """Integrate one mode segment from t0 for ``duration`` and record on its grid.
        -> (t, x, stopped): stopped when the hold_on relay put the machine in HOLD."""
        run = self.patch.run
        interval = float(getattr(run, "record_interval", None) or defaults.RECORD_INTERVAL)
        n_rec = max(1, int(round(duration / interval)))
        t0 = float(t0)  # plain floats: numpy scalars cost in the generated step
        grid = (t0 + duration * np.arange(1, n_rec + 1) / n_rec).tolist()
        kern = self.be.kernel()
        native = None
        if method == "rk4" and not self.events:  # no event can fall: whole intervals at once
            native = self.be.interval_kernel(hold)  # natively while nothing is near a limit
            if native is None and kern is not None:  # generated scalar code (stepgen)
                native = kern.intervals(RK4, hold)
        if native is not None:
            L, x = lamps.lists(), np.asarray(x, dtype=float).tolist()  # plain floats
            m = max(1, int(math.ceil(interval / h - 1e-9)))
            while grid:
                rows, chunk = [], grid[:defaults.NATIVE_CHUNK]
                t0, x, k = native(t0, chunk, m, x, L, rows)
                for row in rows:
                    rec(row[0], None, row)  # column 0 is slot 0's place: t
                grid = grid[k:]
                if k < len(chunk):
                    break
            lamps.absorb(L)
            x = np.array(x, dtype=float)
            if not grid:
                return t0, x, False
        if kern is None:  # the numpy step on the backend's evaluation, lamps as arrays
            step, post, L, x = self._step, self._post, lamps, np.asarray(x, dtype=float)
        else:  # the generated scalar step (stepgen): states as tuples, lamps as lists
            (step, post), L = kern.bind(METHODS[method], hold), lamps.lists()
            x = tuple(float(v) for v in x)
        try:
            t, x, stopped = self._segment(step, post, L, t0, x, grid, hold, rec, method, h,
                                          interval)
        finally:
            if L is not lamps:
                lamps.absorb(L)
        return t, np.asarray(x, dtype=float), stopped

    def _conv(self, xa):
        return xa if self._as_array else tuple(xa.tolist())

    def _segment(self, step, post, L, t0, x, grid, hold, rec, method, h, interval):
        """The one step loop over the record grid: fixed steps (a whole number per interval;
        with a batch each case its own, cases with fewer idling at h = 0 at the start of each
        interval) or adaptive ones, events located on the way."""
        run = self.patch.run
        tab = METHODS[method]
        adaptive = tab.e is not None
        self._as_array = isinstance(x, np.ndarray)
        self._h = h
        if adaptive:
            rtol = float(getattr(run, "rtol", None) or defaults.ADAPTIVE_RTOL)
            atol = float(getattr(run, "atol", None) or defaults.ADAPTIVE_ATOL)
            hh = min(h, interval)
            steps = 0
        t, tp = t0, t0
        k0, s1, _ = post(t, t, x, hold, None)
        self._corners(t, x, s1)
        per = np.maximum(1, np.ceil(interval / np.asarray(h) - 1e-9)).astype(int)
        ragged = per.ndim > 0 and bool(np.any(per != per.max()))  # batch cases' own steps
        per = per if ragged else int(per.max())
        for tg in grid:
            m = per
            top = int(per.max()) if ragged else m
            hs = (tg - tp) / m if not adaptive else 0.0
            i = 0
            while True:
                if adaptive:
                    if not t < tg - 1e-12 * max(1.0, abs(tg)):
                        break
                    hs = min(hh, tg - t)
                    xn, err = step(tab, t, x, hs, hold, k0, L)
                    e = self._error(x, xn, err, rtol, atol)
                    steps += 1
                    if steps > defaults.ADAPTIVE_MAX_STEPS:
                        raise RunError("adaptive run took too many steps; try method: rk4")
                    fac = 0.9 * (1.0 / max(e, 1e-10)) ** 0.2
                    hh = min(interval, hs * min(5.0, max(0.2, fac)))
                    if not (e <= 1.0 or hs <= 1e-12):
                        continue
                    hk = hs
                else:
                    if i >= top:
                        break
                    if self.events:
                        snap = _snapshot(L)
                    hk = np.where(i >= top - m, hs, 0.0) if ragged else hs
                    xn, _ = step(tab, t, x, hk, hold, k0, L)
                t1 = t + hk
                if self.events:
                    k1, s1, ok = post(t, t1, xn, hold, None)
                    if not ok:
                        self.be.nan_error(t1, xn)
                    if s1 is None:
                        s1 = self.be.signals(t1, xn)
                    due = self._pending(t1, xn, s1)
                    if due.max() > 0.0:
                        if not adaptive:
                            _restore(L, snap)  # the lamps see the step only to the event
                        t, x, k0, stop = self._event(tab, step, post, L, t, x, hs, hold, k0,
                                                     due)
                        if stop:
                            return t, x, True
                        if not adaptive:  # the rest of the interval in whole steps
                            rest = max(1, int(math.ceil((tg - t) / h - 1e-9)))
                            m, hs = i + 1 + rest, (tg - t) / rest
                            top = m
                        i += 1
                        continue
                    if self.sliding.any():
                        xa = np.array(xn, dtype=float)
                        self._slide(t1, xa)
                        xn = self._conv(xa)
                    k1, s1, _ = post(t, t1, xn, hold, L)
                    self._corners(t1, xn, s1)
                else:
                    k1, s1, ok = post(t, t1, xn, hold, L)
                    if not ok:
                        self.be.nan_error(t1, xn)
                t, x, k0 = t1, xn, k1
                i += 1
            rec(tg, x, s1 if s1 is not None and t == tg else None)
            t = tp = tg
        return t, x, False

    # -- a whole run -------------------------------------------------------------------------
    def run(self, method=None, step=None, budget=None):
        """RESET, then the mode sequence of the patch, for every rep-op cycle. -> Result
        (a list of Results with a batch axis). ``budget``: an object whose ``check(t)`` the
        driver calls at every record (once per record interval; it may raise an
        AnalogsimError to end the run, a wall-clock budget for instance)."""
        run = self.patch.run
        method = integration_method(self.patch, method)
        if self.N is not None and method != "rk4":
            raise RunError("a batch runs method rk4 only; run adaptive cases one by one")
        h = (np.full(self.N, float(step)) if self.N is not None else float(step)) if step \
            else self.be.auto_step()
        lamps = Lamps(self.program, self.N)
        rows, times, cycles = [], [], []
        stopped_by = None
        t, x = 0.0, None
        for cycle in range(int(getattr(run, "repop_cycles", 1) or 1)):
            rec = self._recorder(rows, times, cycles, cycle, budget)
            x = self._begin(cycle, t, x, lamps, rec)
            for hold, dur in mode_segments(run):
                if dur <= 0:
                    if hold:
                        rec(t, x)
                    continue
                t, x, stopped = self.segment(t, x, dur, hold, lamps, rec, method, h)
                if stopped:
                    stopped_by = self.hold_on
                    rec(t, x)
                    break
        self.be.final_state = x
        return self.results(rows, cycles, lamps, stopped_by, times)

    def _recorder(self, rows, times=None, cycles=None, cycle=0, budget=None):
        """rec(t, x, s=None): one record row, every signal by slot (s: the signals at (t, x)
        when known); t goes to ``times``, or without them to the row's column 0 (slot 0's
        place, the ground's)."""
        def rec(t, x, s=None):
            if budget is not None:
                budget.check(t)
            if times is None or not isinstance(s, (tuple, list)):  # an array: copied
                s = np.array(self.be.signals(t, x) if s is None else s, dtype=float)
            if times is None:
                s[0] = t
            else:
                times.append(t)
                cycles.append(cycle)
            rows.append(s)
        return rec

    def _begin(self, cycle, t, x, lamps, rec):
        """A cycle's start: its settings, RESET (from x after the first), the relays armed,
        its first record, the lamps' first look. -> x."""
        self.be.begin_cycle(cycle)
        x = self.be.reset(t, x if cycle else None)
        n = len(self.relay_idx)
        self.sliding = np.zeros(n, dtype=bool)
        self.last_throw = np.full(n, -np.inf)
        rec(t, x)
        raw, _ = self._f(t, x, False)
        lamps.stage(t, raw)
        lamps.prev = np.abs(raw)
        return x

    def results(self, rows, cycles, lamps, stopped_by=None, times=None):
        """One Result per case (the Result itself without a batch axis)."""
        names = self.program.slot_names
        arr = np.array(rows).reshape(len(rows), len(names), -1)
        tt = arr[:, 0, 0].copy() if times is None else np.array(times, dtype=float)
        out = []
        for c, p in enumerate(self.be.patches):
            signals = {name: arr[:, i, c].copy() for i, name in enumerate(names) if i}
            case = None if self.N is None else c
            r = Result(t=tt.copy(), t_problem=tt / float(getattr(p, "beta", 1.0) or 1.0),
                       signals=signals, overloads=lamps.report(case), peaks=lamps.peaks(case),
                       patch=p, cycle=np.array(cycles), stopped_by=stopped_by,
                       v_ref=self.be.v_ref, path=self.be.describe())
            r.printouts = printouts(p, r)
            out.append(r)
        return out if self.N is not None else out[0]

    # -- a run made period by period (the mooring commands) ----------------------------------
    def start(self):
        """RESET at t = 0 and its record: -> (x, lamps, rec) for :meth:`advance`. ``rec`` is a
        list of rows (t, then every signal by slot: column i is slot i)."""
        lamps, rec = Lamps(self.program, self.N), []
        return self._begin(0, 0.0, None, lamps, self._recorder(rec)), lamps, rec

    def advance(self, t, x, duration, lamps, rec, h):
        """OPERATE from (t, x) for ``duration`` machine seconds, RK4 step h. -> (t, x)."""
        t, x, _ = self.segment(t, x, duration, False, lamps, self._recorder(rec), "rk4", h)
        return t, x

    def finish(self, lamps, rec):
        return self.results(rec, [0] * len(rec), lamps)

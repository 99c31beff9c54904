"""Comparator-switched teaching patches against event-located reference solutions.

Under the default method (fixed-step RK4) the engine locates every relay throw in time
(engine/driver.py), so the answer must not move with ``record_interval``: each patch is run at
three record intervals and compared with scipy's ``solve_ivp`` run piecewise between the
switching instants it finds itself (``events=``, tight tolerances), within 0.1 % of full scale.
"""
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import analogsim

EXAMPLES = Path(__file__).resolve().parents[2] / "patches" / "examples"
FULL_SCALE = 100.0
INTERVALS = (0.01, 0.05, 0.25)


def piecewise(rhs, switch, y0, t_end, modes, t_eval):
    """solve_ivp from one switching instant to the next: ``rhs(t, y, mode)``, ``switch(t, y,
    mode)`` -> (the switching function whose zero ends ``mode``, the direction it crosses in);
    ``modes(mode, y)`` -> the next mode (None: the first)."""
    t_eval = np.unique(t_eval)
    mode = modes(None, y0)
    t0, y = 0.0, np.array(y0, float)
    ts, ys = [], []
    while t0 < t_end:
        ev = lambda t, yy, m=mode: switch(t, yy, m)[0]  # noqa: E731
        ev.terminal = True
        ev.direction = switch(t0, y, mode)[1]
        sel = t_eval[(t_eval >= t0) & (t_eval <= t_end)]
        sol = solve_ivp(rhs, (t0, t_end), y, args=(mode,), events=ev, t_eval=sel,
                        rtol=1e-11, atol=1e-12, method="DOP853")
        ts.append(sol.t)
        ys.append(np.asarray(sol.y, float).reshape(len(y), -1).T)
        if sol.status != 1:
            break
        t0, y = float(sol.t_events[0][0]), sol.y_events[0][0]
        mode = modes(mode, y)
    t, idx = np.unique(np.concatenate(ts), return_index=True)
    return t, np.concatenate(ys)[idx]


def run(name, interval, **overrides):
    patch = analogsim.load(EXAMPLES / name, set=overrides or None)
    patch.run.record_interval = interval
    return patch, analogsim.run(patch)


# -- the bouncing ball on a comparator-switched floor spring and dashpot ---------------------------
G, K, C, Y0, BETA = 9.81, 400.0, 4.0, 1.0, 10.0


def ball_reference(t_eval):
    """Problem time, problem units: y'' = -g, and -k y - c y' more on the floor (y < 0)."""
    def rhs(t, y, floor):
        a = -G - (K * y[0] + C * y[1] if floor else 0.0)
        return [y[1], a]

    return piecewise(rhs, lambda t, y, floor: (y[0], 1 if floor else -1), [Y0, 0.0], float(t_eval[-1]),
                     lambda m, y: False if m is None else not m, t_eval)


@pytest.mark.parametrize("interval", INTERVALS)
def test_bouncing_ball_dashpot_matches_event_located_solution(interval):
    patch, r = run("bouncing_ball.yaml", interval)
    op = np.flatnonzero(r.t <= patch.run.duration + 1e-9)[:-1]  # OPERATE (HOLD repeats the end)
    t_ref, y_ref = ball_reference(r.t_problem[op])
    assert np.allclose(t_ref, r.t_problem[op])
    err_y = np.max(np.abs(r.signal("I02")[op] - 100 * y_ref[:, 0]))
    err_v = np.max(np.abs(r.signal("A01")[op] - 20 * y_ref[:, 1]))
    assert err_y < 1e-3 * FULL_SCALE and err_v < 1e-3 * FULL_SCALE, (err_y, err_v)
    assert r.overloads == []


def test_bouncing_ball_same_on_every_path():
    patch = analogsim.load(EXAMPLES / "bouncing_ball.yaml")
    ref = analogsim.run(patch, fast=False)
    got = analogsim.run(analogsim.load(EXAMPLES / "bouncing_ball.yaml"))
    for k in ref.signals:
        assert np.max(np.abs(ref.signals[k] - got.signals[k])) < 1e-9 * FULL_SCALE, k


# -- the impulsive bouncing ball (electronic mode control) -------------------------------------
E = 0.8


def impulsive_reference(t):
    """Analytic: parabolas between contacts; contact k at T_k, velocity re-set to -e v.
    -> (height y, velocity v, the last apex height) at problem times t."""
    v0 = np.sqrt(2 * G * Y0)
    contacts = [np.sqrt(2 * Y0 / G)]
    speeds = [v0]  # speed arriving at each contact
    while contacts[-1] < t[-1]:
        speeds.append(E * speeds[-1])
        contacts.append(contacts[-1] + 2 * speeds[-1] / G)
    y, v, apex = np.empty_like(t), np.empty_like(t), np.empty_like(t)
    for i, tt in enumerate(t):
        k = np.searchsorted(contacts, tt, side="right")  # contacts before tt
        if k == 0:
            y[i], v[i], apex[i] = Y0 - G * tt ** 2 / 2, -G * tt, Y0
            continue
        up = E * speeds[k - 1]
        s = tt - contacts[k - 1]
        y[i], v[i] = up * s - G * s ** 2 / 2, up - G * s
        apex[i] = up ** 2 / (2 * G) if s >= up / G else (
            Y0 if k == 1 else (E * speeds[k - 2]) ** 2 / (2 * G))
    return y, v, apex, np.array(contacts)


@pytest.mark.parametrize("interval", INTERVALS)
def test_impulsive_ball_against_analytic_bounces(interval):
    patch, r = run("impulsive_ball.yaml", interval)
    op = np.flatnonzero(r.t <= patch.run.duration + 1e-9)[:-1]
    y, v, apex, contacts = impulsive_reference(r.t_problem[op])
    assert np.max(np.abs(r.signal("I02")[op] - 100 * y)) < 1e-3 * FULL_SCALE
    assert np.max(np.abs(r.signal("I01")[op] - 20 * v)) < 1e-3 * FULL_SCALE
    # the sample-and-hold reads the apex of every bounce: 100 e^(2k) V
    assert np.max(np.abs(r.signal("I03")[op] - 100 * apex)) < 1e-3 * FULL_SCALE
    held = set(np.round(r.signal("I03")[op], 3).tolist())
    assert held == set(np.round(100 * apex, 3).tolist()) and len(held) >= 6
    assert r.overloads == []


def test_impulsive_ball_same_on_every_path():
    ref = analogsim.run(analogsim.load(EXAMPLES / "impulsive_ball.yaml"), fast=False)
    got = analogsim.run(analogsim.load(EXAMPLES / "impulsive_ball.yaml"))
    for k in ref.signals:
        assert np.max(np.abs(ref.signals[k] - got.signals[k])) < 1e-9 * FULL_SCALE, k


def test_mode_control_cord_must_come_from_a_comparator_state(tmp_path):
    from analogsim.cli import main
    text = (EXAMPLES / "impulsive_ball.yaml").read_text().replace(
        "C01.state -> I01.mc", "A02 -> I01.mc")
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    assert main(["check", str(path)]) == 2


# -- a relay thermostat whose hysteresis band is made by positive feedback ----------------------
THERMOSTAT = """
analogsim: 1
title: relay thermostat, hysteresis 45..55 V by positive feedback
machine: pace-231r
components:
  I01: {type: integrator, gains: {in1: 1, in2: 1, in3: 10}, ic: -20}  # out = T
  A01: {type: summer}                                                 # out = 50 - T
  C01: {type: comparator}
  P01: {type: pot, setting: 0.2}     # T / tau
  P02: {type: pot, setting: 0.04}    # -Tenv / tau on -REF
  P03: {type: pot, setting: 0.03}    # heater: -3 V (x10) on -REF
  P04: {type: pot, setting: 0.05}    # the band: +-5 V from the relay's state
  P05: {type: pot, setting: 0.5}     # the set point: 50 V
wires:
  - I01 -> P01, A01.in1
  - P01 -> I01.in1
  - -REF -> P02, P03, P05
  - P02 -> I01.in2
  - P03 -> C01.a
  - C01 -> I01.in3
  - P05 -> A01.in2
  - A01 -> C01.in1
  - C01.state -> P04
  - P04 -> C01.in2
run: {duration: 20.0, record_interval: 0.05}
"""


def thermostat_reference(t):
    """dT/dt = 4 - 0.2 T + 30 (heater on); on below 45 V, off above 55 V."""
    def rhs(t, y, on):
        return [4.0 - 0.2 * y[0] + (30.0 if on else 0.0)]

    return piecewise(rhs, lambda t, y, on: (y[0] - 55.0, 1) if on else (y[0] - 45.0, -1),
                     [20.0], float(t[-1]), lambda m, y: True if m is None else not m, t)


@pytest.mark.parametrize("interval", INTERVALS)
@pytest.mark.parametrize("method", [None, "adaptive"])
def test_relay_hysteresis_is_exact_in_every_method(interval, method):
    from analogsim.patch import load_patch_text
    patch = load_patch_text(THERMOSTAT)
    patch.run.record_interval = interval
    r = analogsim.run(patch, method=method)
    op = np.flatnonzero(r.t <= patch.run.duration + 1e-9)[:-1]
    t_ref, y_ref = thermostat_reference(r.t[op])
    assert np.max(np.abs(r.signal("I01")[op] - y_ref[:, 0])) < 1e-3 * FULL_SCALE
    assert np.sum(np.diff(r.signal("C01.state")[op]) != 0) >= 8  # it cycles


# -- a comparator resting on its switching point: dry friction ----------------------------------
FRICTION = """
analogsim: 1
title: a mass on a dry-friction surface, released from rest
machine: pace-231r
components:
  I01: {type: integrator, ic: 0}      # out = -V
  I02: {type: integrator, ic: -10}    # out = X
  A01: {type: inverter}               # out = V
  C01: {type: comparator}             # friction opposes the velocity's sign
  P01: {type: pot, setting: 0.1}      # friction: 10 V
  P02: {type: pot, setting: 0.06}     # applied force: 6 V
wires:
  - I01 -> A01
  - A01 -> C01.in1, I02.in1
  - +REF -> P01, P02
  - P01 -> C01.b
  - P01 -> A02
  - A02 -> C01.a
  - P02 -> I01.in1
  - C01 -> I01.in2
run: {duration: 10.0, record_interval: 0.05}
"""


@pytest.mark.parametrize("force", [0.06, 0.15])
def test_dry_friction_at_rest_neither_collapses_the_step_nor_creeps(force):
    """V' = F - f sign(V) with F < f: the relay at the switching point chatters on a real
    machine; held in its sliding mode the mass stays put. With F > f it slides away at
    F - f."""
    from analogsim.patch import load_patch_text
    text = FRICTION.replace("setting: 0.06}", f"setting: {force}}}").replace(
        "  C01: {type: comparator}", "  A02: {type: inverter}\n  C01: {type: comparator}")
    patch = load_patch_text(text)
    r = analogsim.run(patch)
    v, x = r.signal("A01"), r.signal("I02")
    f, F = 10.0, 100.0 * force
    if F < f:
        assert np.max(np.abs(v)) < 1e-6 * FULL_SCALE
        assert np.max(np.abs(x - 10.0)) < 1e-6 * FULL_SCALE
    else:  # sliding: V = (F - f) t, X = 10 - (F - f) t^2 / 2 (I02 inverts) until X limits
        on = r.t < 6.0
        assert np.max(np.abs(v[on] - (F - f) * r.t[on])) < 1e-3 * FULL_SCALE
        assert np.max(np.abs(x[on] - (10.0 - (F - f) * r.t[on] ** 2 / 2))) < 1e-3 * FULL_SCALE


# -- corners: a limiter's limits, a function generator's breakpoints ---------------------------
CORNERS = """
analogsim: 1
title: an oscillator through a limiter and a function generator
machine: pace-231r
components:
  I01: {type: integrator, ic: -80}
  I02: {type: integrator, ic: 0}
  A01: {type: inverter}
  L01: {type: limiter, lo: -50, hi: 50}
  F01: {type: function_generator, x: [-100, -20, 0, 30, 100], y: [-60, -10, 0, 20, 90]}
wires:
  - I01 -> L01
  - L01 -> I02.in1
  - I02 -> F01
  - F01 -> A01
  - A01 -> I01.in1
run: {duration: 10.0, record_interval: 0.05}
"""


def corners_reference(t):
    """x1' = f(x2), x2' = -clip(x1, -50, 50) (I01 out = x1 starts at 80), f piecewise linear;
    solved piece by piece between the corners (events at every limit and breakpoint)."""
    xp, fp = [-100, -20, 0, 30, 100], [-60, -10, 0, 20, 90]
    corners = [("x1", -50.0), ("x1", 50.0)] + [("x2", float(b)) for b in xp[1:-1]]

    def rhs(t, y, m):
        return [np.interp(y[1], xp, fp), -np.clip(y[0], -50, 50)]

    def switch(t, y, m):
        return [(y[0] if v == "x1" else y[1]) - c for v, c in corners]

    t_eval = np.unique(t)
    y, t0, ts, ys = np.array([80.0, 0.0]), 0.0, [], []
    evs = []
    for k in range(len(corners)):
        ev = (lambda k: lambda tt, yy, m: switch(tt, yy, m)[k])(k)
        ev.terminal = True
        evs.append(ev)
    while t0 < t_eval[-1]:
        sel = t_eval[t_eval >= t0]
        sol = solve_ivp(rhs, (t0, t_eval[-1]), y, args=(0,), events=evs, t_eval=sel,
                        rtol=1e-12, atol=1e-12, method="DOP853", first_step=1e-9)
        ts.append(sol.t)
        ys.append(np.asarray(sol.y, float).reshape(2, -1).T)
        if sol.status != 1:
            break
        te = min(float(e[0]) for e in sol.t_events if len(e))
        k = [i for i, e in enumerate(sol.t_events) if len(e) and float(e[0]) == te][0]
        t0, y = te, sol.y_events[k][0]
        # step just past the corner so that the same event does not stop the next piece
        nxt = solve_ivp(rhs, (t0, t0 + 1e-9), y, args=(0,), rtol=1e-12, atol=1e-12,
                        dense_output=True)
        skipped = t_eval[(t_eval > t0) & (t_eval < t0 + 1e-9)]
        if len(skipped):
            ts.append(skipped)
            ys.append(nxt.sol(skipped).T.reshape(-1, 2))
        t0, y = t0 + 1e-9, nxt.y[:, -1]
    tt, idx = np.unique(np.concatenate(ts), return_index=True)
    return tt, np.concatenate(ys)[idx]


@pytest.mark.parametrize("interval", INTERVALS)
def test_limiter_corner_and_breakpoint_events(interval):
    from analogsim.patch import load_patch_text
    patch = load_patch_text(CORNERS)
    patch.run.record_interval = interval
    r = analogsim.run(patch)
    op = np.flatnonzero(r.t <= patch.run.duration + 1e-9)[:-1]
    t_ref, y_ref = corners_reference(r.t[op])
    assert np.allclose(t_ref, r.t[op])
    # located, RK4 is at 1e-8 V here; a step straddling the corners would be at 3e-4 V
    assert np.max(np.abs(r.signal("I01")[op] - y_ref[:, 0])) < 1e-7 * FULL_SCALE
    assert np.max(np.abs(r.signal("I02")[op] - y_ref[:, 1])) < 1e-7 * FULL_SCALE


# -- property: the event machinery leaves patches without switching alone --------------------
@pytest.mark.parametrize("path", sorted(EXAMPLES.glob("*.yaml")), ids=lambda p: p.stem)
def test_a_comparator_that_never_switches_changes_nothing(path):
    """Over every example patch without switching elements: the same patch with a comparator
    added whose switching function never changes sign (in1 on +REF) runs the driver's event
    path (every step checked, the step point evaluated apart) and must give the same traces
    as the plain fixed-step path, to rounding."""
    from analogsim.component import MachineContext, component_class
    from analogsim.engine.driver import has_events
    from analogsim.engine import compile_patch
    from analogsim.patch import Wire
    plain = analogsim.load(path)
    if has_events(compile_patch(plain)):
        pytest.skip("a patch with switching elements of its own")
    plain.run.duration = min(plain.run.duration, 5.0)
    watched = analogsim.load(path)
    watched.run.duration = plain.run.duration
    watched.components["C99"] = component_class("comparator")(
        "C99", {}, MachineContext(v_ref=FULL_SCALE))
    watched.wires.append(Wire("REF", "pos", "C99", "in1"))
    a, b = analogsim.run(plain), analogsim.run(watched)
    assert np.array_equal(a.t, b.t)
    for k in a.signals:
        assert np.max(np.abs(a.signals[k] - b.signals[k])) <= 1e-12 * FULL_SCALE, k
    assert b.signals["C99.state"].min() == FULL_SCALE  # it never switched


def test_the_result_says_which_path_ran_and_why():
    from analogsim.engine import run_batch
    r = analogsim.run(analogsim.load(EXAMPLES / "bouncing_ball.yaml"))
    assert r.path.startswith("compiled: generated scalar code (matrix form not used:")
    assert analogsim.run(analogsim.load(EXAMPLES / "oscillator.yaml"), fast=False).path \
        == "reference (component by component)"
    rs = run_batch([analogsim.load(EXAMPLES / "bouncing_ball.yaml") for _ in range(2)])
    assert all("case by case (events" in r.path for r in rs)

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

"""Whole-patch tests: each teaching patch against its analytic (or directly integrated) answer."""
from pathlib import Path

import numpy as np
import pytest

import analogsim
from analogsim.engine import compile_patch

EXAMPLES = Path(__file__).resolve().parents[2] / "patches" / "examples"


def run(name, duration=None, **overrides):
    patch = analogsim.load(EXAMPLES / name, set=overrides or None)
    if duration is not None:
        patch.run.duration = duration
    return patch, compile_patch(patch).run()


def rk4_direct(f, y0, t):
    """Fine-step RK4 of the problem equations (the reference for nonlinear patches)."""
    y = np.array(y0, float)
    out = [y.copy()]
    for a, b in zip(t[:-1], t[1:]):
        h = (b - a) / 10
        for k in range(10):
            tt = a + k * h
            k1 = f(tt, y)
            k2 = f(tt + h / 2, y + h / 2 * k1)
            k3 = f(tt + h / 2, y + h / 2 * k2)
            k4 = f(tt + h, y + h * k3)
            y = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        out.append(y.copy())
    return np.array(out)


@pytest.mark.slow
def test_oscillator_ten_cycles_amplitude_drift_below_1e4():
    patch, r = run("oscillator.yaml")
    x, v = r.signal("I02") / 100.0, r.signal("I01") / 100.0  # metres, (m/s)/omega
    op = r.t <= patch.run.duration + 1e-9
    amp = np.hypot(x[op], v[op])
    assert abs(amp[-1] - amp[0]) / amp[0] < 1e-4
    assert np.max(np.abs(amp - 0.8)) / 0.8 < 1e-4
    assert np.max(np.abs(x[op] - 0.8 * np.cos(r.t_problem[op]))) < 1e-4
    assert r.overloads == []


def test_oscillator_frequency_parameter_from_command_line():
    patch, r = run("oscillator.yaml", duration=5.0, omega=2.0)
    assert np.max(np.abs(r.signal("I02") / 100 - 0.8 * np.cos(2 * r.t_problem))) < 1e-4


@pytest.mark.slow
def test_damped_spring_mass_matches_analytic():
    patch, r = run("spring_mass.yaml")
    c, k, x0 = 0.8, 4.0, 0.5
    w0 = np.sqrt(k)
    zeta = c / (2 * w0)
    wd = w0 * np.sqrt(1 - zeta ** 2)
    t = r.t_problem
    x = x0 * np.exp(-zeta * w0 * t) * (np.cos(wd * t) + zeta / np.sqrt(1 - zeta ** 2) * np.sin(wd * t))
    assert np.max(np.abs(r.signal("I02") / 100 - x)) < 1e-5
    # the print-out at t = 1 s reads the same
    (p1,) = [p for p in r.printouts if abs(p.time - 1.0) < 1e-12]
    vals = dict(p1.values)
    assert vals["I02.out"] / 100 == pytest.approx(np.interp(1.0, t, x), abs=1e-5)


def test_division_through_high_gain_loop():
    patch, r = run("division.yaml")
    x = r.signal("A03")  # generated from patches/problems/division.yaml: x on a summer
    y = r.signal("A02")
    w = 2 * np.pi * 0.1
    assert np.max(np.abs(x - 40 * np.sin(w * r.t))) < 1e-9
    assert np.max(np.abs(y - (60 - 30 * np.cos(w * r.t)))) < 1e-9
    # a finite open-loop gain A solves x + z (y + 100/A)/100 = 0: z is low by 100/(A y)
    z = r.signal("A01")
    ideal = -100 * x / y
    gain = patch.machine.high_gain
    bound = np.abs(ideal) * 100.0 / (gain * y) * 1.01 + 1e-7
    assert np.all(np.abs(z - ideal) <= bound)
    assert np.max(np.abs(z - (-100 * x / (y + 100.0 / gain)))) < 1e-7


@pytest.mark.slow
def test_van_der_pol_against_direct_integration_and_limit_cycle():
    patch, r = run("vanderpol.yaml")
    mu = 1.0

    def f(t, s):
        return np.array([s[1], mu * (1 - s[0] ** 2) * s[1] - s[0]])

    ref = rk4_direct(f, [0.5, 0.0], r.t_problem)
    x = r.signal("I02") / 40.0
    v = r.signal("I01") / 25.0
    assert np.max(np.abs(x - ref[:, 0])) < 1e-3 * 2.5
    assert np.max(np.abs(v - ref[:, 1])) < 1e-3 * 4.0
    late = r.t_problem > 25
    assert np.max(x[late]) == pytest.approx(2.0086, abs=0.005)  # the mu = 1 limit cycle


@pytest.mark.slow
def test_lorenz_scaled_short_horizon_and_bounded():
    patch, r = run("lorenz.yaml", duration=30.0)  # 3 problem seconds, before chaos separates

    def f(t, s):
        x, y, z = s
        return np.array([10 * (y - x), x * (28 - z) - y, x * y - 8 / 3 * z])

    ref = rk4_direct(f, [1.0, 1.0, 1.0], r.t_problem)
    got = np.c_[r.signal("I01") / 3, r.signal("I02") / 3, r.signal("I03") / 1.5]
    fs = np.array([100 / 3, 100 / 3, 100 / 1.5])  # full scale in problem units
    assert np.max(np.abs(got - ref) / fs) < 1e-3
    assert r.overloads == []


@pytest.mark.slow
def test_lag_same_answer_at_two_time_scales():
    pa, slow = run("lag.yaml")
    pb, fast = run("lag_fast.yaml")
    assert fast.t[-1] == pytest.approx(slow.t[-1] / 10)
    tp = np.linspace(0, 10, 101)
    ys = np.interp(tp, slow.t_problem, slow.signal("I01"))
    yf = np.interp(tp, fast.t_problem, fast.signal("I01"))
    exact = 100 * (1 - np.exp(-tp / 2.0))
    assert np.max(np.abs(ys - exact)) < 1e-6
    assert np.max(np.abs(yf - exact)) < 1e-6


def test_misscaled_patch_lamps_the_velocity_integrator():
    patch, r = run("misscaled.yaml")
    names = {o.component for o in r.overloads}
    assert "I01" in names
    (ov,) = [o for o in r.overloads if o.component == "I01"]
    # V = -240 sin(3t) would reach -100 V at asin(100/240)/3
    assert ov.first_time == pytest.approx(np.arcsin(100 / 240) / 3, abs=2e-3)
    assert ov.time_over > 0
    assert r.peak_percent()["I01.out"] == pytest.approx(100.0)

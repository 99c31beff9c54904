"""Seeded ingredients: band-limited noise and static error curves
(analogsim/realism/signals.py)."""
import numpy as np
import pytest

from analogsim.realism.signals import BandNoise, PeriodicError, SmoothError, draw_uniform, rng_for


def test_band_noise_is_repeatable_and_order_independent():
    a = BandNoise(1, "x", interval=0.002)
    b = BandNoise(1, "x", interval=0.002)
    t = np.linspace(0, 30, 20001)  # spans several blocks of samples
    va = a(t)
    vb = np.array([b(tt) for tt in t[::-1]])[::-1]  # scalar calls, backwards
    np.testing.assert_array_equal(va, vb)
    assert not np.array_equal(va, BandNoise(2, "x", interval=0.002)(t))
    assert not np.array_equal(va, BandNoise(1, "y", interval=0.002)(t))


def test_band_noise_is_unit_rms_continuous_and_interpolated():
    n = BandNoise(3, "rms", interval=0.01)
    t = np.linspace(0, 200, 400001)
    v = n(t)
    assert np.sqrt(np.mean(v ** 2)) == pytest.approx(1.0, rel=0.03)
    assert abs(np.mean(v)) < 0.03
    # straight between samples
    k = 17
    mid = n((k + 0.5) * 0.01)
    assert mid == pytest.approx(0.5 * (n(k * 0.01) + n((k + 1) * 0.01)), abs=1e-12)
    assert np.max(np.abs(np.diff(v))) < 1.0  # no jumps at 0.5 ms spacing


def test_smooth_error_curve():
    e = SmoothError(5, "m", "SM1", 0)
    s = np.linspace(-1, 1, 2001)
    v = e(s)
    assert np.max(np.abs(v)) == pytest.approx(1.0, abs=1e-9)
    assert abs(e(-1.0)) < 1e-12 and abs(e(1.0)) < 1e-12
    assert e(0.3) == pytest.approx(e(np.array([0.3]))[0], abs=1e-14)


def test_periodic_error_curve():
    e = PeriodicError(5, "r", "SR1", 0, "sin")
    th = np.linspace(-np.pi, np.pi, 3601)
    assert np.max(np.abs(e(th))) == pytest.approx(1.0, abs=1e-9)
    assert e(0.2) == pytest.approx(e(0.2 + 2 * np.pi), abs=1e-12)


def test_uniform_draws():
    vals = [draw_uniform(1, "amplifier_offset", f"A{i}", 0.01) for i in range(500)]
    assert max(map(abs, vals)) <= 0.01
    assert np.std(vals) == pytest.approx(0.01 / np.sqrt(3), rel=0.1)
    assert draw_uniform(1, "e", "A1", 0.0) == 0.0


# -- the error curves are evaluated in a Chebyshev/Horner form of the same sums of sines ---------
def _sum_of_sines(c, m):
    """The defining form, as the curves were first written: sum_m c_m sin(m arg + phi_m)."""
    return lambda arg, phi=np.zeros(len(c)): np.sum(
        c[:, None] * np.sin(m[:, None] * np.asarray(arg, dtype=float)[None] + phi[:, None]),
        axis=0)


def test_smooth_error_is_its_sum_of_sines():
    # e(s) = sum c_m sin(m pi (s + 1) / 2), peak 1 on the grid: held to 1e-12 of the peak
    for k in range(20):
        e = SmoothError(k, "multiplier_static_error", "SM1", k % 2)
        c = rng_for(k, "multiplier_static_error", "SM1", k % 2).standard_normal(e.HARMONICS)
        f = _sum_of_sines(c, e.m)
        ph = lambda s: np.pi * (np.clip(s, -1.0, 1.0) + 1.0) / 2.0  # noqa: E731
        peak = np.max(np.abs(f(ph(e.GRID))))
        s = np.linspace(-1.5, 1.5, 6001)  # past the ends: clamped as the shaft is
        np.testing.assert_allclose(e(s), f(ph(s)) / peak, rtol=0, atol=1e-12)
        assert abs(e(0.37) - f(ph(np.array([0.37])))[0] / peak) < 1e-12  # scalar flavour


def test_periodic_error_is_its_sum_of_sines():
    # e = sum c_m sin(m theta + phi_m), peak 1 over a turn: held to 1e-12 of the peak for
    # |theta| <= 1000 rad (a resolver turned continuously for a long run)
    for k in range(20):
        e = PeriodicError(k, "resolver_static_error", "R01", k % 3, ("sin", "cos")[k % 2])
        rng = rng_for(k, "resolver_static_error", "R01", k % 3, ("sin", "cos")[k % 2])
        c = rng.standard_normal(e.HARMONICS)
        phi = rng.uniform(0.0, 2.0 * np.pi, e.HARMONICS)
        f = lambda th: _sum_of_sines(c, e.m)(th, phi)  # noqa: E731
        peak = np.max(np.abs(f(e.GRID)))
        th = np.linspace(-1000.0, 1000.0, 40001)
        np.testing.assert_allclose(e(th), f(th) / peak, rtol=0, atol=1e-12)
        assert abs(e(2.5) - f(np.array([2.5]))[0] / peak) < 1e-12  # scalar flavour

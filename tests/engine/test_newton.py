"""The one algebraic-loop solver (engine/newton.py) on loops whose answer is known by hand.

Each loop is given as G (the members' unlimited outputs from the unknowns) and solved by the
scalar flavour (one case, floats) and the batch flavour (the same loop for several settings at
once, each case against its own scalar solve); then whole patches on the reference, compiled
and batch paths, which all run the same solver."""
import math
from types import SimpleNamespace

import numpy as np
import pytest

import analogsim
from analogsim import defaults
from analogsim.engine import compile_fast, compile_patch, run_batch
from analogsim.engine.newton import build
from analogsim.errors import LoopError
from analogsim.patch import load_patch_text

A = 1.0e7  # open-loop gain of a high-gain amplifier (machine.high_gain)
#: a high-gain loop's rounding floor: the gain times the last bits of the junction's sum
FLOOR = A * 1.0e-14
GROUP = SimpleNamespace(names=["A01", "M01"])


def solve_scalar(G, n, limits, linear=False, npass=0, calls=1):
    fn, loop = build(GROUP, n, limits, linear, npass)
    for _ in range(calls):  # later calls start from the last answer, with the kept Jacobian
        raw, out = fn(0.0, G)
    return raw, out, loop


def solve_batch(G, n, limits, N, linear=False, npass=0):
    fn, _ = build(GROUP, n, limits, linear, npass, N=N)
    raw, out = fn(0.0, lambda z: np.array(G(z)))
    return np.array(raw), np.array(out)


# -- division: a high-gain amplifier with a multiplier of its own output in its feedback -------
def division(a, b):
    """Unknowns y (the amplifier) and m (the multiplier): y = -A (-a + m), m = y b / 100, so
    y = A a / (1 + A b / 100) ~ 100 a / b."""
    return lambda z: (-A * (-a + z[1]), z[0] * b / 100.0)


@pytest.mark.parametrize("linear", [False, True], ids=["fd", "unit-step"])
def test_division_through_a_high_gain_loop(linear):
    for a, b in ((30.0, 60.0), (-10.0, 40.0), (1.0, 100.0)):
        exact = A * a / (1.0 + A * b / 100.0)
        for calls in (1, 3):
            raw, (y, m), _ = solve_scalar(division(a, b), 2, [100.0] * 2, linear, calls=calls)
            assert y == pytest.approx(exact, rel=0, abs=FLOOR)
            assert y == pytest.approx(100.0 * a / b, rel=1e-5)


def test_division_batch_equals_each_case():
    a, b = np.array([30.0, -10.0, 1.0]), np.array([60.0, 40.0, 100.0])
    _, (y, m) = solve_batch(division(a, b), 2, [100.0] * 2, 3)
    for k in range(3):
        _, (yk, mk), _ = solve_scalar(division(a[k], b[k]), 2, [100.0] * 2)
        assert y[k] == pytest.approx(yk, rel=0, abs=FLOOR) and m[k] == pytest.approx(mk, 1e-14)


# -- square root: a squarer in the feedback; the first solve starts out of RESET --------------
def square_root(x):
    """y = -A (-x + q), q = y^2 / 100: the stable root y = 50 (sqrt(1/A^2 + x/25) - 1/A) > 0
    (on the negative root the loop is regenerative)."""
    return lambda z: (-A * (-x + z[1]), z[0] ** 2 / 100.0)


def test_square_root_takes_the_stable_root_from_reset():
    for x in (50.0, 4.0, 0.01):
        exact = 50.0 * (math.sqrt(1.0 / A**2 + x / 25.0) - 1.0 / A)
        _, (y, q), loop = solve_scalar(square_root(x), 2, [100.0] * 2)
        assert loop.started
        assert y == pytest.approx(exact, rel=0, abs=FLOOR)
        assert y == pytest.approx(10.0 * math.sqrt(x), rel=1e-5)


def test_square_root_batch_takes_the_stable_root_in_every_case():
    x = np.array([50.0, 4.0, 0.01])
    _, (y, q) = solve_batch(square_root(x), 2, [100.0] * 2, 3)
    assert np.allclose(y, 50.0 * (np.sqrt(1.0 / A**2 + x / 25.0) - 1.0 / A), rtol=0,
                       atol=FLOOR)


# -- a linear loop of three unknowns, and one passive output -------------------------------------
M = np.array([[0.0, 0.5, 0.0], [0.25, 0.0, 0.25], [0.0, 0.5, 0.0]])
C = np.array([0.0, 1.0, 2.0])  # z = M z + C has the answer z = (1, 2, 3)


def linear3(c):
    return lambda z: (M[0, 1] * z[1] + c[0], M[1, 0] * z[0] + M[1, 2] * z[2] + c[1],
                      M[2, 1] * z[1] + c[2], -(z[0] + z[1] + z[2]))  # last: passive, -6


@pytest.mark.parametrize("linear", [False, True], ids=["fd", "unit-step"])
def test_linear_three_unknowns(linear):
    # unit steps give the exact Jacobian: the answer to rounding; finite differences stop
    # within the loop tolerance of it (Newton's step below LOOP_TOL (1 + |z|))
    tol = 1e-12 if linear else 4 * defaults.LOOP_TOL * (1 + 3.0)
    raw, out, _ = solve_scalar(linear3(C), 3, [100.0] * 4, linear, npass=1)
    assert np.allclose(out, [1.0, 2.0, 3.0, -6.0], rtol=0, atol=tol)
    assert np.array_equal(raw, out)  # nothing beyond a limit


def test_linear_three_unknowns_batch():
    c = np.array([C, 2 * C, -C]).T  # answers (1, 2, 3), (2, 4, 6), (-1, -2, -3)
    _, out = solve_batch(linear3(c), 3, [100.0] * 4, 3, linear=True, npass=1)
    expect = np.outer([1.0, 2.0, 3.0, -6.0], [1.0, 2.0, -1.0])
    assert np.allclose(out, expect, rtol=0, atol=1e-12)


def test_the_factored_step_of_three_or_more_unknowns():
    # LAPACK's LU of a regular matrix solves as the linear algebra does; a singular one
    # (a zero pivot) or one with a NaN pivot falls back to least squares, as before
    from analogsim.engine.newton import _factor, _lsolve
    a = [[4.0, 1.0, 0.0, 2.0], [1.0, 3.0, 1.0, 0.0], [0.0, 1.0, 5.0, 1.0], [2.0, 0.0, 1.0, 6.0]]
    b = [1.0, -2.0, 3.0, 0.5]
    assert np.allclose(_lsolve(_factor(a), b), np.linalg.solve(a, b), rtol=1e-14, atol=0)
    sing = [[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [0.0, 1.0, 1.0]]
    f = _factor(sing)
    assert f[0] == "lstsq"
    assert np.allclose(_lsolve(f, [1.0, 2.0, 1.0]),
                       np.linalg.lstsq(np.array(sing), [1.0, 2.0, 1.0], rcond=None)[0])
    assert _factor([[math.nan, 1.0, 0.0], [1.0, 1.0, 0.0], [0.0, 0.0, 1.0]])[0] == "lstsq"


# -- a member held at its limit (the active set) -------------------------------------------------
def held(k):
    """z0 = 120 k + 0.1 z1 (limit 100), z1 = -0.5 z0 (limit 100). Unlimited: z0 = 120 k / 1.05,
    beyond 100 V for k = 1; held at +100: z1 = -50, z0 asks for 120 - 5 = 115 V (still beyond:
    the set stays). For k = 0.5: z0 = 57.142857 V, z1 = -28.571429 V, nothing held."""
    return lambda z: (120.0 * k + 0.1 * z[1], -0.5 * z[0])


def test_a_member_beyond_its_limit_is_held_there():
    raw, out, _ = solve_scalar(held(1.0), 2, [100.0, 100.0])
    assert out == pytest.approx((100.0, -50.0), abs=1e-9)
    assert raw == pytest.approx((115.0, -50.0), abs=1e-9)  # what it asks for: the lamp's raw
    raw, out, _ = solve_scalar(held(0.5), 2, [100.0, 100.0])
    assert out == pytest.approx((60.0 / 1.05, -30.0 / 1.05), abs=1e-9)


def test_active_set_per_case_in_a_batch():
    k = np.array([1.0, 0.5, -1.0])
    raw, out = solve_batch(held(k), 2, [100.0, 100.0], 3)
    assert np.allclose(out.T, [(100.0, -50.0), (60.0 / 1.05, -30.0 / 1.05), (-100.0, 50.0)],
                       rtol=0, atol=1e-9)
    assert np.allclose(raw[0], [115.0, 60.0 / 1.05, -115.0], rtol=0, atol=1e-9)


# -- failure: one line naming the members ----------------------------------------------------------
def relay(z):
    """A relay in its own loop: z = -100 sign(z) has no answer (the real circuit chatters)."""
    return (-100.0 * np.sign(z[0]) - 1e-3 * z[0] + 1.0,)


def test_a_loop_without_answer_fails_in_one_line():
    with pytest.raises(LoopError) as err:
        solve_scalar(relay, 1, [math.inf])
    msg = str(err.value)
    assert "\n" not in msg and "members: A01, M01" in msg
    assert f"after {defaults.LOOP_MAX_ITER} iterations" in msg


def test_a_batch_names_the_case_that_fails():
    def G(z):  # case 1: z = 0.5 z + 10 (answer 20 V), case 2: the relay
        return np.array([np.where([True, False], 0.5 * z[0] + 10.0, relay(z)[0])])
    fn, _ = build(GROUP, 1, [math.inf], False, 0, N=2)
    with pytest.raises(LoopError, match=r"members: A01, M01 \(batch case 2\)"):
        fn(0.0, G)


# -- whole patches: every path runs the one solver ----------------------------------------------
HELD = """\
analogsim: 1
title: Division with the quotient beyond the reference, z = -100 x / y held at -100 V
machine: pace-231r
parameters: {{x: {x}}}
components:
  P01: {{type: pot, setting: "=x"}}
  P02: {{type: pot, setting: 0.3}}
  A01: {{type: highgain}}
  SM1: {{type: servo_multiplier}}
wires:
  - +REF -> P01
  - +REF -> P02
  - P02 -> SM1.shaft
  - A01 -> SM1.in1
  - SM1.out1 -> A01.in1
  - P01 -> A01.in2
run: {{duration: 0.1, record_interval: 0.05}}
"""


@pytest.mark.parametrize("x", [0.15, 0.6])
def test_every_path_gives_the_hand_answer(x):
    # x + y z / 100 = 0 with y = 30 V: z = -100 x / 30 = -50 V for x = 15 V; for x = 60 V the
    # quotient (-200 V) is beyond the reference: A01 held at -100 V, SM1 at -30 V
    z = max(-100.0 * 100 * x / 30.0, -100.0)
    results = [compile_patch(load_patch_text(HELD.format(x=x))).run(),
               compile_fast(load_patch_text(HELD.format(x=x))).run()]
    results += run_batch([load_patch_text(HELD.format(x=v)) for v in (x, 0.3)])[:1]
    for r in results:
        assert r.final("A01") == pytest.approx(z, rel=1e-5)
        assert r.final("SM1") == pytest.approx(z * 0.3, rel=1e-5)
        assert bool(r.overloads) == (x == 0.6)
    for r in results[1:]:
        assert np.max(np.abs(r.signal("A01") - results[0].signal("A01"))) <= 1e-7

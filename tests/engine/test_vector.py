"""The matrix form of the compiled path (engine/vector.py) against the reference path.

The matrix form sums in another order than the component-by-component path, so equality is to
rounding amplified by the patch's own dynamics: 1e-9 of full scale on the stable patches. The
Lorenz patch is chaotic (largest Lyapunov exponent about 0.9 per problem second); a 1e-16
relative difference grows to about 1e-6 of full scale over its 10-s run, so it is compared over
2 s, where the growth is e^(0.9 * 2) ~ 6 (the tolerance keeps the same 1e-9 x full scale).
"""
from pathlib import Path

import numpy as np
import pytest

import analogsim
from analogsim import defaults
from analogsim.components.amplifiers import Summer
from analogsim.engine import compile_fast, compile_patch
from analogsim.engine.codegen import declares_affine
from analogsim.engine.vector import VectorPath

from .test_codegen import EXAMPLES, MOORING, V_REF, assert_same, short

ROOT = Path(__file__).resolve().parents[2]

#: examples the matrix form cannot take, and why (a nonlinear member in an algebraic loop)
NOT_VECTOR = {"division"}


def forced(make):
    prog = compile_fast(make())
    prog.use_vector = True
    return prog


@pytest.mark.slow
@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.stem)
def test_every_example_in_matrix_form_equals_reference(path):
    duration = 2.0 if path.stem == "lorenz" else 10.0
    make = lambda: short(path, duration)  # noqa: E731
    prog = forced(make)
    if path.stem in NOT_VECTOR:
        assert prog.vector() is None and "loop" in prog.vector_why
        return
    assert prog.vector() is not None, prog.vector_why
    ref = compile_patch(make()).run()
    assert_same(ref, prog.run())


def test_overload_hands_over_to_the_scalar_program():
    # the mis-scaled patch lamps at 0.1433 s: the matrix form stops at the record interval
    # before, the scalar program limits and lamps from there; lamps as the reference's
    path = ROOT / "patches/examples/misscaled.yaml"
    ref = compile_patch(short(path, 1.0)).run()
    prog = forced(lambda: short(path, 1.0))
    got = prog.run()
    assert ref.overloads
    step = compile_patch(short(path, 1.0)).auto_step()
    assert_same(ref, got, lamp_dt=step)


@pytest.mark.slow
@pytest.mark.parametrize("path", [p for p in MOORING if "dynamic" in p.stem], ids=lambda p: p.stem)
def test_dynamic_mooring_patches_run_in_matrix_form(path):
    # large enough for the automatic choice, and equal to the reference within the loop
    # tolerance the scalar program's Newton leaves (see test_codegen)
    tol = 10 * defaults.LOOP_TOL * (1 + V_REF)
    prog = compile_fast(short(path, 2.0))
    assert prog.vector() is not None, prog.vector_why
    ref = compile_patch(short(path, 2.0)).run()
    assert_same(ref, prog.run(), tol=tol, lamp_dt=1e-9)


def test_small_patches_stay_scalar():
    prog = compile_fast(short(ROOT / "patches/examples/oscillator.yaml"))
    assert prog.vector() is None and "fewer than" in prog.vector_why


def test_matrix_rows_are_the_component_equations():
    # each signal's row of S, and each rate's row of Dz, reproduce the component-by-component
    # evaluation at random states (small enough that nothing limits)
    p = short(ROOT / "patches/examples/spring_mass.yaml")
    prog = compile_fast(p)
    vec = VectorPath.build(prog)
    rng = np.random.default_rng(1)
    ref = compile_patch(short(ROOT / "patches/examples/spring_mass.yaml"))
    ref.reset(0.0)
    for _ in range(5):
        x = rng.uniform(-5, 5, prog.nstate)
        z = np.zeros(vec.nz)
        z[0] = 1.0
        r = vec._eval(0.3, x, z, prog.P)
        s = ref.evaluate(0.3, x)
        assert np.allclose(vec.S @ z, s, atol=1e-12 * V_REF)
        assert np.allclose(r[:prog.nstate], ref.deriv(0.3, x), atol=1e-12 * V_REF)


def test_affine_declaration_is_not_inherited_by_an_override():
    class Noisy(Summer):
        def output(self, t, u, x):
            return [-self.weighted_sum(u) + 0.01 * np.sin(t)]

    comp = Noisy("A99", {})
    assert declares_affine(Summer("A98", {})) and not declares_affine(comp)

"""The native backend (engine/native.py: the matrix form's RK4 segments as one numba function
per circuit structure) against the reference path, and its disk cache keyed by structure.

Same tolerances as the matrix form (tests/engine/test_vector.py): the native loop sums the
same products in another order, so equality is to rounding amplified by the patch's dynamics.
"""
from pathlib import Path

import numpy as np
import pytest

from analogsim import defaults
from analogsim.engine import compile_fast, compile_patch, native
from analogsim.engine.driver import has_events

from .test_codegen import EXAMPLES, MOORING, V_REF, assert_same, short
from .test_vector import NOT_VECTOR, forced

ROOT = Path(__file__).resolve().parents[2]

needs_numba = pytest.mark.skipif(not native.available(), reason="numba is not installed")


@needs_numba
@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.stem)
def test_every_example_natively_equals_reference(path):
    duration = 2.0 if path.stem == "lorenz" else 10.0
    make = lambda: short(path, duration)  # noqa: E731
    prog = forced(make)  # the matrix form (so the native backend) on small patches too
    if path.stem in NOT_VECTOR or has_events(prog.program):  # the driver locates events
        got = prog.run()
        assert "native (numba)" not in got.path
        return
    assert prog.native(prog.vector()) is not None, prog.native_why
    got = prog.run()
    assert "native (numba)" in got.path
    ref = compile_patch(make()).run()
    assert_same(ref, got, lamp_dt=compile_patch(make()).auto_step() if ref.overloads else None)


@needs_numba
@pytest.mark.parametrize("path", [p for p in MOORING if "dynamic" in p.stem], ids=lambda p: p.stem)
def test_mooring_patches_natively_equal_reference(path):
    tol = 10 * defaults.LOOP_TOL * (1 + V_REF)      # as test_vector: the scalar loop's Newton
    prog = compile_fast(short(path, 2.0))
    got = prog.run()
    assert "native (numba)" in got.path
    ref = compile_patch(short(path, 2.0)).run()
    assert_same(ref, got, tol=tol, lamp_dt=1e-9)


@needs_numba
def test_native_equals_the_numpy_matrix_form_on_a_mooring_patch():
    path = [p for p in MOORING if "dynamic_A" in p.stem][0]
    nat = compile_fast(short(path, 3.0)).run()
    prog = compile_fast(short(path, 3.0))
    prog.use_native = False
    ref = prog.run()
    assert "matrix form" in ref.path and "native (numba)" not in ref.path
    assert_same(ref, nat, tol=1e-9 * V_REF, lamp_dt=1e-12)


@needs_numba
def test_settings_are_parameters_not_structure():
    # two oscillators with different omega share one generated module (one compile, cached)
    a = forced(lambda: short(ROOT / "patches/examples/oscillator.yaml", 1.0, omega=1.0))
    b = forced(lambda: short(ROOT / "patches/examples/oscillator.yaml", 1.0, omega=2.0))
    na, nb = a.native(a.vector()), b.native(b.vector())
    assert na.kernel is nb.kernel
    assert na.path.parent == native.cache_dir() and na.path.read_text().startswith(native.HEADER)
    assert list(na.path.parent.glob("__pycache__/*.nbi"))      # numba's machine code kept
    ra, rb = a.run(), b.run()
    assert not np.allclose(ra.signal("I01"), rb.signal("I01"))   # the settings did differ


@needs_numba
def test_an_unwritable_cache_falls_back_to_numpy(tmp_path, monkeypatch):
    blocker = tmp_path / "not_a_folder"
    blocker.write_text("")
    monkeypatch.setenv("ANALOGSIM_CACHE", str(blocker))
    monkeypatch.setattr(native, "_MODULES", {})
    prog = forced(lambda: short(ROOT / "patches/examples/oscillator.yaml", 1.0))
    assert prog.native(prog.vector()) is None and "cache" in prog.native_why
    path = prog.run().path
    assert "matrix form" in path and "native (numba)" not in path


def test_without_numba_the_numpy_matrix_form_runs(monkeypatch):
    monkeypatch.setattr(native, "numba", None)
    prog = forced(lambda: short(ROOT / "patches/examples/oscillator.yaml", 1.0))
    got = prog.run()
    assert "native code not used: numba is not installed" in got.path
    assert_same(compile_patch(short(ROOT / "patches/examples/oscillator.yaml", 1.0)).run(), got)


@needs_numba
def test_native_calls_in_chunks_give_the_same_run(monkeypatch):
    # the driver calls the native backend at most NATIVE_CHUNK intervals at a time (its budget
    # check sees every record): chunk boundaries must not show in the record or the lamps
    path = ROOT / "patches/examples/oscillator.yaml"
    whole = forced(lambda: short(path, 3.0)).run()
    monkeypatch.setattr(defaults, "NATIVE_CHUNK", 7)
    chunked = forced(lambda: short(path, 3.0)).run()
    assert "native (numba)" in chunked.path
    assert_same(whole, chunked, tol=1e-12 * V_REF, lamp_dt=1e-12)

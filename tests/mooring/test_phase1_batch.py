"""Phase I batched: one page's Figure 24 circuit with a few T1 dial settings, run as one array
program (``engine.BatchProgram``), gives every case the result of its own single run on the
compiled path (``engine.compile_fast``), to rounding, and the same reduced static table.

The cases share the patch's structure (wiring and gains); only the T1 pot (``P0121``, set from
the named parameter ``T1``) differs, within a few percent of the design's T1, so the design's
scaling holds for all of them. Cascade relaxation (the short run, about 50 RK4 steps).
"""
from __future__ import annotations

import numpy as np
import pytest

from analogsim.engine import BatchProgram, compile_fast
from analogsim.mooring import phase1 as p1
from analogsim.mooring import statics as st

pytestmark = pytest.mark.slow  # module fixtures run whole mooring cases

PAGE = 38
FACTORS = (0.96, 1.0, 1.04)


@pytest.fixture(scope="module")
def batch():
    if not st.CONSTANTS_PATH.is_file():
        pytest.skip("fitted constants not found (tools/fit_constants.py)")
    consts = p1.constants()
    dsg = p1.design(p1.page_case(p1.load_page(PAGE)), consts, relax_mode="cascade")
    overrides = [{"T1": dsg.t1 * f} for f in FACTORS]
    batched = BatchProgram(p1.design_patches(dsg, overrides)).run()
    single = [compile_fast(p).run() for p in p1.design_patches(dsg, overrides)]
    return dsg, overrides, batched, single


@pytest.mark.slow
def test_batch_equals_single_compiled_runs(batch):
    dsg, overrides, batched, single = batch
    assert len(batched) == len(single) == len(FACTORS)
    for rb, rs in zip(batched, single):
        np.testing.assert_array_equal(rb.t, rs.t)
        assert rb.signals.keys() == rs.signals.keys()
        for name in rs.signals:
            np.testing.assert_allclose(rb.signals[name], rs.signals[name], rtol=0, atol=1e-6,
                                       err_msg=name)
        assert [o.signal for o in rb.overloads] == [o.signal for o in rs.overloads] == []


def test_batch_cases_differ_by_their_t1(batch):
    """The batch really ran three different cases: the tension read at node 1 follows T1."""
    dsg, overrides, batched, single = batch
    h1 = [p1.machine_run(dsg, r).table.tension[1] for r in batched]
    assert h1[0] < h1[1] < h1[2]
    for t, o in zip(h1, overrides):
        assert t == pytest.approx(o["T1"], rel=2e-3)


def test_batch_reduces_to_the_same_tables(batch):
    dsg, overrides, batched, single = batch
    for rb, rs, o in zip(batched, single, overrides):
        mb, ms = p1.machine_run(dsg, rb), p1.machine_run(dsg, rs)
        assert mb.converged and ms.converged
        assert mb.table.readings.keys() == ms.table.readings.keys()
        for key, v in ms.table.readings.items():
            # to one voltmeter digit (a difference of 1e-7 V may flip a last digit)
            assert abs(mb.table.readings[key] - v) <= 1.5e-4 * max(abs(v), 1e-30), key
        for col in ("x", "y", "length", "tension", "theta_deg"):
            a, b = np.asarray(getattr(mb.table, col)), np.asarray(getattr(ms.table, col))
            np.testing.assert_allclose(a, b, rtol=2e-4, atol=1e-9, err_msg=col)
        assert mb.table.t_anchor == pytest.approx(ms.table.t_anchor, rel=2e-4)
        assert mb.table.theta_anchor_deg == pytest.approx(ms.table.theta_anchor_deg, abs=0.01)
        # and the table is the static equilibrium at the dial's T1 (four-digit dials)
        sol = st.solve(dsg.coef, o["T1"])
        assert np.max(np.abs(mb.table.y - sol.y)) <= 2e-3 * np.max(np.abs(sol.y))

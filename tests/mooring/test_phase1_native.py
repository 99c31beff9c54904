"""The design's digital relaxation compiled by numba (``phase1_native``) against its numpy
path (``phase1_relax._relax_rows``), the reference: run by run the same arithmetic, so every
result (end time, settling time, steps, the diverged and slack flags, the offsets and the peak
of every quantity) is the same number, bit for bit, on the runs the designs of a node page
(3), a page that falls back to the cascade (36) and a 4-segment page (38) ask for: the
candidates' and step retries' runs, square-root integrators lagged, with and without a
reference, stopped by settling, by the stop fraction, by a slack rope or at t_max, or
diverging."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from analogsim.mooring import phase1 as p1
from analogsim.mooring import phase1_native, phase1_relax
from analogsim.mooring import statics as st

pytestmark = [pytest.mark.slow,  # three pages' designs, their runs twice (about a minute)
              pytest.mark.skipif(not phase1_native.available(), reason="numba not installed")]


@pytest.fixture(scope="module")
def asked():
    """Every (runs, N, mode) the designs ask of ``_relax_rows``."""
    if not st.CONSTANTS_PATH.is_file():
        pytest.skip("fitted constants not found (tools/fit_constants.py)")
    calls, rows = [], phase1_relax._relax_rows

    def spy(reqs, n, mode):
        calls.append((reqs, n, mode))
        return rows(reqs, n, mode)

    phase1_relax._relax_rows = spy
    try:
        cases = [p1.page_case(p1.load_page(pg), 10) for pg in (3, 36)]
        p1.design_many(cases, p1.constants())
        case, consts = p1.page_case(p1.load_page(38), 4), p1.constants()
        sol = p1.design_estimate(dataclasses.replace(case, segments=10), consts)
        coef4, t14 = p1.four_segment_coefficients(case, consts, sol)
        p1.design(case, consts, segments=4, coef=coef4, t1=t14)
    finally:
        phase1_relax._relax_rows = rows
    return calls


def numpy_path(reqs, n, mode, monkeypatch):
    with monkeypatch.context() as m:
        m.setattr(phase1_native, "available", lambda: False)
        return phase1_relax._relax_rows(reqs, n, mode)


def test_the_designs_ask_for_every_kind_of_run(asked):
    reqs = [r for rs, _, _ in asked for r in rs]
    assert {n for _, n, _ in asked} == {4, 10}
    assert {mode for _, _, mode in asked} == {"node", "cascade"}
    assert any(r["sqrt_rate"] is not None for r in reqs)


def variants(asked):
    """Runs beyond the designs' own: no reference, a stop fraction, no records, a step past
    the stability limit and a T1 too small to carry the rope (slack), massless nodes (the
    velocities not finite: diverged)."""
    reqs, n, mode = asked[0]
    r = reqs[0]
    return [([dict(r, ref=None, scales=None), dict(r, stop_rel=1e-3), dict(r, record=False),
              dict(r, h=50 * r["h"]), dict(r, t1=0.05 * r["t1"]),
              dict(r, m=0.0 * np.asarray(r["m"]))], n, mode)]


def test_compiled_relaxation_equals_the_numpy_path(asked, monkeypatch):
    ends = set()
    for reqs, n, mode in asked + variants(asked):
        got = phase1_relax._relax_rows(reqs, n, mode)
        want = numpy_path(reqs, n, mode, monkeypatch)
        for g, w in zip(got, want):
            for k in ("t", "settle", "steps", "diverged", "slack"):
                assert g[k] == w[k], k
            assert np.array_equal(g["y"], w["y"], equal_nan=True)
            for k in phase1_relax._PEAK_KEYS:
                assert np.array_equal(g["peaks"][k], w["peaks"][k], equal_nan=True), k
            ends.add("slack" if w["slack"] else "diverged" if w["diverged"] else
                     "settled" if w["settle"] is not None else "run")
    assert ends == {"settled", "run", "slack", "diverged"}

"""The static study batched (issue 11): the pages' designs go together (``design_many``: their
digital relaxation runs as rows of one array) and equal the designs one by one; the pages'
Figure 24 circuits differ only in pot settings and gains, which are parameters, so the
transcribed pages make two structures (node relaxation, and the cascade the design falls back
to), and the pages of one structure run as one ``BatchProgram`` with each case within 1e-9 of
full scale of its own single run (an open-loop amplifier's output: to its gain times
1e-13 V, the last bits of its input).

A page's own run (its duration, record interval and step from its design) differs from
page to page, and a batch shares its run section; here every page of a structure runs the
same 24 s of machine time (12 record intervals of 2 s; each page keeps its own RK4 step) from
its IC: the part of the relaxation where the node velocities are largest.
"""
from __future__ import annotations

import numpy as np
import pytest

from analogsim.engine import BatchProgram, compile_fast
from analogsim.engine.codegen import CodeGen
from analogsim.engine.compiler import compile_patch
from analogsim.mooring import phase1 as p1
from analogsim.mooring import statics as st

pytestmark = pytest.mark.slow  # the designs of all 30 transcribed pages (about 20 s)

#: pages designed one by one as well: node relaxation (3, 7, 58) and the two that fall back to
#: the cascade (36, 64), whose candidates and step retries run side by side in design_many
ONE_BY_ONE = (3, 7, 36, 58, 64)


@pytest.fixture(scope="module")
def designs():
    if not st.CONSTANTS_PATH.is_file():
        pytest.skip("fitted constants not found (tools/fit_constants.py)")
    pages = p1.transcribed_pages()
    cases = [p1.page_case(p1.load_page(pg), 10) for pg in pages]
    return pages, cases, p1.design_many(cases, p1.constants())


def test_designs_together_equal_designs_one_by_one(designs):
    pages, cases, many = designs
    assert not any(isinstance(d, BaseException) for d in many)
    for pg in ONE_BY_ONE:
        k = pages.index(pg)
        one = p1.design(cases[k], p1.constants())
        d = many[k]
        assert (d.relax, d.step, d.duration, d.settle_time) == \
            (one.relax, one.step, one.duration, one.settle_time), pg
        assert p1.patch_text(d) == p1.patch_text(one), pg
        for key, v in one.peaks.items():
            assert np.array_equal(np.asarray(d.peaks[key]), np.asarray(v)), (pg, key)


def test_pages_of_one_structure_batch_and_equal_their_single_runs(designs):
    pages, _, many = designs
    patches = [p1.load_design_patch(d) for d in many]
    for p in patches:
        p.run.duration, p.run.record_interval = 24.0, 2.0
    groups = {}
    for k, p in enumerate(patches):
        key = CodeGen(compile_patch(p), scalar=False).structure_key()
        groups.setdefault(key, []).append(k)
    assert len(groups) == 2                       # node and cascade, not one per page
    assert sorted(len(g) for g in groups.values()) == [2, 28]
    full = patches[0].machine.v_ref
    for members in groups.values():
        batched = BatchProgram([patches[k] for k in members]).run()
        for k, rb in zip(members, batched):
            rs = compile_fast(patches[k]).run()
            assert rb.t.shape == rs.t.shape and rb.signals.keys() == rs.signals.keys()
            for name, ref in rs.signals.items():
                comp = patches[k].components[name.split(".")[0]]
                # an open-loop (high-gain) amplifier's output is its gain (1e7) times the last
                # bits of its input: there, the input within 1e-13 V (1e-15 of full scale)
                tol = comp.open_loop_gain * 1e-13 if comp.type_name == "highgain" else 1e-9 * full
                worst = float(np.max(np.abs(rb.signals[name] - ref)))
                assert worst <= tol, f"page {pages[k]}, {name}: {worst:.3g} V"

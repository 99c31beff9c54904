"""The dynamic study's families batched (issue 11): the Figure 29 circuits of one Table 9 case
(one family: segments, material) at different waves differ only in pot settings, gains and
ICs, which are parameters, so every family is one structure; its cases run as one
``BatchProgram`` and each is within 1e-9 of full scale of its own single run.

Every family is covered, on a seeded sample of three of its eleven waves (the whole study
is 132 runs of up to 80 wave periods: too long for a test). A case's own run (whole wave
periods until the loops repeat) differs from wave to wave and a batch shares its run
section: here every case runs the same 2 s of machine time (32 record intervals of
0.0625 s; each case keeps its own RK4 step) from its pre-run IC.
"""
from __future__ import annotations

import random

import numpy as np
import pytest

from analogsim.engine import BatchProgram, compile_fast
from analogsim.engine.codegen import CodeGen
from analogsim.engine.compiler import compile_patch
from analogsim.mooring import phase2 as p2

pytestmark = pytest.mark.slow  # 36 designs (pre-runs) and their runs

SEED = 11
PER_FAMILY = 3
FAMILIES = "ABCDEFGHIJKL"


def family_patches(case):
    waves = random.Random(f"{SEED}{case}").sample(p2.STUDY_WAVES, PER_FAMILY)
    rows = [c for c in p2.study_cases(case, waves)]
    patches = []
    for c in rows:
        d = p2.design(case, float(c["height_ft"]), float(c["period_s"]), int(c["segments"]))
        p = p2.load_design_patch(d)
        p.run.duration, p.run.record_interval = 2.0, 0.0625
        patches.append(p)
    return waves, patches


@pytest.mark.parametrize("case", list(FAMILIES))
def test_family_is_one_structure_and_batches_as_its_single_runs(case):
    waves, patches = family_patches(case)
    keys = {CodeGen(compile_patch(p), scalar=False).structure_key() for p in patches}
    assert len(keys) == 1
    batched = BatchProgram(patches).run()
    assert all("one array program" in r.path for r in batched)
    full = patches[0].machine.v_ref
    for wave, p, rb in zip(waves, patches, batched):
        rs = compile_fast(p).run()
        assert rb.t.shape == rs.t.shape and rb.signals.keys() == rs.signals.keys()
        worst = max(float(np.max(np.abs(rb.signals[s] - rs.signals[s]))) for s in rs.signals)
        assert worst <= 1e-9 * full, f"case {case} {wave}: {worst:.3g} V"

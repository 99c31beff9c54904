"""One compiled Figure 29 program per case family, the case's values set on it
(analogsim/mooring/phase2_shared.py): the same machine as the case's own patch."""
from __future__ import annotations

import random
from pathlib import Path

import numpy as np
import pytest

from analogsim import sweep
from analogsim.mooring import multiplicity as mu
from analogsim.mooring import phase2
from analogsim.mooring.phase2_shared import (SharedPrograms, apply_document, document_layout,
                                              document_values)

STUDY = Path(__file__).resolve().parents[2] / "patches" / "studies" / "multiplicity.yaml"
#: the columns that time the case (wall and CPU seconds), not its result
TIMING = {"static_s", "prerun_s", "machine_s", "cpu_s"}


def _seeded_waves(count, seed=0):
    """The first ``count`` cases of the seeded multiplicity sample (whole static combinations,
    as ``benchmarks/bench_studies.py`` draws them) whose rest state has an equilibrium."""
    study = sweep.load_study(STUDY)
    cases, cf = study.cases(), study.case_function()
    block = cf.chunk_size
    keep = sorted(random.Random(seed).sample(range(len(cases) // block), 56))
    out = []
    for b in keep:
        values = mu.case_values(cases[b * block], cf.fixed)
        if mu._static_entry(values)[1] is None:
            out += [mu.case_values(c, cf.fixed) for c in cases[b * block:(b + 1) * block]]
        if len(out) >= count:
            return out[:count], cf.heights
    raise AssertionError("the sample has too few cases with an equilibrium")


def _design(values, heights):
    cm = mu.case_model(values)[0]
    H, P = float(values["height_ft"]), float(values["period_s"])
    peaks = mu._prerun_entry(cm, P, heights)[H]
    return phase2.design("MULT", H, P, mu.SEGMENTS, cm=cm.with_excitation(height=H, period=P),
                         peaks=peaks, ic="prerun")


def test_a_family_layout_gives_each_document_its_own_values():
    """The 5-ft wave's document laid out once (``document_layout``); the 15-ft and 50-ft waves'
    values evaluated on that layout equal those worked out from their own documents, and set
    on the 5-ft wave's loaded patch they make the case's own patch, setting for setting."""
    waves, heights = _seeded_waves(3)
    first, *others = [_design(v, heights) for v in waves]
    layout = document_layout(phase2.patch_document(first))
    patch = phase2.load_design_patch(first)
    for dsg in others:
        doc = phase2.patch_document(dsg)
        assert document_values(doc, layout) == document_values(doc)
        apply_document(patch, doc, layout)
        own = phase2.load_design_patch(dsg)
        for name, comp in own.components.items():
            assert patch.components[name].params == comp.params, name


def test_values_set_on_a_loaded_patch_are_the_loaded_patch_of_the_case():
    """The 5-ft wave's patch loaded, then the 15-ft and 50-ft waves' values set on it: every
    component setting, the run section, the parameters and the recorder scales equal those of
    the case's own patch."""
    waves, heights = _seeded_waves(3)
    first, *others = [_design(v, heights) for v in waves]
    patch = phase2.load_design_patch(first)
    for dsg in others:
        changed = apply_document(patch, phase2.patch_document(dsg))
        own = phase2.load_design_patch(dsg)
        assert changed > 0
        assert list(patch.components) == list(own.components)
        for name, comp in own.components.items():
            assert patch.components[name].params == comp.params, name
        assert patch.run == own.run
        assert patch.beta == own.beta and patch.parameters == own.parameters
        assert patch.recorders == own.recorders


@pytest.mark.slow
def test_shared_program_rows_equal_one_patch_per_case(monkeypatch):
    """The multiplicity rows of a worker's shared program and of one patch per case, on the
    nine waves of the seeded sample's first combination with an equilibrium: equal in every
    column but the timings (both print to the same precision)."""
    waves, heights = _seeded_waves(9)
    monkeypatch.setattr(mu, "_SHARED", SharedPrograms())
    shared = [mu.run_case(v, heights, shared=True) for v in waves]
    single = [mu.run_case(v, heights, shared=False) for v in waves]
    for a, b in zip(shared, single):
        assert {k: v for k, v in a.items() if k not in TIMING} == \
            {k: v for k, v in b.items() if k not in TIMING}


def _dense(m):
    return m.toarray() if hasattr(m, "toarray") else np.asarray(m)


def test_new_settings_refill_the_program_and_matrix_form_exactly_as_built_afresh():
    """Three waves' values set in turn on one compiled Figure 29 program: its parameters are
    those a fresh code generation gives, with the same generated text (one structure for the
    family), and its matrix form, refilled from the last one, equals a matrix form built
    afresh from the same settings in every number (exactly)."""
    from analogsim.engine.codegen import CodeGen
    from analogsim.engine.vector import VectorPath
    waves, heights = _seeded_waves(3)
    shared = SharedPrograms()
    texts = set()
    for dsg in (_design(v, heights) for v in waves):
        patch, fast = shared.program(dsg, phase2.patch_document(dsg))
        fast._build()
        fresh_gen = CodeGen(fast.program, scalar=True)
        assert fast.P == list(fresh_gen.param_values)
        assert fresh_gen.structure_key() == fast.gen.structure_key()
        texts.add(fast.gen.source)
        vec, fresh = fast.vector(), VectorPath.build(fast)
        for name in ("S", "Srec", "Dz", "Lz", "M", "thr", "thr_lamp", "scale", "watch_x",
                     "x_lo", "x_hi", "hold_mask", "nlk", "nl_thr"):
            a, b = _dense(getattr(vec, name)), _dense(getattr(fresh, name))
            assert a.dtype == b.dtype and np.array_equal(a, b), name
        assert len(vec.levels) == len(fresh.levels)
        for (_, ra, za), (_, rb, zb) in zip(vec.levels, fresh.levels):
            assert za == zb and (ra is None) == (rb is None)
            assert ra is None or np.array_equal(_dense(ra), _dense(rb))
        assert vec.source == fresh.source
    assert len(texts) == 1

"""The Phase II patch as data: equivalent to the text generator's, one structure per family."""
from pathlib import Path

import numpy as np

import analogsim
from analogsim.mooring import phase2 as p2
from analogsim.patch import load_patch_text

DATA = Path(__file__).resolve().parent / "data"


def _run(patch, duration):
    patch.run.duration = duration
    return analogsim.run(patch)


def test_builder_patch_runs_as_the_text_generators_within_1e9_of_full_scale():
    old = load_patch_text((DATA / "phase2_C_5ft_8s_text_generator.yaml").read_text())
    new = p2.load_design_patch(p2.design("C", 5, 8, 4, ic="rest"),
                               p2.patch_text(p2.design("C", 5, 8, 4, ic="rest"), periods=3))
    a, b = _run(old, 8.0), _run(new, 8.0)
    assert set(a.signals) == set(b.signals) and len(a.t) == len(b.t)
    worst = max(float(np.max(np.abs(a.signals[k] - b.signals[k]))) for k in a.signals)
    assert worst <= 1e-9 * 100.0


def test_one_structure_per_family_the_case_in_parameters():
    a = p2.patch_document(p2.design("C", 5, 8, 4, ic="rest"), periods=3)
    b = p2.patch_document(p2.design("C", 15, 12, 4, ic="rest"), periods=3)
    assert [k for k in a if a[k] != b[k]] == ["title", "parameters"]
    assert set(a["parameters"]) == set(b["parameters"])
    # every number of the case is a parameter: the text outside parameters: is the family's
    c = p2.patch_document(p2.design("C", 15, 8, 4, ic="prerun"), periods=3)
    assert c["components"]["SC1"].get("amplitude") == 100 and "R1" not in c["components"]

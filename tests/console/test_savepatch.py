""""Save patch": the dialled settings written back, loading and running as dialled."""
from pathlib import Path

import numpy as np
import pytest

import analogsim
from analogsim.console.machine import Machine
from analogsim.console.savepatch import default_target, save_patch
from analogsim.errors import PatchError

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "patches" / "examples"


def test_sheet_kept_only_the_turned_pots_edited(tmp_path):
    src = EXAMPLES / "vanderpol.yaml"
    m = Machine(src)
    original = m.settings()
    m.set_pot("P01", 0.8)
    m.set_pot("P05", 0.3)
    target = tmp_path / "vdp.yaml"
    assert save_patch(m.patch, m.settings(), target, original=original) == "edited"
    old, new = src.read_text().splitlines(), target.read_text().splitlines()
    changed = [(a, b) for a, b in zip(old, new) if a != b]
    assert len(old) == len(new) and len(changed) == 2  # comments, layout, P02's "=0.625*mu" kept
    assert all(b.split("#")[1] == a.split("#")[1] for a, b in changed)  # the comments too
    r_saved = analogsim.run(analogsim.load(target))
    patch = analogsim.load(src)
    patch.components["P01"].set_param("setting", 0.8)
    patch.components["P05"].set_param("setting", 0.3)
    r_dialled = analogsim.run(patch)
    for sig in r_dialled.signals:
        np.testing.assert_array_equal(r_saved.signals[sig], r_dialled.signals[sig])
    assert not [p for p in tmp_path.iterdir() if p.name != "vdp.yaml"]  # no temporary left


def test_template_pots_written_as_a_clean_dump(tmp_path):
    """Case C's pots come from a template (no line of their own): a clean YAML dump of the
    loaded patch, which loads with every setting as dialled and runs the same."""
    src = ROOT / "patches" / "mooring" / "dynamic_C_4seg.yaml"
    patch = analogsim.load(src)
    settings = {n: c.setting for n, c in patch.components.items() if c.type_name == "pot"}
    settings["P0101"] = 0.1234
    target = tmp_path / "c.yaml"
    assert save_patch(patch, settings, target) == "dumped"
    new = analogsim.load(target)
    assert {n: c.setting for n, c in new.components.items() if c.type_name == "pot"} == settings
    patch.components["P0101"].set_param("setting", 0.1234)
    patch.run.duration = new.run.duration = 4.0
    a, b = analogsim.run(patch), analogsim.run(new)
    for sig in a.signals:
        np.testing.assert_array_equal(a.signals[sig], b.signals[sig])


def test_default_target_keeps_the_original():
    assert default_target("patches/examples/lag.yaml") == Path("patches/examples/lag-console.yaml")


def test_never_over_a_folder(tmp_path):
    patch = analogsim.load(EXAMPLES / "lag.yaml")
    with pytest.raises(PatchError, match="not a regular file"):
        save_patch(patch, {}, tmp_path)
    with pytest.raises(PatchError, match="no such folder"):
        save_patch(patch, {}, tmp_path / "missing" / "x.yaml")

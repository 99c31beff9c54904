"""analogsim/scaling/pinned.py: what a problem file pins on the patch sheet, applied and checked."""
from pathlib import Path

import pytest

from analogsim.patch import load_patch_text
from analogsim.scaling import load_problem
from analogsim.scaling.factors import ScalingError
from analogsim.scaling.problem import ProblemError, load_problem_text
from analogsim.scaling.scale import scale_problem

ROOT = Path(__file__).resolve().parents[2]
PROBLEMS = ROOT / "patches" / "problems"


def derived(tmp_path, text, base="lag.yaml"):
    (tmp_path / base).write_text((PROBLEMS / base).read_text())
    p = tmp_path / "sheet.yaml"
    p.write_text(f"problem: 1\nbase: {base}\n" + text)
    return p


def test_base_merges_variables_and_keeps_the_equations(tmp_path):
    p = load_problem(derived(tmp_path, "variables:\n  y: {scale: 50, amplifier: I07}\n"))
    y = p.variables["y"]
    assert (y.max, y.scale, y.amplifier) == (1.0, 50.0, "I07")   # max from the base
    assert p.parameters == {"tau": 2.0, "u": 1.0} and p.t_end == 10


def test_pinned_scale_number_and_settings_reach_the_patch(tmp_path):
    s = scale_problem(load_problem(derived(tmp_path, """variables:
  y: {scale: 50, amplifier: I07}
sheet:
  parameters: [tau]
  numbers: {P01: P11}
  settings: {P11: "=1/tau", P02: "=0.5/tau"}
""")))
    doc = s.document()
    assert list(doc["components"]) == ["I07", "P02", "P11"]   # amplifiers first, by number
    assert doc["components"]["P11"]["setting"] == "=1/tau"
    assert doc["parameters"] == {"tau": 2.0}
    assert "I07 -> P11.in" in doc["wires"]
    assert s.sheet["variables"]["y"]["amplifier"] == "I07"
    assert s.sheet["variables"]["y"]["recovery"] == "y = I07 / 50"
    # the y pot 1/tau, the constant 0.5 u/tau (y at 50 V per unit, the constant 100 V)
    patch = load_patch_text(s.text())
    assert patch.components["P02"].setting == pytest.approx(0.25)
    assert patch.components["P11"].setting == pytest.approx(0.5)


@pytest.mark.parametrize("pin,words", [
    ('P01: 0.6', "setting 0.6 is 0.6 but the scaling gives 0.5"),
    ('P01: "=0.25*tau"', "at tau = 1.98 but the scaling gives 0.505"),   # right only at tau = 2
    ('P09: 0.5', "no unit P09"),
])
def test_a_wrong_pinned_setting_is_refused_with_the_unit_named(tmp_path, pin, words):
    p = load_problem(derived(tmp_path, f"sheet:\n  parameters: [tau]\n  settings:\n    {pin}\n"))
    with pytest.raises(ScalingError) as err:
        scale_problem(p)
    line = err.value.one_line()
    assert words in line and "sheet.yaml" in line and "\n" not in line


def test_a_parameter_set_coefficient_gets_a_pot_even_at_weight_one(tmp_path):
    """Van der Pol's mu (-V) term has weight 1 at mu = 1: a direct cord when mu is a number,
    a pot at 1.0000 when the sheet carries mu (so that the parameter has a dial)."""
    plain = scale_problem(load_problem(PROBLEMS / "examples" / "vanderpol.yaml"))
    assert plain.document()["components"]["P01"]["setting"] == "=mu"
    row = [c for c in plain.sheet["coefficients"] if c["term"] == "v': +1*v"][0]
    assert row["pot"] == "P01" and row["setting"] == 1.0


def test_numbers_that_collide_or_name_no_unit_are_refused(tmp_path):
    for numbers, words in (("{P01: P02}", "two units would be numbered P02"),
                           ("{P07: P01}", "P07 is not a unit of the generated patch")):
        p = load_problem(derived(tmp_path, f"sheet:\n  numbers: {numbers}\n"))
        with pytest.raises(ScalingError, match=words):
            scale_problem(p)


def test_base_mistakes_are_one_line(tmp_path):
    with pytest.raises(ProblemError, match="cannot read the base problem nosuch.yaml"):
        load_problem_text("problem: 1\nbase: nosuch.yaml\n", file=str(tmp_path / "a.yaml"))
    p = derived(tmp_path, "sheet:\n  parameters: [nosuch]\n")
    with pytest.raises(ProblemError, match="'nosuch' is not a parameter"):
        load_problem(p)


def test_compare_on_a_sheet_reads_the_pinned_amplifiers():
    """compare drops the sheet's dials (they hold for its own scaling) but reads x where the
    sheet numbers it (I02 for the spring-mass): the errors stay at the integration's floor."""
    from analogsim.scaling.compare import compare, parse_spec
    rows = compare(load_problem(PROBLEMS / "examples" / "spring_mass.yaml"),
                   [parse_spec("1"), parse_spec("0.5")])
    assert [r.scales["x"] for r in rows] == [100, 50]
    for r in rows:
        assert r.worst() < 1e-4    # % of full scale

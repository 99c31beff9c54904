"""analogsim scale / compare on the command line: files written whole, one-line errors."""
from pathlib import Path

import analogsim
from analogsim.cli import main

ROOT = Path(__file__).resolve().parents[2]
PROBLEMS = ROOT / "patches" / "problems"


def test_scale_writes_a_loadable_patch_and_its_sheet(tmp_path, capsys):
    out = tmp_path / "sm.yaml"
    assert main(["scale", str(PROBLEMS / "spring_mass.yaml"), "-o", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "v': -4*x" in printed and "10 x P03 0.4000" in printed
    patch = analogsim.load(out)
    assert patch.components["P03"].setting == 0.4
    sheet = analogsim.patch.read_yaml((tmp_path / "sm.scaling.yaml").read_bytes())
    assert sheet["variables"]["x"]["scale_v_per_unit"] == 100
    assert sheet["beta"] == 1 and sheet["problem_document"]["problem"] == 1
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]   # no temporaries


def test_scale_methods_and_options(tmp_path):
    for method in ("prerun", "optimise"):
        out = tmp_path / f"{method}.yaml"
        assert main(["scale", str(PROBLEMS / "predator_prey.yaml"), "--method", method,
                     "-o", str(out)]) == 0
        assert analogsim.run(analogsim.load(out)).overloads == []
    out = tmp_path / "slow.yaml"
    assert main(["scale", str(PROBLEMS / "lag.yaml"), "--beta", "10", "-o", str(out)]) == 0
    assert analogsim.load(out).beta == 10


def test_user_mistakes_are_one_line_and_exit_2(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("problem: 1\nequations:\n  - x' = -kk*x\ntime: {end: 1}\n")
    assert main(["scale", str(bad), "-o", str(tmp_path / "o.yaml")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0
    assert err.startswith(f"analogsim: error: {bad}:3: component equation x: field equations[0]")
    assert not (tmp_path / "o.yaml").exists()
    # no estimate and method bounds
    assert main(["scale", str(PROBLEMS / "duffing.yaml"), "--method", "bounds", "-o",
                 str(tmp_path / "d.yaml")]) == 2
    assert "field variables.x.max" in capsys.readouterr().err
    # never over something that is not a regular file
    (tmp_path / "dir.yaml").mkdir()
    assert main(["scale", str(PROBLEMS / "lag.yaml"), "-o", str(tmp_path / "dir.yaml")]) == 2
    assert "not a regular file" in capsys.readouterr().err
    # compare needs the problem: a hand-written patch has no scaling sheet
    assert main(["compare", str(ROOT / "patches" / "examples" / "lag.yaml"),
                 "--scalings", "1"]) == 2
    assert "scaling sheet" in capsys.readouterr().err
    assert main(["compare", str(PROBLEMS / "lag.yaml"), "--scalings", "amp=0"]) == 2
    capsys.readouterr()
    # a division whose denominator crosses zero
    div = tmp_path / "div.yaml"
    div.write_text("problem: 1\nvariables: {z: {max: 1}}\nequations:\n  - x = sin(t)\n"
                   "  - y = cos(t)\n  - z = x/y\ntime: {end: 3}\n")
    assert main(["scale", str(div), "--method", "prerun", "-o", str(tmp_path / "d.yaml")]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"analogsim: error: {div}: component equation z:") and \
        "positive" in err


def test_compare_a_scaled_patch_through_its_sheet(tmp_path, capsys):
    out = tmp_path / "lag.yaml"
    assert main(["scale", str(PROBLEMS / "lag.yaml"), "-o", str(out)]) == 0
    assert main(["compare", str(out), "--scalings", "0.5", "1", "beta=0.1",
                 "--out", str(tmp_path / "cmp")]) == 0
    printed = capsys.readouterr().out
    assert printed.count("overloads -") == 3
    for name in ("compare.csv", "compare.png", "summary.txt"):
        assert (tmp_path / "cmp" / name).stat().st_size > 0
    summary = (tmp_path / "cmp" / "summary.txt").read_text()
    assert summary.count("peaks (% of reference): I01 ") == 3

"""Class 8 of issue 12: a high-gain loop of the wrong sign was solved silently. The division
patch with its loop sign reversed returned a finite quotient with no lamp; on the machine that
loop regenerates and the amplifier runs to its limit. Now ``check`` and ``run`` report it as an
overload of that amplifier, naming it (engine/stability.py)."""
from .cli import EX, analogsim


def reversed_division(tmp_path):
    p = tmp_path / "reversed.yaml"
    p.write_text((EX / "division.yaml").read_text().replace("  - -REF -> P01",
                                                             "  - +REF -> P01"))
    return p


def test_check_names_the_regenerative_amplifier(tmp_path):
    r = analogsim("check", reversed_division(tmp_path))
    assert r.returncode == 0, r.stderr
    assert "OVERLOAD (regenerative loop) A01:" in r.stdout
    assert "runs to its limit" in r.stdout


def test_run_lamps_the_regenerative_amplifier(tmp_path):
    r = analogsim("run", reversed_division(tmp_path))
    assert r.returncode == 0, r.stderr
    assert "OVERLOAD lamps: 1" in r.stdout
    assert "A01.out        first at 0 s" in r.stdout and "REGENERATIVE A01:" in r.stdout


def test_the_division_as_patched_has_no_lamp():
    r = analogsim("run", EX / "division.yaml")
    assert r.returncode == 0, r.stderr
    assert "Overload lamps: none" in r.stdout and "REGENERATIVE" not in r.stdout

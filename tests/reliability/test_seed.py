"""Class 12 of issue 12: ``--seed -1`` was accepted on the command line but refused in a
profile. Both now go through ``realism.profile.check_seed``: a whole number from 0 to 2**64-1."""
import pytest

from .cli import analogsim, small_patch


@pytest.mark.parametrize("seed", ["-1", "1.5", str(2 ** 70), "x"])
def test_the_same_seeds_are_refused_on_the_command_line_and_in_a_profile(tmp_path, seed):
    r = analogsim("run", small_patch(tmp_path), "--realism", "pace-231r", "--seed", seed)
    cli_line = r.one_line_error(2, "seed must be a whole number from 0 to 18446744073709551615")
    prof = tmp_path / "prof.yaml"
    value = seed if seed != "x" else '"x"'
    prof.write_text(f"realism: 1\nname: p\nseed: {value}\neffects: {{}}\n")
    r = analogsim("run", small_patch(tmp_path), "--realism", prof)
    prof_line = r.one_line_error(2, "prof.yaml:3", "field seed")
    assert cli_line.split("seed must")[1][:40] == prof_line.split("seed must")[1][:40]


def test_a_good_seed_is_taken_by_both(tmp_path):
    r = analogsim("run", small_patch(tmp_path), "--realism", "pace-231r", "--seed", "7")
    assert r.returncode == 0, r.stderr
    prof = tmp_path / "prof.yaml"
    prof.write_text("realism: 1\nname: p\nseed: 18446744073709551615\neffects: {}\n")
    r = analogsim("run", small_patch(tmp_path), "--realism", prof)
    assert r.returncode == 0, r.stderr

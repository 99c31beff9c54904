"""Class 7 of issue 12: nonsense accepted. ``mooring static ... --t1 1e308`` printed a table of
309-digit numbers. Every numeric mooring input is now checked against the range the model
holds, the report's own range named in the one-line refusal."""
import pytest

from .cli import analogsim

STATIC = ["mooring", "static", "--material", "steel", "--diameter", "0.5", "--profile", "3",
          "--depth", "18000"]


@pytest.mark.parametrize("t1", ["1e308", "1e-300", "nan", "1e6"])
def test_t1_outside_the_model_is_refused(t1):
    r = analogsim(*STATIC, "--t1", t1, timeout=60)
    line = r.one_line_error(2, "field --t1", "T1")
    assert len(line) < 300 and r.stdout == ""


@pytest.mark.parametrize("args, option", [
    (["--height", "0", "--period", "16"], "--height"),
    (["--height", "-5", "--period", "16"], "--height"),
    (["--height", "15", "--period", "0.1"], "--period"),
    (["--height", "15", "--period", "16", "--periods", "1e9"], "--periods"),
    (["--height", "15", "--period", "16", "--design-height", "1e4"], "--design-height"),
])
def test_wave_inputs_outside_the_model_are_refused(args, option):
    r = analogsim("mooring", "dynamic", "--case", "A", *args, timeout=60)
    r.one_line_error(2, f"field {option}", "the report covered")


@pytest.mark.parametrize("args, words", [
    (["--depth", "1e308", "--t1", "10000"], "depth"),
    (["--depth", "18000", "--diameter", "1e308", "--t1", "10000"], "diameter"),
])
def test_depth_and_diameter_are_the_reports_own(args, words):
    base = ["mooring", "static", "--material", "steel", "--profile", "3"]
    if "--diameter" not in args:
        base += ["--diameter", "0.5"]
    r = analogsim(*base, *args, timeout=60)
    r.one_line_error(2, words)


def test_segments_are_the_reports_own():
    r = analogsim(*STATIC, "--t1", "10000", "--segments", "1000000", timeout=60)
    r.one_line_error(2, "segments")

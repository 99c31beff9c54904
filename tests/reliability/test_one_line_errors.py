"""Class 6 of issue 12: tracebacks instead of one line, at about twelve sites. Each site is
replayed here (the output-path sites with their files in test_special_outputs.py); every one is
now one line with exit status 2. The program's own failure is one line too, exit status 1, with
its traceback in a log file it names."""
import re
import subprocess
import sys

import pytest

from .cli import EX, analogsim, env, small_patch


def test_a_400_digit_set_value(tmp_path):
    r = analogsim("run", EX / "oscillator.yaml", "--set", "omega=" + "1" * 400)
    r.one_line_error(2, "field omega", "400 characters")
    r = analogsim("run", EX / "oscillator.yaml", "--set", "omega=1e400")
    r.one_line_error(2, "field omega", "not a finite number")


@pytest.mark.parametrize("run, field", [
    ("run: {duration: 1, record_interval: 1.0e-9}", "run.record_interval"),
    ("run: {duration: 1, method: adaptive, rtol: 1.0e-300}", "run.rtol"),
    ("run: {duration: 1, method: adaptive, atol: 1.0e-300}", "run.atol"),
])
def test_run_settings_past_their_bounds(tmp_path, run, field):
    r = analogsim("run", small_patch(tmp_path, run=run), timeout=60)
    r.one_line_error(2, "p.yaml", f"field {field}")


def test_out_naming_a_file_and_o_naming_a_folder(tmp_path):
    f = tmp_path / "f"
    f.write_text("x")
    analogsim("run", small_patch(tmp_path), "--out", f).one_line_error(2, "not a folder")
    (tmp_path / "d.png").mkdir()
    analogsim("draw", EX / "lag.yaml", "-o", tmp_path / "d.png").one_line_error(2, "a folder")


def test_a_label_matplotlib_cannot_parse_is_drawn_as_written(tmp_path):
    rec = "recorders:\n  stripchart: {channels: [{signal: I01, label: x_$$}]}\n"
    r = analogsim("run", small_patch(tmp_path, recorders=rec), "--out", tmp_path / "o")
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "o" / "stripchart.png").stat().st_size > 1000


def test_a_wave_height_of_1e308():
    r = analogsim("mooring", "dynamic", "--case", "A", "--height", "1e308", "--period", "16")
    r.one_line_error(2, "field --height")


def test_a_binary_or_unreadable_realism_file(tmp_path):
    binary = tmp_path / "r.yaml"
    binary.write_bytes(bytes(range(256)))
    r = analogsim("run", small_patch(tmp_path), "--realism", binary)
    r.one_line_error(2, "r.yaml:1", "binary")
    r = analogsim("run", small_patch(tmp_path), "--realism", tmp_path)
    r.one_line_error(2, "a folder")


def test_argparse_refusals_are_one_line():
    analogsim("run").one_line_error(2, "required")
    analogsim("run", EX / "lag.yaml", "--method", "euler").one_line_error(2, "--method")
    analogsim("nosuch").one_line_error(2, "invalid choice")


CRASH = """
import sys
import analogsim.cli as cli
def boom(args):
    raise {exc}("a fault planted by the test")
cli.cmd_check = boom
sys.exit(cli.program(["check", sys.argv[1]]))
"""


@pytest.mark.parametrize("exc", ["ZeroDivisionError", "MemoryError", "KeyError"])
def test_the_programs_own_failure_is_one_line_and_a_log(tmp_path, exc):
    logs = tmp_path / "logs"
    r = subprocess.run([sys.executable, "-c", CRASH.format(exc=exc), str(EX / "lag.yaml")],
                       capture_output=True, text=True, timeout=120,
                       env=env(ANALOGSIM_LOG_DIR=str(logs)))
    assert r.returncode == 1, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("analogsim: error: "), r.stderr
    assert "Traceback" not in r.stderr
    log = re.search(r"traceback in (\S+\.log)", lines[0]).group(1)
    text = open(log).read()
    assert "Traceback" in text and exc in text and "a fault planted by the test" in text

"""The command line: runs write their records whole, every user mistake is one line + exit 2."""
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from analogsim import cli
from analogsim.errors import AnalogsimError

ROOT = Path(__file__).resolve().parents[1]
EX = ROOT / "patches" / "examples"


def analogsim(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "analogsim.cli", *map(str, args)],
                          capture_output=True, text=True, cwd=cwd, timeout=300)


@pytest.mark.slow
def test_run_writes_records_and_summary(tmp_path):
    out = tmp_path / "osc"
    r = analogsim("run", EX / "oscillator.yaml", "--set", "omega=2", "--out", out)
    assert r.returncode == 0, r.stderr
    for name in ("traces.csv", "stripchart.png", "xy.png", "printout.txt"):
        assert (out / name).stat().st_size > 0
    assert "Overload lamps: none" in r.stdout
    assert "I02.out" in r.stdout and "Peak |V|" in r.stdout
    assert not [p for p in out.iterdir() if p.name.startswith(".")]  # no temp left


def test_run_reports_overload(tmp_path):
    r = analogsim("run", EX / "misscaled.yaml")
    assert r.returncode == 0
    assert "OVERLOAD lamps: 1" in r.stdout and "I01.out" in r.stdout


def test_check_prints_inventory_loops_and_static_values():
    r = analogsim("check", EX / "division.yaml")
    assert r.returncode == 0, r.stderr
    assert "servo_multiplier" in r.stdout and "loop 1: A01, SM1" in r.stdout
    assert "A02.out" in r.stdout and "+30.0000" in r.stdout


@pytest.mark.slow
def test_draw(tmp_path):
    r = analogsim("draw", EX / "vanderpol.yaml", "-o", tmp_path / "v.svg")
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "v.svg").read_text().startswith("<?xml")


BAD = {
    "unknown type": ("components:\n  A01: {type: sumer}\n", "A01"),
    "unknown port": ("components:\n  A01: {type: summer}\nwires:\n  - +REF -> A01.in9\n", "A01"),
    "dangling": ("components:\n  A01: {type: summer}\nwires:\n  - A07 -> A01.in1\n", "A07"),
    "doubly driven": ("components:\n  A01: {type: summer}\nwires:\n  - +REF -> A01.in1\n"
                      "  - -REF -> A01.in1\n", "A01"),
    "pot setting": ("components:\n  P01: {type: pot, setting: 1.2}\n", "P01"),
    "gain": ("components:\n  A01: {type: summer, gains: {in1: 5}}\n", "A01"),
    "missing IC": ("components:\n  I01: {type: integrator}\n", "I01"),
}


def patch_text(body):
    return "analogsim: 1\ntitle: bad\n" + body + "run: {duration: 1.0}\n"


@pytest.mark.slow
@pytest.mark.parametrize("case", sorted(BAD))
def test_every_validation_error_is_one_line_exit_2(tmp_path, case):
    body, comp = BAD[case]
    f = tmp_path / "bad.yaml"
    f.write_text(patch_text(body))
    for cmd in ("run", "check"):
        r = analogsim(cmd, f)
        assert r.returncode == 2
        lines = r.stderr.strip().splitlines()
        assert len(lines) == 1, r.stderr
        assert "Traceback" not in r.stderr
        assert "bad.yaml" in lines[0] and comp in lines[0]
        assert r.stdout == ""


@pytest.mark.slow
def test_patch_bigger_than_machine_is_refused(tmp_path):
    comps = "".join(f"  I{i:02d}: {{type: integrator, ic: 0}}\n" for i in range(1, 42))
    f = tmp_path / "big.yaml"
    f.write_text(patch_text("components:\n" + comps))
    r = analogsim("run", f)
    assert r.returncode == 2
    assert "41 integrators" in r.stderr and "pace-231r-large" in r.stderr
    r = analogsim("run", f, "--machine", "pace-231r-large")
    assert r.returncode == 0, r.stderr


@pytest.mark.slow
def test_bad_set_and_missing_file(tmp_path):
    r = analogsim("run", EX / "oscillator.yaml", "--set", "omega")
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1
    r = analogsim("run", EX / "oscillator.yaml", "--set", "nosuch=1")
    assert r.returncode == 2 and "nosuch" in r.stderr
    r = analogsim("run", tmp_path / "absent.yaml")
    assert r.returncode == 2 and "absent.yaml" in r.stderr


def test_results_written_whole_or_not_at_all(tmp_path, monkeypatch):
    # a writer that fails half-way leaves no file of that run in the output folder
    import analogsim.recorders as rec

    def boom(result, folder):
        (Path(folder) / "traces.csv").write_text("half")
        raise OSError("disk full")

    monkeypatch.setattr(rec, "write_all", boom)
    out = tmp_path / "o"
    with pytest.raises(OSError):
        cli.main(["run", str(EX / "lag.yaml"), "--out", str(out)])
    assert not (out / "traces.csv").exists()


# -- property: mutated patches and garbage are answered by a run or a one-line error -----------
SMALL = (EX / "lag.yaml").read_text()
MUTATIONS = ["setting: 1.5", "setting: -0.1", "setting: abc", "type: nosuch", "gains: {in1: 3}",
             "ic: 1000", "I01 -> P01.in", "P01 -> I01.in7", "duration: -1", "duration: 0.5",
             "-REF -> P02, P02", "tau: 0", "tau: 1e308", "record_interval: 0", "time_scale: 7",
             "{", "]", "\t", "- - -", "analogsim: 2", ": :", "components: 3", "wires: {a: 1}"]


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.tuples(st.integers(0, 60), st.sampled_from(MUTATIONS)), max_size=3),
       st.binary(max_size=40))
def test_mutated_patches_run_or_fail_in_one_line(tmp_path_factory, edits, junk):
    lines = SMALL.splitlines()
    for pos, text in edits:
        if lines:
            lines[pos % len(lines)] = text
    text = "\n".join(lines)
    if junk and edits and edits[0][0] % 5 == 0:
        text = junk.decode("latin-1")
    f = tmp_path_factory.mktemp("m") / "m.yaml"
    f.write_text(text, encoding="utf-8", errors="surrogateescape")
    try:
        patch = __import__("analogsim").load(f)
        patch.run.duration = min(patch.run.duration, 0.2)
        __import__("analogsim").run(patch)
    except AnalogsimError as err:
        assert "\n" not in err.one_line()


@pytest.mark.slow
def test_realism_profile_on_the_command_line(tmp_path):
    a = analogsim("run", EX / "spring_mass.yaml", "--realism", "pace-231r", "--seed", "3",
                  "--out", tmp_path / "a")
    b = analogsim("run", EX / "spring_mass.yaml", "--realism", "pace-231r", "--seed", "3",
                  "--out", tmp_path / "b")
    assert a.returncode == 0 and b.returncode == 0, a.stderr
    assert (tmp_path / "a" / "traces.csv").read_text() == (tmp_path / "b" / "traces.csv").read_text()
    ideal = analogsim("run", EX / "spring_mass.yaml", "--realism", "ideal", "--out", tmp_path / "i")
    assert (tmp_path / "i" / "traces.csv").read_text() != (tmp_path / "a" / "traces.csv").read_text()
    bad = analogsim("run", EX / "spring_mass.yaml", "--realism", "nosuch")
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1


HEAVY = ("matplotlib", "scipy", "dask", "distributed", "analogsim.mooring")


def _modules_after(*argv):
    """The top-level modules a fresh interpreter holds after ``analogsim ARGV``."""
    code = ("import sys; from analogsim.cli import main; code = main(sys.argv[1:]); "
            "print(' '.join(sorted(sys.modules))); sys.exit(code)")
    r = subprocess.run([sys.executable, "-c", code, *map(str, argv)], capture_output=True,
                       text=True, cwd=ROOT, timeout=300)
    assert r.returncode == 0, r.stderr
    return set(r.stdout.split("\n")[-2].split())


@pytest.mark.parametrize("argv", [("check", EX / "oscillator.yaml"),
                                  ("run", EX / "oscillator.yaml")])
def test_start_up_imports_only_what_the_command_needs(argv):
    loaded = _modules_after(*argv)
    assert not [m for m in HEAVY if m in loaded], sorted(m for m in HEAVY if m in loaded)


def test_mooring_commands_keep_their_own_parser():
    r = analogsim("mooring", "--help")
    assert r.returncode == 0 and "static" in r.stdout and "dynamic" in r.stdout
    r = analogsim("mooring", "dynamic", "--case", "Q", "--height", "5", "--period", "4")
    assert r.returncode == 2 and "--case" in r.stderr and "Traceback" not in r.stderr
    r = analogsim("mooring", "static", "--nonsense")
    assert r.returncode == 2 and "unrecognized arguments: --nonsense" in r.stderr

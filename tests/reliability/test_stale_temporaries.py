"""Class 11 of issue 12: temporary folders left by a killed run were never cleaned.

A run gathers its files in ``OUT/.analogsim-PID-*`` and moves them into place at the end; a run
killed (SIGKILL) in between leaves that folder. The next result written into the folder
removes every temporary whose process is dead, and none of a live one."""
import os
import signal
import subprocess
import sys
import time

from .cli import analogsim, env, leftovers, small_patch

HOLD_OPEN = """
import sys, time
from analogsim.output import OutputDir
with OutputDir(sys.argv[1]) as tmp:
    (tmp / "traces.csv").write_text("half a table")
    print(tmp, flush=True)
    time.sleep(600)
"""


def test_a_killed_runs_temporary_folder_is_removed_by_the_next_run(tmp_path):
    out = tmp_path / "o"
    victim = subprocess.Popen([sys.executable, "-c", HOLD_OPEN, str(out)], env=env(),
                              stdout=subprocess.PIPE, text=True)
    tmp = victim.stdout.readline().strip()
    assert os.path.isdir(tmp) and leftovers(out)
    # a live run's temporary is left alone
    r = analogsim("run", small_patch(tmp_path), "--out", out)
    assert r.returncode == 0, r.stderr
    assert leftovers(out) == [tmp]
    victim.send_signal(signal.SIGKILL)
    victim.wait(30)
    assert os.path.isdir(tmp)  # what the kill leaves
    r = analogsim("run", small_patch(tmp_path), "--out", out)
    assert r.returncode == 0, r.stderr
    assert leftovers(out) == []
    assert (out / "traces.csv").read_text().startswith("t")


def test_stale_temporary_files_beside_a_single_output_are_removed(tmp_path):
    dead = 2 ** 22 + 4321  # above Linux's largest pid: no such process
    stale_file = tmp_path / f".analogsim-{dead}-d.svg.abc123"
    stale_file.write_text("half")
    old = tmp_path / ".analogsim-oldstyle"  # no pid in the name: stale when an hour old
    old.mkdir()
    hour_ago = time.time() - 7200
    os.utime(old, (hour_ago, hour_ago))
    fresh = tmp_path / ".analogsim-fresh"
    fresh.mkdir()
    from .cli import EX
    r = analogsim("draw", EX / "oscillator.yaml", "-o", tmp_path / "d.svg")
    assert r.returncode == 0, r.stderr
    assert not stale_file.exists() and not old.exists()
    assert fresh.exists()  # may belong to an older analogsim still running

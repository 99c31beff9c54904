"""Running the ``analogsim`` program as a user does, under limits: a subprocess with its
address space capped (RLIMIT_AS), optionally its file sizes capped (RLIMIT_FSIZE: a full disk
for every file it writes), and a wall-clock timeout. Each attack of issue 12 is replayed this
way by the modules of this package."""
import os
import resource
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
EX = ROOT / "patches" / "examples"
#: address space the program may take (bytes): far below what the attacks asked for
MEMORY_LIMIT = 3 * 1024 ** 3


@dataclass
class Run:
    returncode: int
    stdout: str
    stderr: str
    seconds: float

    @property
    def lines(self):
        return [ln for ln in self.stderr.splitlines() if ln.strip()]

    def one_line_error(self, status=2, *words):
        """The run failed with ``status`` and printed exactly one line, naming ``words``."""
        assert self.returncode == status, (self.returncode, self.stderr[-2000:])
        assert len(self.lines) == 1, self.stderr[-2000:]
        assert self.lines[0].startswith("analogsim: "), self.stderr
        assert "Traceback" not in self.stderr
        for w in words:
            assert w in self.stderr, (w, self.stderr)
        return self.lines[0]


def env(**extra):
    e = dict(os.environ)
    e["PYTHONPATH"] = str(ROOT) + os.pathsep + e.get("PYTHONPATH", "")
    e.setdefault("MPLBACKEND", "Agg")
    e["OPENBLAS_NUM_THREADS"] = "1"
    e["OMP_NUM_THREADS"] = "1"
    e.update(extra)
    return e


def _limits(memory, fsize):
    def apply():
        resource.setrlimit(resource.RLIMIT_AS, (memory, memory))
        if fsize is not None:
            signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # a write past it fails (EFBIG)
            resource.setrlimit(resource.RLIMIT_FSIZE, (fsize, fsize))
        os.setsid()  # its own process group: the test can kill it and its workers
    return apply


def command(*args):
    return [sys.executable, "-m", "analogsim.cli", *map(str, args)]


def analogsim(*args, timeout=120, memory=MEMORY_LIMIT, fsize=None, cwd=None, stdout=None,
              **extra_env):
    """Run ``analogsim ARGS`` to its end under the limits; -> Run."""
    t0 = time.monotonic()
    r = subprocess.run(command(*args), stdout=stdout if stdout is not None else subprocess.PIPE,
                       stderr=subprocess.PIPE, text=True, timeout=timeout, cwd=cwd,
                       env=env(**extra_env), preexec_fn=_limits(memory, fsize))
    return Run(r.returncode, r.stdout or "", r.stderr, time.monotonic() - t0)


def start(*args, memory=MEMORY_LIMIT, cwd=None, **extra_env):
    """Start ``analogsim ARGS`` in its own process group; -> Popen."""
    return subprocess.Popen(command(*args), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, cwd=cwd, env=env(**extra_env),
                            preexec_fn=_limits(memory, None))


def leftovers(folder):
    """Temporary files and folders of analogsim left in ``folder`` (recursively)."""
    return sorted(str(p) for p in Path(folder).rglob(".analogsim-*"))


def small_patch(tmp_path, name="p.yaml", extra_components="", run="run: {duration: 1.0}",
                recorders=""):
    """A small valid patch (a lag) written to ``tmp_path / name``."""
    text = (f"analogsim: 1\ntitle: lag\nmachine: pace-231r\ncomponents:\n"
            f"  I01: {{type: integrator, ic: 0}}\n  P01: {{type: pot, setting: 0.5}}\n"
            f"{extra_components}wires:\n  - -REF -> I01.in1\n  - I01 -> P01\n"
            f"{recorders}{run}\n")
    path = tmp_path / name
    path.write_text(text)
    return path

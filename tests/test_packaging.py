"""Packaging: --version, python -m analogsim, the example patches installed with the package,
``analogsim examples``, and the README's Python snippet from any folder."""
import os
import re
import subprocess
import sys
import tomllib
from fnmatch import fnmatch
from pathlib import Path

import pytest

import analogsim
from analogsim import cli, examples

ROOT = Path(__file__).resolve().parents[1]


def run_module(*args, cwd=None):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run([sys.executable, "-m", "analogsim", *map(str, args)], cwd=cwd,
                          capture_output=True, text=True, timeout=120, env=env)


def test_version_is_the_projects(capsys):
    version = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
    assert analogsim.__version__ == version
    with pytest.raises(SystemExit) as exc:
        cli.main(["--version"])
    assert exc.value.code == 0
    assert capsys.readouterr().out.strip() == f"analogsim {version}"


def test_python_dash_m_analogsim(tmp_path):
    r = run_module("--version", cwd=tmp_path)
    assert r.returncode == 0 and r.stdout.strip() == f"analogsim {analogsim.__version__}"
    r = run_module("check", examples.example_path("oscillator"), cwd=tmp_path)
    assert r.returncode == 0 and "Static check" in r.stdout


def repo_patches():
    return sorted(f"{d}/{p.stem}" for d in examples.FOLDERS
                  for p in (ROOT / "patches" / d).glob("*.yaml"))


def test_every_example_and_mooring_patch_is_package_data():
    assert [n for n, _ in examples.list_examples()] == repo_patches()
    assert examples.root().resolve() == (ROOT / "patches").resolve()
    globs = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"][
        "package-data"]["analogsim"]
    for name in repo_patches():
        rel = f"patches/{name}.yaml"
        assert any(fnmatch(rel, g) for g in globs), rel


def test_examples_list_and_copy(tmp_path, capsys):
    assert cli.main(["examples"]) == 0
    listed = capsys.readouterr().out.splitlines()
    assert [line.split()[0] for line in listed] == repo_patches()
    assert any("Damped spring-mass" in line for line in listed)
    dest = tmp_path / "mine"
    assert cli.main(["examples", "copy", str(dest)]) == 0
    capsys.readouterr()
    copied = sorted(f"{p.parent.name}/{p.stem}" for p in dest.glob("*/*.yaml"))
    assert copied == repo_patches()
    assert (dest / "examples/oscillator.yaml").read_bytes() == \
        (ROOT / "patches/examples/oscillator.yaml").read_bytes()
    # a second copy would overwrite: refused, one line, exit 2, nothing changed
    (dest / "examples/oscillator.yaml").write_text("mine")
    assert cli.main(["examples", "copy", str(dest)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "will not overwrite" in err[0]
    assert (dest / "examples/oscillator.yaml").read_text() == "mine"
    assert cli.main(["examples", "copy"]) == 2


def test_example_path_names_and_unknown():
    assert examples.example_path("spring_mass").name == "spring_mass.yaml"
    assert examples.example_path("patches/mooring/static_4seg.yaml").name == "static_4seg.yaml"
    with pytest.raises(analogsim.PatchError, match="no example 'nope'.*examples/oscillator"):
        examples.example_path("nope")


def test_readme_python_snippet_runs_from_any_folder(tmp_path):
    text = (ROOT / "README.md").read_text()
    snippet = re.search(r"## From Python\s+```python\n(.*?)```", text, re.S).group(1)
    env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
    r = subprocess.run([sys.executable, "-c", snippet], cwd=tmp_path, capture_output=True,
                       text=True, timeout=120, env=env)
    assert r.returncode == 0, r.stderr
    assert "Static check" in r.stdout


def test_compile_fast_at_top_level():
    patch = analogsim.load(analogsim.example_path("oscillator"))
    fast = analogsim.compile_fast(patch).run()
    ref = analogsim.compile(patch).run()
    assert abs(fast.final("I01") - ref.final("I01")) < 1e-6

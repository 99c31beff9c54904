"""Class 9 of issue 12: ``check`` was quadratic in the number of components before it refused
a patch that does not fit (100,000 template instances: past 120 s), and ``draw`` never checked
the fit (10,000 instances: 89 s, 2.5 GB). Now a patch whose templates expand past
``defaults.MAX_COMPONENTS`` is refused before the copies are built, and ``check`` and ``draw``
refuse a patch that does not fit before they analyse or lay it out."""
import pytest

from .cli import analogsim


def instances_patch(tmp_path, n):
    values = ", ".join(str(i) for i in range(1, n + 1))
    p = tmp_path / f"many{n}.yaml"
    p.write_text("analogsim: 1\ntemplates:\n  lag:\n    parameters: [n]\n    components:\n"
                 "      I{n}: {type: integrator, ic: 0}\n"
                 f"instances:\n  - {{template: lag, n: [{values}]}}\nrun: {{duration: 1}}\n")
    return p


def test_100000_instances_are_refused_before_they_are_built(tmp_path):
    p = instances_patch(tmp_path, 100_000)
    for cmd in (("check", p), ("draw", p, "-o", tmp_path / "d.svg")):
        r = analogsim(*cmd, timeout=120, memory=2 * 1024 ** 3)
        r.one_line_error(2, f"{p.name}:8", "more than 20,000 components")
        assert r.seconds < 60  # the schema check of a 100,000-item list is most of it


@pytest.mark.parametrize("cmd", ["check", "draw"])
def test_10000_instances_that_do_not_fit_are_refused_before_the_work(tmp_path, cmd):
    p = instances_patch(tmp_path, 10_000)
    extra = ("-o", tmp_path / "d.svg") if cmd == "draw" else ()
    r = analogsim(cmd, p, *extra, timeout=120, memory=2 * 1024 ** 3)
    r.one_line_error(2, "does not fit", "10000 integrators")
    assert r.seconds < 60 and not (tmp_path / "d.svg").exists()

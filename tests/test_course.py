"""docs/course/: every lesson's patch runs and every stated answer is what the machine gives."""
import math
import re
from pathlib import Path

import numpy as np
import pytest

import analogsim
from analogsim.engine import describe_loops

ROOT = Path(__file__).resolve().parents[1]
COURSE = ROOT / "docs" / "course"
PATCHES = COURSE / "patches"


def answer(lesson):
    text = (COURSE / lesson).read_text(encoding="utf-8")
    return float(re.search(r"^\*\*Answer:\*\* (\S+)$", text, re.M).group(1))


def run(name, **sets):
    patch = analogsim.load(PATCHES / name, set=sets or None)
    return patch, analogsim.run(patch)


def test_every_lesson_is_listed_and_has_a_patch_and_an_answer():
    index = (COURSE / "README.md").read_text()
    lessons = sorted(p.name for p in COURSE.glob("[0-9]_*.md"))
    assert 6 <= len(lessons) <= 8
    for name in lessons:
        assert f"({name})" in index
        answer(name)
        text = (COURSE / name).read_text()
        for ref in re.findall(r"patches/(\S+\.yaml)", text):
            assert (PATCHES / ref).is_file() or (ROOT / "patches" / ref).is_file(), ref


def test_lesson_1_ramp():
    _, r = run("1_ramp.yaml")
    (p,) = [p for p in r.printouts if abs(p.time - 3.0) < 1e-9]
    (_, volts), = p.values
    assert volts == pytest.approx(answer("1_first_patch.md"), abs=1e-6)


def test_lesson_2_signs():
    report = analogsim.check(analogsim.load(PATCHES / "2_signs.yaml"))
    assert report.static["A02.out"] == pytest.approx(answer("2_signs.md"), abs=1e-9)


def test_lesson_3_first_zero_crossing():
    _, r = run("3_oscillator.yaml")
    x, t = r.signal("I02"), r.t
    k = int(np.flatnonzero(np.diff(np.sign(x)) != 0)[0])
    tz = t[k] - x[k] * (t[k + 1] - t[k]) / (x[k + 1] - x[k])
    assert tz == pytest.approx(math.pi / 4, abs=1e-4)
    assert round(tz, 3) == answer("3_loop.md")
    _, r4 = run("3_oscillator.yaml", omega=4.0)   # the period halves
    x4 = r4.signal("I02")
    k4 = int(np.flatnonzero(np.diff(np.sign(x4)) != 0)[0])
    assert r4.t[k4] == pytest.approx(math.pi / 8, abs=0.003)


def test_lesson_4_scaling_peak_and_height():
    _, r = run("4_scaling.yaml")
    assert round(r.peak_percent()["I01.out"], 1) == answer("4_scaling.md")
    h = r.final("A01") * 0.5
    assert h == pytest.approx(40 - 9.81 * 2.5 ** 2 / 2, abs=1e-3)
    assert not r.overloads


def test_lesson_5_time_scaling():
    patch, r = run("5_time_scale.yaml")
    assert r.t[-1] == pytest.approx(2.0) and r.t_problem[-1] == pytest.approx(20.0)
    y = r.final("I01") / 100
    assert y == pytest.approx(1 - math.exp(-1), abs=1e-6)
    assert round(y, 3) == answer("5_time_scaling.md")


def test_lesson_6_products_do_not_invert():
    report = analogsim.check(analogsim.load(PATCHES / "6_products.yaml"))
    assert report.other["SM1.out1"] == pytest.approx(answer("6_products.md"), abs=1e-9)
    assert report.static["SQ1.out"] == pytest.approx(16.0)
    assert report.static["SQ2.out"] == pytest.approx(-16.0)


def test_lesson_7_division_loop():
    patch = analogsim.load(PATCHES / "7_loops.yaml")
    report = analogsim.check(patch)
    assert len(report.loops) == 1
    assert report.static["A01.out"] == pytest.approx(answer("7_loops.md"), abs=1e-3)


def test_lesson_8_mooring_loops():
    patch = analogsim.load(analogsim.example_path("mooring/dynamic_C_4seg"))
    loops = describe_loops(analogsim.compile(patch))
    assert len(loops) == answer("8_mooring.md")
    nodes = {o for o in patch.origins.values() if o.startswith("template node ")}
    assert len(loops) == len(nodes)           # one mass-matrix loop per node

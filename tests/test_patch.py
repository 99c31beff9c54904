"""Patch files: loading, templates, expressions, overrides and every refusal."""
from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from analogsim import defaults
from analogsim.errors import AnalogsimError, MachineError, PatchError
from analogsim.patch import (SCHEMA_PATH, ExprError, LineDict, Patch, RunSpec, Wire,
                             evaluate_expression, load_patch, load_patch_text, patch_schema,
                             read_yaml, substitute)

REPO = Path(__file__).resolve().parents[1]

BASE = """\
analogsim: 1
title: Harmonic oscillator
machine: pace-231r
time_scale: 1
problem_time: {beta: 2.0, unit: min}
parameters:
  omega: 1.0
  w2: "=omega**2"
  x0: 0.8
components:
  I01: {type: integrator, ic: 0, gains: {in1: 10}}
  I02: {type: integrator, gains: {in1: 10}}
  A01: {type: inverter}
  P01: {type: pot, setting: "=w2/10"}
  P02: {type: pot, setting: "=omega/10"}
  P03: {type: pot, setting: "=x0", note: IC of I02}
  A02: {type: summer, gains: {in2: 10}}
  C01: {type: comparator}
wires:
  - I02 -> P01
  - P01 -> I01.in1
  - I01 -> A01, A02
  - A01 -> P02
  - P02 -> I02.in1
  - -REF -> P03
  - P03 -> I02.ic
  - from: +REF
    to: [A02.in2, C01.a]
  - I02 -> C01
recorders:
  stripchart:
    title: oscillator
    channels:
      - {signal: I02, label: x, scale: "=1/100", unit: m}
      - I01
  xy: [{x: I02, y: I01, label: phase plane}]
  printout: {signals: [I01, I02.out], at: [end, 1.5]}
run:
  duration: 62.832
  method: rk4
  record_interval: 0.02
  hold_on: C01
"""


def line_of(text, marker):
    """1-based line of the first line of ``text`` containing ``marker``."""
    for i, line in enumerate(text.splitlines(), 1):
        if marker in line:
            return i
    raise AssertionError(f"{marker!r} not in text")


def load(text, **kw):
    return load_patch_text(text, file="p.yaml", **kw)


def refuse(text, *, component=None, field=None, words=(), line=None, err=PatchError, **kw):
    """Load ``text``, expect a one-line refusal naming file, component, field (and line)."""
    with pytest.raises(err) as exc:
        load(text, **kw)
    e = exc.value
    msg = e.one_line()
    assert "\n" not in msg
    assert e.file == "p.yaml" and msg.startswith("p.yaml")
    if component is not None:
        assert e.component == component, msg
        assert f"component {component}" in msg
    if field is not None:
        assert e.field == field, msg
        assert f"field {field}" in msg
    if line is not None:
        assert e.line == line, msg
        assert msg.startswith(f"p.yaml:{line}: "), msg
    for w in words:
        assert w in msg, msg
    return e


# =============================================================================================
# a valid patch
# =============================================================================================
def test_valid_patch_loads_everything():
    p = load(BASE)
    assert isinstance(p, Patch)
    assert p.file == "p.yaml" and p.title == "Harmonic oscillator"
    assert p.machine.name == "pace-231r"
    assert p.time_scale == 1.0 and p.beta == 2.0
    assert p.problem_time_unit == "min" and p.time_unit == "min"
    assert p.parameters == {"omega": 1.0, "w2": 1.0, "x0": 0.8}
    names = list(p.components)
    assert names[0] == "REF" and p.components["REF"].type_name == "reference"
    assert names[1:] == ["I01", "I02", "A01", "P01", "P02", "P03", "A02", "C01"]
    assert p.components["P01"].params["setting"] == pytest.approx(0.1)
    assert p.components["I01"].gains["in1"] == 10.0
    assert p.lines["I01"] == line_of(BASE, "I01: {type")
    assert "REF" not in p.lines
    assert p.notes == {"P03": "IC of I02"}
    assert p.context.time_scale == 1.0 and p.context.v_ref == 100.0


def test_wires_resolve_defaults_signs_and_fanout():
    p = load(BASE)
    got = [(w.src, w.src_port, w.dst, w.dst_port) for w in p.wires]
    assert got == [
        ("I02", "out", "P01", "in"),
        ("P01", "out", "I01", "in1"),
        ("I01", "out", "A01", "in"),
        ("I01", "out", "A02", "in1"),  # bare: the first free inN (in2 is taken explicitly)
        ("A01", "out", "P02", "in"),
        ("P02", "out", "I02", "in1"),
        ("REF", "neg", "P03", "in"),
        ("P03", "out", "I02", "ic"),
        ("REF", "pos", "A02", "in2"),
        ("REF", "pos", "C01", "a"),
        ("I02", "out", "C01", "in1"),
    ]
    assert all(isinstance(w, Wire) for w in p.wires)
    assert p.wires[2].line == line_of(BASE, "I01 -> A01, A02")
    assert p.wires[8].line == line_of(BASE, "from: +REF")
    assert p.drivers[("I02", "ic")] == ("P03", "out")
    assert p.connected_inputs("I02") == {"in1", "ic"}
    assert p.components["I02"].connected == {"in1", "ic"}


def test_bare_destinations_take_free_numbered_inputs_in_order():
    text = """\
analogsim: 1
components:
  A01: {type: summer}
  P01: {type: pot, setting: 0.1}
wires:
  - +REF -> P01
  - P01 -> A01
  - P01 -> A01
  - -REF -> A01.in1
  - P01 -> A01
run: {duration: 1}
"""
    p = load(text)
    ports = [w.dst_port for w in p.wires if w.dst == "A01"]
    # explicit in1 is reserved first; the bare ones take in2, in3, in4 in file order
    assert ports == ["in2", "in3", "in1", "in4"]


def test_recorders_are_normalised():
    p = load(BASE)
    rec = p.recorders
    assert set(rec) == {"stripchart", "xy", "printout"}
    chart = rec["stripchart"][0]
    assert chart["title"] == "oscillator"
    c0, c1 = chart["channels"]
    assert c0["signal"] == "I02" and c0["ref"] == "I02.out" and c0["label"] == "x"
    assert c0["scale"] == pytest.approx(0.01) and c0["unit"] == "m"
    assert c1 == {"signal": "I01", "ref": "I01.out", "label": None, "scale": None,
                  "unit": None}
    pen = rec["xy"][0]
    assert pen["x_ref"] == "I02.out" and pen["y_ref"] == "I01.out"
    assert pen["label"] == "phase plane" and pen["x_scale"] is None
    assert rec["printout"] == {"signals": ["I01", "I02.out"], "refs": ["I01.out", "I02.out"],
                               "at": ["end", 1.5], "label": None}


def test_run_spec_and_defaults():
    p = load(BASE)
    assert isinstance(p.run, RunSpec)
    assert p.run.duration == pytest.approx(62.832)
    assert p.run.modes == ["IC", "OPERATE", "HOLD"]
    assert p.run.method == "rk4" and p.run.step is None
    assert p.run.record_interval == 0.02
    assert p.run.repop_cycles == 1 and p.run.repop_vary == {}
    assert p.run.hold_on == "C01"
    assert p.run.rtol is None and p.run.atol is None
    bare = load("analogsim: 1\nrun: {duration: 2}\n")
    assert bare.run.record_interval == defaults.RECORD_INTERVAL
    assert list(bare.components) == ["REF"]
    assert bare.recorders == {"stripchart": [], "xy": [], "printout": None}
    assert bare.title == "p" and bare.beta == 1.0 and bare.problem_time_unit == "s"


def test_empty_sections_are_allowed():
    p = load("analogsim: 1\nparameters:\ncomponents:\nwires:\ntemplates:\ninstances:\n"
             "recorders:\nrun: {duration: 1}\n")
    assert list(p.components) == ["REF"] and p.wires == []


def test_run_options():
    text = BASE.replace("  method: rk4\n", "  method: adaptive\n  step: 1e-3\n  rtol: 1e-8\n"
                                           "  atol: =1e-6\n  modes: [IC, OPERATE]\n"
                                           "  repop: {cycles: 3, vary: {P02.setting: "
                                           "[0.1, \"=omega/5\", 0.3]}}\n")
    p = load(text)
    assert p.run.method == "adaptive" and p.run.step == 1e-3
    assert p.run.rtol == 1e-8 and p.run.atol == 1e-6
    assert p.run.modes == ["IC", "OPERATE"]
    assert p.run.repop_cycles == 3
    assert p.run.repop_vary == {"P02.setting": [0.1, 0.2, 0.3]}
    auto = load(BASE.replace("  method: rk4\n", "  step: auto\n"))
    assert auto.run.step is None
    # cycles follow the vary lists when not given
    p = load(BASE.replace("  method: rk4\n", "  repop: {vary: {P02.setting: [0.1, 0.2]}}\n"))
    assert p.run.repop_cycles == 2


def test_signal_names_and_resolve_signal():
    p = load(BASE)
    names = p.signal_names()
    assert names[:2] == ["REF.pos", "REF.neg"]
    assert "I01.out" in names and "C01.state" in names
    assert len(names) == len(set(names))
    assert p.resolve_signal("I01") == ("I01", "out")
    assert p.resolve_signal("-REF") == ("REF", "neg")
    with pytest.raises(PatchError):
        p.resolve_signal("I99")


def test_load_patch_from_a_file_and_relative_machine(tmp_path):
    (tmp_path / "m").mkdir()
    (tmp_path / "m" / "mine.yaml").write_text("name: mine\nresources: {amplifier: 4, "
                                              "integrator: 2}\n")
    f = tmp_path / "osc.yaml"
    f.write_text(BASE.replace("machine: pace-231r", "machine: m/mine.yaml"))
    p = load_patch(f)
    assert p.machine.name == "mine" and p.file == str(f)
    assert p.title == "Harmonic oscillator"
    p = load_patch(f, machine="pace-231r-large")
    assert p.machine.name == "pace-231r-large"


def test_missing_file_is_a_patch_error(tmp_path):
    with pytest.raises(PatchError) as exc:
        load_patch(tmp_path / "nope.yaml")
    assert "nope.yaml" in exc.value.one_line()


def test_time_scale_switch_reaches_the_components():
    p = load(BASE.replace("time_scale: 1", "time_scale: 10"))
    assert p.time_scale == 10.0
    assert p.components["I01"].time_scale == 10.0
    p = load(BASE, time_scale=10)
    assert p.time_scale == 10.0


def test_scientific_notation_without_a_dot_is_a_number():
    doc = read_yaml("a: 1e3\nb: 1.0e7\nc: -2E-3\nd: '1e3'\n")
    assert doc == {"a": 1000.0, "b": 1.0e7, "c": -2e-3, "d": "1e3"}


def test_read_yaml_records_lines():
    doc = read_yaml("a: 1\nb:\n  c: [1, 2]\n  d:\n    - x\n    - y\n")
    assert isinstance(doc, LineDict)
    assert doc.key_lines == {"a": 1, "b": 2}
    assert doc["b"].key_lines == {"c": 3, "d": 4}
    assert doc["b"]["d"].item_lines == {0: 5, 1: 6}


def test_teaching_patches_load():
    files = sorted((REPO / "patches" / "examples").glob("*.yaml"))
    if not files:
        pytest.skip("no teaching patches")
    for f in files:
        p = load_patch(f)
        assert p.components["REF"].type_name == "reference"


def test_the_examples_of_the_format_reference_load():
    doc = (REPO / "docs" / "patch-format.md").read_text()
    blocks = [b.split("```", 1)[0] for b in doc.split("```yaml\n")[1:]]
    complete = [b for b in blocks if b.startswith("analogsim: 1")]
    assert len(complete) >= 2
    for block in complete:
        p = load_patch_text(block, file="doc.yaml")
        assert p.run.duration > 0
    # the partial examples are valid pieces of a patch too
    for b in blocks:
        read_yaml(b, file="doc.yaml")


def test_schema_file_is_valid_draft_2020_12():
    import jsonschema

    schema = json.loads(SCHEMA_PATH.read_text())
    assert schema["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    jsonschema.Draft202012Validator.check_schema(schema)
    assert patch_schema() == schema


# =============================================================================================
# expressions
# =============================================================================================
@pytest.mark.parametrize("text, value", [
    ("=1+2*3", 7), ("= 2**10", 1024), ("=-(3-5)", 2), ("=+4/8", 0.5),
    ("=sqrt(16)", 4.0), ("=sin(pi/2)", 1.0), ("=cos(0)", 1.0), ("=tan(0)", 0.0),
    ("=atan(1)*4", math.pi), ("=atan2(1, 1)", math.pi / 4), ("=exp(0)", 1.0),
    ("=log(e1)", 0.0), ("=log(8, 2)", 3.0), ("=log10(1000)", 3.0), ("=abs(-2.5)", 2.5),
    ("=min(3, 1, 2)", 1), ("=max(3, 1, 2)", 3), ("=round(2.567, 2)", 2.57),
    ("=round(2.5)", 2), ("=k*2", 1.0), ("k/2", 0.25), ("=2**0.5", math.sqrt(2)),
    ("=1e-3*1000", 1.0),
])
def test_expressions(text, value):
    names = {"k": 0.5, "e1": 1.0}
    assert evaluate_expression(text, names) == pytest.approx(value)


def test_integer_results_stay_integers():
    assert isinstance(evaluate_expression("=2*3+1"), int)
    assert isinstance(evaluate_expression("=2**3"), int)
    assert isinstance(evaluate_expression("=6/3"), float)


@pytest.mark.parametrize("text, words", [
    ("=omga", "unknown name 'omga' (did you mean omega?)"),
    ("=2^3", "write **"),
    ("=1/0", "division by zero"),
    ("=sqrt(-1)", "sqrt"),
    ("=(-8)**(1/3)", "not a real number"),
    ("=10**400", "too large"),
    ("=10.0**400", "too large"),
    ("=9**9**9**9", "too large"),
    ("=exp(1000)", "exp"),
    ("=__import__('os')", "unknown function"),
    ("=omega.real", "Attribute is not allowed"),
    ("=(lambda: 1)()", "unknown function"),
    ("=lambda: 1", "Lambda is not allowed"),
    ("=1 if 1 else 2", "IfExp is not allowed"),
    ("=1 < 2", "Compare is not allowed"),
    ("=[1][0]", "not allowed"),
    ("='a'", "is not a number"),
    ("=True", "is not a number"),
    ("=1j", "is not a number"),
    ("=sqrt", "is a function"),
    ("=sqrt(1, 2)", "takes 1 arguments"),
    ("=min(1)", "takes 2 or more"),
    ("=sqrt(x=1)", "plain arguments"),
    ("=7 % 2", "not allowed"),
    ("=", "empty expression"),
    ("=1 +", "not an expression"),
    ("=" + "(" * 300 + "1" + ")" * 300, "not an expression"),
    ("=" + "1+" * 1500 + "1", "longer than"),
    ("=1e308*10", "not a finite"),
])
def test_expression_errors(text, words):
    with pytest.raises(ExprError) as exc:
        evaluate_expression(text, {"omega": 1.0})
    assert words in str(exc.value)


def test_substitute():
    names = {"n": 3, "x": 0.5}
    assert substitute("I{10+n}", names) == "I13"
    assert substitute("A{2*n+1:03d}", names) == "A007"
    assert substitute("P{n:02d}.out -> A{n}", names) == "P03.out -> A3"
    assert substitute("={x}*{n}", names) == "=0.5*3"
    assert substitute("{{n}}", names) == "{n}"
    assert substitute("{n/1}", names) == "3"  # a whole float is written as an integer
    for bad in ("I{n", "I}n", "I{x:03d}", "I{n:999999d}", "I{q}", "I{n:!r}"):
        with pytest.raises(ExprError):
            substitute(bad, names)


def test_expressions_in_components_parameters_and_run():
    text = BASE.replace("duration: 62.832", "duration: =2*pi*10/omega")
    p = load(text)
    assert p.run.duration == pytest.approx(20 * math.pi)
    p = load(BASE.replace("problem_time: {beta: 2.0, unit: min}",
                          "problem_time: {beta: =1/omega, unit: min}"))
    assert p.beta == 1.0


def test_parameters_may_refer_forward():
    text = BASE.replace('  w2: "=omega**2"\n', '  w2: "=a*2"\n  a: "=omega/4"\n')
    p = load(text)
    assert p.parameters["w2"] == 0.5


def test_parameter_cycle_is_refused():
    text = BASE.replace('  w2: "=omega**2"\n', '  w2: "=a"\n  a: "=w2"\n')
    refuse(text, field="parameters.a", words=("circle",), line=line_of(text, 'a: "=w2"'))


def test_parameter_named_like_a_function_is_refused():
    text = BASE.replace("  x0: 0.8\n", "  x0: 0.8\n  sqrt: 2\n")
    refuse(text, field="parameters.sqrt", line=line_of(text, "sqrt: 2"))


# =============================================================================================
# overrides
# =============================================================================================
def test_overrides_change_parameters_and_what_depends_on_them():
    p = load(BASE, overrides={"omega": 2})
    assert p.parameters["omega"] == 2 and p.parameters["w2"] == 4
    assert p.components["P01"].params["setting"] == pytest.approx(0.4)
    p = load(BASE, overrides={"omega": "3", "x0": "=omega/10"})
    assert p.parameters["omega"] == 3 and p.parameters["x0"] == pytest.approx(0.3)


def test_unknown_override_is_refused():
    e = refuse(BASE, overrides={"omga": 2}, field="parameters.omga",
               words=("--set omga", "did you mean omega?"))
    assert e.component is None


def test_bad_override_values():
    refuse(BASE, overrides={"omega": "2*"}, field="parameters.omega", words=("--set omega",))
    refuse(BASE, overrides={"omega": [1]}, field="parameters.omega")
    # an override that makes a pot setting impossible is the pot's refusal
    refuse(BASE, overrides={"omega": 20}, component="P01", field="setting",
           words=("above",), line=line_of(BASE, "P01:"))


# =============================================================================================
# templates and instances
# =============================================================================================
TEMPLATES = """\
analogsim: 1
title: three nodes
parameters: {k: 0.5}
components:
  P00: {type: pot, setting: 0.5}
templates:
  node:
    parameters: [n]
    components:
      I{10+n}: {type: integrator, ic: "=-10*n", gains: {"in{1}": 1}}
      P{n:02d}1: {type: pot, setting: "=k/(n+1)"}
      "A{2*n+1:03d}": {type: inverter, note: "node {n}"}
    wires:
      - I{10+n} -> A{2*n+1:03d}
      - A{2*n+1:03d} -> P{n:02d}1
  link:
    parameters: {n: null, port: 2}
    wires:
      - P{n:02d}1 -> I{10+n+1}.in{port}
instances:
  - {template: node, n: 0}
  - {template: node, n: [1, 2]}
  - {template: link, n: [0, 1]}
wires:
  - +REF -> P00
  - P00 -> I10.in1
run: {duration: 1}
"""


def test_templates_expand_once_per_instance():
    p = load(TEMPLATES)
    names = list(p.components)
    assert names == ["REF", "P00", "I10", "P001", "A001", "I11", "P011", "A003", "I12",
                     "P021", "A005"]
    assert p.components["I12"].ic == -20
    assert p.components["P011"].params["setting"] == pytest.approx(0.25)
    assert p.notes["A003"] == "node 1"
    assert p.lines["I11"] == line_of(TEMPLATES, "I{10+n}: {type")
    assert "template node with n=2" in p.origins["I12"]
    got = {(w.src, w.dst, w.dst_port) for w in p.wires}
    assert ("I11", "A003", "in") in got and ("A003", "P011", "in") in got
    # the link template's wires reach components of the node instances
    assert ("P001", "I11", "in2") in got and ("P011", "I12", "in2") in got
    link_wire = next(w for w in p.wires if w.src == "P001")
    assert link_wire.line == line_of(TEMPLATES, "P{n:02d}1 -> I{10+n+1}")


def test_template_errors():
    t = TEMPLATES
    refuse(t.replace("{template: link, n: [0, 1]}", "{template: lnk, n: [0, 1]}"),
           field="instances[2].template", words=("no template 'lnk'",),
           line=line_of(t, "{template: link"))
    refuse(t.replace("{template: node, n: 0}", "{template: node}"),
           field="instances[0].n", words=("needs a value for 'n'",))
    refuse(t.replace("{template: node, n: 0}", "{template: node, n: 0, m: 1}"),
           field="instances[0].m", words=("no parameter 'm'",))
    refuse(t.replace("{template: link, n: [0, 1]}", "{template: link, n: [0, 1], "
                                                    "port: [2, 3, 4]}"),
           field="instances[2].port", words=("as long as each other",))
    # two instances making the same component
    e = refuse(t.replace("{template: node, n: [1, 2]}", "{template: node, n: [1, 1]}"),
               component="I11", words=("defined twice", "also at line"))
    assert "template node with n=1" in e.one_line()
    # a bad expression inside a template names the generated component and the field
    refuse(t.replace('ic: "=-10*n"', 'ic: "=-10*nn"'), component="I10", field="ic",
           words=("unknown name 'nn'",), line=line_of(t, "I{10+n}: {type"))
    refuse(t.replace("I{10+n}: {type", "I{10+}: {type"), component="I{10+}",
           words=("not an expression",))
    # a template wire to nowhere: the line is the template's wire
    e = refuse(t.replace("{template: link, n: [0, 1]}", "{template: link, n: [0, 2]}"),
               component="I13", field="templates.link.wires[0]", words=("dangling",),
               line=line_of(t, "P{n:02d}1 -> I{10+n+1}"))
    assert "template link with n=2" in e.one_line()


def test_template_schema_error_names_the_template():
    t = TEMPLATES.replace("    parameters: [n]\n", "    parameters: [n]\n    colour: red\n")
    refuse(t, field="templates.node.colour", words=("in template node", "unknown key"),
           line=line_of(t, "colour: red"))


# =============================================================================================
# refusals, each naming file, line, component and field
# =============================================================================================
def test_unknown_component_type_lists_the_known_ones():
    text = BASE.replace("A01: {type: inverter}", "A01: {type: invertor}")
    refuse(text, component="A01", field="type", line=line_of(BASE, "A01: {type"),
           words=("unknown component type 'invertor'", "did you mean inverter?", "summer",
                  "integrator", "pot"))


def test_component_without_type():
    text = BASE.replace("A01: {type: inverter}", "A01: {kind: inverter}")
    refuse(text, component="A01", field="type", line=line_of(BASE, "A01: {type"),
           words=("needs 'type'",))


def test_unknown_component_parameter():
    text = BASE.replace("A01: {type: inverter}", "A01: {type: inverter, gain: 2}")
    refuse(text, component="A01", field="gain", line=line_of(BASE, "A01: {type"),
           words=("unknown parameter 'gain'",))


def test_unknown_port_on_either_side_of_a_wire():
    text = BASE.replace("  - I02 -> P01\n", "  - I02 -> P01.inn\n")
    refuse(text, component="P01", field="wires[0]", line=line_of(BASE, "- I02 -> P01"),
           words=("no input 'inn'", "in, low"))
    text = BASE.replace("  - I02 -> P01\n", "  - I02.y -> P01\n")
    refuse(text, component="I02", field="wires[0]", line=line_of(BASE, "- I02 -> P01"),
           words=("no output 'y'", "outputs of an integrator: out"))
    text = BASE.replace("  - I02 -> P01\n", "  - P01.in -> I02\n")
    refuse(text, component="P01", field="wires[0]", words=("is an input",))
    text = BASE.replace("  - I02 -> P01\n", "  - I02 -> P01.out\n")
    refuse(text, component="P01", field="wires[0]", words=("is an output",))
    text = BASE.replace("  - I02 -> P01\n", "  - I02 -> +REF\n")
    refuse(text, component="REF", field="wires[0]", words=("no inputs",))


def test_doubly_driven_input():
    text = BASE.replace("  - I02 -> P01\n", "  - I02 -> P01\n  - A01 -> P01.in\n")
    refuse(text, component="P01", field="wires[1]", line=line_of(BASE, "- I02 -> P01") + 1,
           words=("doubly driven", "P01.in", "'I02 -> P01' (line "))
    text = BASE.replace("  - P03 -> I02.ic\n", "  - P03 -> I02.ic\n  - P01 -> I02.ic\n")
    refuse(text, component="I02", field="wires[7]", words=("I02.ic is doubly driven",))


def test_dangling_cords():
    text = BASE.replace("  - I02 -> P01\n", "  - I03 -> P01\n")
    refuse(text, component="I03", field="wires[0]", line=line_of(BASE, "- I02 -> P01"),
           words=("dangling", "did you mean"))
    text = BASE.replace("  - I02 -> P01\n", "  - I02 -> P09\n")
    refuse(text, component="P09", field="wires[0]", words=("dangling",))


def test_malformed_wires():
    for bad in ("I02 P01", "I02 -> P01 -> A01", "I02 -> ", "I0 2 -> P01", "+I02 -> P01",
                "-REF.pos -> P01", "I02 -> P01,"):
        text = BASE.replace("  - I02 -> P01\n", f"  - {bad}\n")
        refuse(text, field="wires[0]", line=line_of(BASE, "- I02 -> P01"))


def test_all_inputs_in_use():
    wires = "".join("  - P01 -> A02\n" for _ in range(6))
    text = BASE.replace("  - I02 -> C01\n", "  - I02 -> C01\n" + wires)
    refuse(text, component="A02", field="wires[13]", words=("every input of A02",))


def test_pot_setting_outside_zero_one():
    text = BASE.replace('setting: "=x0"', "setting: 1.2")
    refuse(text, component="P03", field="setting", line=line_of(BASE, "P03:"),
           words=("1.2",))
    text = BASE.replace('setting: "=x0"', "setting: -0.1")
    refuse(text, component="P03", field="setting")
    refuse(BASE.replace('setting: "=x0"', "setting: high"), component="P03", field="setting",
           words=("expected a number",))


def test_bad_gain():
    text = BASE.replace("A02: {type: summer, gains: {in2: 10}}",
                        "A02: {type: summer, gains: {in2: 5}}")
    refuse(text, component="A02", field="gains", line=line_of(BASE, "A02:"),
           words=("gain 5", "1 or 10"))
    text = BASE.replace("A02: {type: summer, gains: {in2: 10}}",
                        "A02: {type: summer, gains: {in9: 1}}")
    refuse(text, component="A02", field="gains", words=("in9",))


def test_missing_ic():
    text = BASE.replace("  - P03 -> I02.ic\n", "")
    refuse(text, component="I02", field="ic", line=line_of(BASE, "I02: {type"),
           words=("missing IC",))


def test_expression_error_names_component_and_field():
    text = BASE.replace('setting: "=w2/10"', 'setting: "=w3/10"')
    refuse(text, component="P01", field="setting", line=line_of(BASE, "P01:"),
           words=("unknown name 'w3'", "'=w3/10'"))
    text = BASE.replace("gains: {in2: 10}}", 'gains: {in2: "=10/zero"}}')
    refuse(text, component="A02", field="gains.in2", words=("unknown name 'zero'",))


def test_recorder_signal_that_does_not_exist():
    text = BASE.replace("      - I01\n", "      - I09\n")
    refuse(text, component="I09", field="recorders.stripchart.channels[1]",
           line=line_of(BASE, "      - I01"), words=("no component I09",))
    text = BASE.replace("{x: I02, y: I01,", "{x: I02.in1, y: I01,")
    refuse(text, component="I02", field="recorders.xy[0].x", words=("is an input",))
    text = BASE.replace("signals: [I01, I02.out]", "signals: [I01, I02.sin]")
    refuse(text, component="I02", field="recorders.printout.signals[1]",
           words=("no output 'sin'",))


def test_too_many_channels_on_one_chart():
    chans = "".join(f"      - I01\n" for _ in range(8))
    text = BASE.replace("      - I01\n", chans)
    e = refuse(text, field="recorders.stripchart.channels", words=("9 channels", "has 8"))
    assert e.line == line_of(BASE, "      - I01") + 7


def test_printout_time_after_the_run():
    text = BASE.replace("at: [end, 1.5]", "at: [end, 100]")
    refuse(text, field="recorders.printout.at[1]", words=("after the end",))


def test_hold_on_must_be_a_comparator():
    text = BASE.replace("hold_on: C01", "hold_on: A01")
    refuse(text, component="A01", field="run.hold_on", line=line_of(BASE, "hold_on"),
           words=("an inverter", "comparator"))
    text = BASE.replace("hold_on: C01", "hold_on: C02")
    refuse(text, component="C02", field="run.hold_on", words=("not in the patch",))


def test_repop_vary_errors():
    def with_repop(repop):
        return BASE.replace("  method: rk4\n", f"  repop: {repop}\n")

    refuse(with_repop("{cycles: 2, vary: {P02.setting: [0.1, 2]}}"), component="P02",
           field="run.repop.vary.P02.setting[1]", words=("cycle 2", "above"))
    refuse(with_repop("{cycles: 3, vary: {P02.setting: [0.1, 0.2]}}"), component="P02",
           field="run.repop.vary.P02.setting", words=("one value per cycle",))
    refuse(with_repop("{vary: {P09.setting: [0.1]}}"), component="P09",
           field="run.repop.vary.P09.setting")
    refuse(with_repop("{vary: {P02.colour: [0.1]}}"), component="P02",
           field="run.repop.vary.P02.colour", words=("no setting 'colour'",))
    refuse(with_repop("{vary: {P02: [0.1]}}"), field="run.repop.vary.P02",
           words=("COMPONENT.field",))
    refuse(with_repop("{cycles: 0}"), field="run.repop.cycles", words=("at least 1",))


def test_schema_errors_name_the_field_and_line():
    refuse(BASE.replace("duration: 62.832", "duration: -1"), field="run.duration",
           line=line_of(BASE, "duration"), words=("greater than 0",))
    refuse(BASE.replace("method: rk4", "method: euler"), field="run.method",
           words=("'euler' is not one of rk4, adaptive",))
    refuse(BASE.replace("method: rk4", "methd: rk4"), field="run.methd",
           line=line_of(BASE, "method"), words=("unknown key 'methd'", "did you mean method?"))
    refuse(BASE.replace("analogsim: 1", "analogsim: 2"), field="analogsim", line=1,
           words=("analogsim: 1",))
    refuse(BASE.replace("run:\n  duration: 62.832\n", "run:\n"), field="run.duration",
           words=("missing key 'duration'",))
    refuse(BASE.replace("analogsim: 1\n", ""), field="analogsim", words=("missing key",))
    refuse(BASE.replace("title: Harmonic oscillator", "titel: x"), field="titel", line=2)
    refuse(BASE.replace("components:\n  I01:", "components:\n  1I01:"), component="1I01",
           words=("component name",), line=line_of(BASE, "I01: {type"))
    refuse(BASE.replace("  method: rk4\n", "  modes: [IC, RUN]\n"), field="run.modes[1]",
           words=("'RUN' is not one of",))
    refuse(BASE.replace("  - I02 -> P01\n", "  - 42\n"), field="wires[0]",
           words=("a wire is",))
    refuse(BASE.replace("      - I01\n", "      - {signal: I01, colour: red}\n"),
           field="recorders.stripchart.channels[1].colour", words=("unknown key 'colour'",))


def test_bad_time_scale():
    refuse(BASE.replace("time_scale: 1", "time_scale: 3"), field="time_scale", line=4,
           words=("1 or 10",))


def test_reserved_and_duplicate_names():
    refuse(BASE.replace("A01: {type: inverter}", "REF: {type: inverter}"), component="REF",
           words=("built-in reference",))
    text = BASE.replace("A01: {type: inverter}", "A01: {type: inverter}\n  A01: {type: summer}")
    refuse(text, words=("duplicate key 'A01'",), line=line_of(BASE, "A01: {type") + 1)


def test_unknown_machine_in_patch():
    e = refuse(BASE.replace("machine: pace-231r", "machine: pace-999"), err=MachineError,
               field="machine", line=3, words=("pace-999", "pace-231r-large"))
    assert isinstance(e, AnalogsimError)


@pytest.mark.parametrize("text, line, words", [
    ("", 1, "empty patch file"),
    ("# only a comment\n", 1, "empty"),
    ("- a\n- b\n", 1, "not a list"),
    ("just text\n", 1, "a mapping"),
    ("analogsim: 1\nrun: {duration: 1\n", 3, "bad YAML"),
    ("analogsim: 1\n  run: x\n bad: [\n", 2, "bad YAML"),
    ("analogsim: 1\ntitle: \"\x00\"\n", 2, "not allowed"),
    ("analogsim: !!python/object:os.system x\n", 1, "bad YAML"),
    ("a: 1\n---\nb: 2\n", 2, "bad YAML"),
    ("analogsim: 1\nrun: {duration: 2001-02-30}\n", None, "bad YAML value"),
    ("analogsim: 1\non: 1\nrun: {duration: 1}\n", 2, "a key must be text"),
    ("analogsim: 1\n[1]: 1\nrun: {duration: 1}\n", 2, "a key must be text"),
    ("analogsim: 1\nrun: &a {duration: *a}\n", 2, "refers to a mapping or list that contains"),
    ("a: &a [1, 2]\nb: &b [*a, *a, *a, *a, *a, *a, *a, *a, *a, *a]\n"
     "c: &c [*b, *b, *b, *b, *b, *b, *b, *b, *b, *b]\n"
     "d: &d [*c, *c, *c, *c, *c, *c, *c, *c, *c, *c]\n"
     "e: &e [*d, *d, *d, *d, *d, *d, *d, *d, *d, *d]\n"
     "f: &f [*e, *e, *e, *e, *e, *e, *e, *e, *e, *e]\n"
     "g: &g [*f, *f, *f, *f, *f, *f, *f, *f, *f, *f]\n", None, "too large"),
])
def test_yaml_garbage(text, line, words):
    refuse(text, line=line, words=(words,))


def test_non_utf8_bytes():
    refuse(b"analogsim: 1\ntitle: caf\xe9\nrun: {duration: 1}\n", line=2,
           words=("not UTF-8",))
    p = load("\ufeffanalogsim: 1\nrun: {duration: 1}\n".encode("utf-8"))
    assert p.run.duration == 1.0


def test_yaml_merge_keys_are_allowed():
    text = BASE.replace("  A01: {type: inverter}\n",
                        "  A01: {type: inverter}\n  P09: {<<: {type: pot, setting: 0.2}, "
                        "setting: 0.3}\n")
    p = load(text)
    assert p.components["P09"].params["setting"] == 0.3


# =============================================================================================
# the property: any mutation of a valid patch loads or is refused with an AnalogsimError
# =============================================================================================
_GARBAGE = st.one_of(
    st.just(""), st.just("~"), st.just("[]"), st.just("{}"), st.just("-1"), st.just("1e999"),
    st.just(".nan"), st.just("true"), st.just("'='"), st.just("\"=1/0\""), st.just("[1, [2]]"),
    st.just("{type: pot}"), st.just("*x"), st.just("&a b"), st.just("!!binary aGk="),
    st.just("2001-02-30"), st.just("\"{n}\""), st.just("\"=\" "), st.just("nope -> x"),
    st.text(max_size=12), st.integers(-10**30, 10**30).map(str),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
)

_PORTS = ["in", "in1", "in2", "in7", "out", "ic", "low", "pos", "neg", "a", "state", "x",
          "sin", "shaft", "out1", ""]


def _mutate(text, data):
    lines = text.splitlines(keepends=True)
    if not lines:
        return text + data.draw(_GARBAGE)
    kind = data.draw(st.sampled_from(["delete", "garbage", "ports", "bytes", "swap", "dup",
                                      "truncate", "indent"]))
    if kind == "delete":
        i = data.draw(st.integers(0, len(lines) - 1))
        del lines[i]
        return "".join(lines)
    if kind == "garbage":
        i = data.draw(st.integers(0, len(lines) - 1))
        line = lines[i]
        if ":" in line:
            head = line.split(":", 1)[0]
            lines[i] = f"{head}: {data.draw(_GARBAGE)}\n"
        else:
            lines[i] = line.rstrip("\n") + " " + data.draw(_GARBAGE) + "\n"
        return "".join(lines)
    if kind == "ports":
        out = text
        for _ in range(data.draw(st.integers(1, 4))):
            a, b = data.draw(st.sampled_from(_PORTS)), data.draw(st.sampled_from(_PORTS))
            if a:
                out = out.replace("." + a, ("." + b) if b else "", 1)
        return out
    if kind == "bytes":
        raw = bytearray(text.encode()) or bytearray(b" ")
        for _ in range(data.draw(st.integers(1, 8))):
            pos = data.draw(st.integers(0, len(raw) - 1))
            raw[pos] = data.draw(st.integers(0, 255))
        return bytes(raw)
    if kind == "swap":
        i = data.draw(st.integers(0, len(lines) - 1))
        j = data.draw(st.integers(0, len(lines) - 1))
        lines[i], lines[j] = lines[j], lines[i]
        return "".join(lines)
    if kind == "dup":
        i = data.draw(st.integers(0, len(lines) - 1))
        lines.insert(i, lines[i])
        return "".join(lines)
    if kind == "truncate":
        return text[:data.draw(st.integers(0, len(text)))]
    i = data.draw(st.integers(0, len(lines) - 1))
    lines[i] = " " * data.draw(st.integers(1, 3)) + lines[i]
    return "".join(lines)


@pytest.mark.slow
@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data(), which=st.sampled_from(["base", "templates"]))
def test_mutated_patches_load_or_refuse_in_one_line(data, which):
    text = BASE if which == "base" else TEMPLATES
    for _ in range(data.draw(st.integers(1, 3))):
        text = _mutate(text if isinstance(text, str) else text.decode("latin-1"), data)
    try:
        patch = load_patch_text(text, file="m.yaml")
    except AnalogsimError as err:
        msg = err.one_line()
        assert isinstance(msg, str) and "\n" not in msg and msg.startswith("m.yaml")
    else:
        assert isinstance(patch, Patch)
        assert patch.components["REF"].type_name == "reference"


@settings(max_examples=150, deadline=None)
@given(st.binary(max_size=200))
def test_random_bytes_never_escape(raw):
    try:
        load_patch_text(raw, file="r.yaml")
    except AnalogsimError as err:
        assert "\n" not in err.one_line()


@settings(max_examples=200, deadline=None)
@given(st.text(alphabet="0123456789+-*/().,^ episqrtnx_=", max_size=40))
def test_random_expressions_never_escape(text):
    try:
        evaluate_expression("=" + text, {"x": 1.5, "n": 2})
    except ExprError:
        pass



# -- the warm-run cache of valid documents ------------------------------------------------------
def test_a_valid_document_is_remembered_and_an_invalid_one_never(tmp_path, monkeypatch):
    """A valid document leaves one marker and a second load skips the schema check (the
    validator is made to fail: the load still succeeds, the same patch); a document with a
    schema error leaves none and is refused every time with the same message."""
    import analogsim.patch as patch_mod

    monkeypatch.setenv("ANALOGSIM_CACHE", str(tmp_path))
    first = load_patch_text(BASE)
    markers = list((tmp_path / "valid").iterdir())
    assert len(markers) == 1 and markers[0].stat().st_size == 0

    bad = BASE.replace("time_scale: 1", "time_scale: 1\ncolour: red")
    messages = []
    for _ in range(2):
        with pytest.raises(PatchError) as exc:
            load_patch_text(bad)
        messages.append(str(exc.value))
    assert messages[0] == messages[1] and "colour" in messages[0]
    assert len(list((tmp_path / "valid").iterdir())) == 1

    def no_check():
        raise AssertionError("the schema was checked again")

    monkeypatch.setattr(patch_mod, "_schema_validator", no_check)
    again = load_patch_text(BASE)
    assert again.parameters == first.parameters
    assert [w.text for w in again.wires] == [w.text for w in first.wires]
    with pytest.raises(AssertionError):                     # a new document is checked
        load_patch_text(BASE.replace("omega: 1.0", "omega: 2.0"))


def test_the_marker_folder_is_bounded(tmp_path, monkeypatch):
    monkeypatch.setenv("ANALOGSIM_CACHE", str(tmp_path))
    monkeypatch.setattr(defaults, "MAX_VALID_MARKERS", 2)
    for omega in (1, 2, 3, 4, 5):
        load_patch_text(BASE.replace("omega: 1.0", f"omega: 0.{omega}"))
        assert len(list((tmp_path / "valid").iterdir())) <= 2

"""Problem files: parsing into polynomial form, one-line errors, the digital answer."""
import numpy as np
import pytest

from analogsim.scaling import ProblemError, load_problem_text
from analogsim.scaling.problem import Quotient, poly_text

BASE = """problem: 1
parameters: {c: 0.8, k: 4.0}
variables:
  x: {initial: 0.5, max: 1}
  v: {max: 1}
equations:
  - x' = v
  - v' = %s
time: {end: 2}
"""


def prob(rhs, base=BASE):
    return load_problem_text(base % rhs, file="p.yaml")


def test_equations_expand_into_terms():
    p = prob("-c*v - k*x")
    assert p.variables["v"].rhs == {(("var", "v"),): -0.8, (("var", "x"),): -4.0}
    vdp = prob("1.5*(1 - x**2)*v - x")
    assert poly_text(vdp.variables["v"].rhs) == "-1.5*v*x**2 + 1.5*v - x"
    assert prob("(x + 1)**2").variables["v"].rhs[()] == 1.0
    s = prob("-k*sin(x) + cos(2*t)").variables["v"].rhs
    assert len(s) == 2


def test_the_digital_answer_is_the_analytic_one():
    p = prob("-c*v - k*x")
    t = np.linspace(0, 2, 201)
    sol = p.solve(t)
    w0, z = 2.0, 0.2
    wd = w0 * np.sqrt(1 - z * z)
    x = 0.5 * np.exp(-z * w0 * t) * (np.cos(wd * t) + z / np.sqrt(1 - z * z) * np.sin(wd * t))
    assert np.max(np.abs(sol["x"] - x)) < 1e-9


def test_quotients_only_as_whole_algebraic_equations():
    text = BASE.replace("  - v' = %s\n", "  - v' = -x\n  - z = x/(2 + v)\n")
    p = load_problem_text(text, file="q.yaml")
    assert isinstance(p.variables["z"].rhs, Quotient)
    assert p.order == ["z"]
    with pytest.raises(ProblemError, match="division by a variable"):
        prob("1/x")


@pytest.mark.parametrize("rhs, message", [
    ("-kk*x", "unknown name 'kk' \\(did you mean k\\?\\)"),
    ("__import__('os').system('true')", "not allowed|only plain calls|unknown function"),
    ("x.real", "Attribute is not allowed"),
    ("x ^ 2", "\\^ is not a power"),
    ("sqrt(x)", "not realisable"),
    ("x**0.5", "whole powers"),
    ("[x]", "List is not allowed"),
])
def test_bad_equations_are_one_line_naming_file_equation_and_field(rhs, message):
    with pytest.raises(ProblemError, match=message) as err:
        prob(rhs)
    line = err.value.one_line()
    assert "\n" not in line
    assert line.startswith("p.yaml:8: component equation v: field equations[1]:")


@pytest.mark.parametrize("text, message", [
    ("problem: 1\nequations: [x' = 1]\n", "missing key 'time'"),
    ("problem: 1\nequations: [x' = 1]\ntime: {end: 1}\nfoo: 1\n", "unknown key 'foo'"),
    ("problem: 1\nequations: [x' = 1, x' = 2]\ntime: {end: 1}\n", "two equations"),
    ("problem: 1\nequations: [x' = 1]\nvariables: {y: {max: 1}}\ntime: {end: 1}\n",
     "variable y has no equation"),
    ("problem: 1\nequations: [x' = 1]\ntime: {end: -1}\n", "must be positive"),
    ("problem: 1\nequations: [z = 1]\nvariables: {z: {initial: 1}}\ntime: {end: 1}\n",
     "no initial value"),
    ("problem: 1\nequations: [a = b, b = a]\ntime: {end: 1}\n", "in a loop"),
])
def test_bad_problem_files(text, message):
    with pytest.raises(ProblemError, match=message) as err:
        load_problem_text(text, file="bad.yaml")
    assert err.value.one_line().startswith("bad.yaml")

"""Problem files: equations in problem units, read into polynomial form.

A problem file (``docs/scaling.md``, schema ``analogsim/schema/problem.schema.json``) gives
state equations ``x' = v``, ``v' = -c*v - k*x + F(t)`` and algebraic ones ``z = x/y`` in the
problem's own units. Each right-hand side is parsed with Python's ``ast`` under a whitelist
(never ``eval``) and expanded into a sum of terms ``c * m``: a number times a monomial, a
product of *factors*. A factor is a variable, the time ``t``, ``sin``/``cos`` of a polynomial,
a tabulated function of a variable or of ``t``, or ``abs`` of a variable (only in ``x*abs(x)``).
A division by anything but a number is allowed only as the whole right side of an algebraic
equation (``z = a/b``: the machine's division loop). The same polynomial form is evaluated for
the digital answer (``solve``) and realised as a circuit (``circuit.py``), so both read the
same equations.
"""
from __future__ import annotations

import ast
import functools
import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..patch import (CONSTANTS, ExprError, _describe_schema_error, evaluate_expression, line_at,
                     plain, read_yaml)
from .factors import ScalingError

SCHEMA_PATH = Path(__file__).resolve().parents[1] / "schema" / "problem.schema.json"
FORMAT_VERSION = 1
#: functions of numbers only (folded to a number when the argument is a number)
NUMERIC_FUNCTIONS = ("sqrt", "exp", "log", "log10", "tan", "atan", "atan2", "min", "max",
                     "round")
_EQ_RE = re.compile(r"^\s*([A-Za-z_][A-Za-z0-9_]*)\s*('?)\s*=(?!=)(.*)$", re.S)
TIME = "t"


class ProblemError(ScalingError):
    """A problem file that cannot be read (file, equation and field in one line)."""


# ---------------------------------------------------------------------------------------------
# Polynomials: {monomial: coefficient}; a monomial is a sorted tuple of factors (repeated for
# powers); a factor is a tuple ("var", name) | ("t",) | ("sin", P) | ("cos", P) |
# ("fn", name, P) | ("abs", P), P a frozen polynomial (tuple of (monomial, coefficient)).
# ---------------------------------------------------------------------------------------------
def _key(obj):
    return repr(obj)


def mono(*factors):
    return tuple(sorted(factors, key=_key))


def const(c):
    return {(): float(c)} if c else {}


def var(name):
    return {(("var", name),): 1.0}


def freeze(p):
    return tuple(sorted(p.items(), key=lambda kv: _key(kv[0])))


def thaw(fp):
    return dict(fp)


def _accumulate(out, m, v):
    """out[m] += v, dropping a term that cancels."""
    v = out.get(m, 0.0) + v
    if v == 0.0:
        out.pop(m, None)
    else:
        out[m] = v


def add(a, b, sign=1.0):
    out = dict(a)
    for m, c in b.items():
        _accumulate(out, m, sign * c)
    return out


def scale(a, k):
    return {m: c * k for m, c in a.items()} if k else {}


def mul(a, b):
    out = {}
    for ma, ca in a.items():
        for mb, cb in b.items():
            _accumulate(out, mono(*(ma + mb)), ca * cb)
    return out


def constant_value(p):
    """The number a polynomial is, or None when it has a non-constant term."""
    if not p:
        return 0.0
    if set(p) == {()}:
        return p[()]
    return None


def variables_of(p, out=None):
    """Names of the variables (and 't') a polynomial reads, nested factors included."""
    out = set() if out is None else out
    for m in p:
        for f in m:
            if f[0] == "var":
                out.add(f[1])
            elif f[0] == "t":
                out.add(TIME)
            else:
                variables_of(thaw(f[-1]), out)
    return out


def factor_text(f):
    kind = f[0]
    if kind == "var":
        return f[1]
    if kind == "t":
        return TIME
    if kind == "fn":
        return f"{f[1]}({poly_text(thaw(f[2]))})"
    return f"{kind}({poly_text(thaw(f[1]))})"


def mono_text(m):
    if not m:
        return "1"
    parts, i = [], 0
    while i < len(m):
        j = i
        while j < len(m) and m[j] == m[i]:
            j += 1
        t = factor_text(m[i])
        parts.append(t if j - i == 1 else f"{t}**{j - i}")
        i = j
    return "*".join(parts)


def poly_text(p):
    if not p:
        return "0"
    out = []
    for m, c in sorted(p.items(), key=lambda kv: _key(kv[0])):
        mt = mono_text(m)
        body = f"{abs(c):.6g}" if mt == "1" else (mt if abs(c) == 1 else f"{abs(c):.6g}*{mt}")
        out.append(("- " if c < 0 else "+ ") + body)
    text = " ".join(out)
    return text[2:] if text.startswith("+ ") else "-" + text[2:]


@dataclass(frozen=True)
class Quotient:
    """z = coefficient * numerator / denominator (an algebraic equation only)."""

    numerator: dict
    denominator: dict


def evaluate(p, env, functions):
    """Value of a polynomial (numpy arrays allowed) with env: name -> value, 't' included."""
    total = 0.0
    for m, c in p.items():
        term = c
        for f in m:
            term = term * evaluate_factor(f, env, functions)
        total = total + term
    return total


def evaluate_factor(f, env, functions):
    kind = f[0]
    if kind == "var":
        return env[f[1]]
    if kind == "t":
        return env[TIME]
    if kind == "fn":
        xs, ys = functions[f[1]]
        return np.interp(evaluate(thaw(f[2]), env, functions), xs, ys)
    arg = evaluate(thaw(f[1]), env, functions)
    return {"sin": np.sin, "cos": np.cos, "abs": np.abs}[kind](arg)


# ---------------------------------------------------------------------------------------------
# The expression parser (ast, whitelist)
# ---------------------------------------------------------------------------------------------
class _Parser:
    def __init__(self, params, names, functions):
        self.params = params          # name -> float
        self.names = names            # variable names
        self.functions = functions    # tabulated function names

    def parse(self, src, top_level_quotient=False):
        try:
            tree = ast.parse(src.strip(), mode="eval")
        except SyntaxError as exc:
            raise ExprError(f"not an expression: {exc.msg}") from None
        body = tree.body
        if top_level_quotient:
            num, den, k = self._quotient_parts(body)
            if den is not None:
                return Quotient(scale(num, k), den)
        return self.walk(body)

    def _quotient_parts(self, node):
        """(numerator, denominator, k) when node is k * a / b with b not a number."""
        if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Div):
            den = self.walk(node.right)
            if constant_value(den) is None:
                return self.walk(node.left), den, 1.0
        return None, None, 1.0

    def walk(self, node):
        if isinstance(node, ast.Constant):
            if isinstance(node.value, (int, float)) and not isinstance(node.value, bool):
                return const(node.value)
            raise ExprError(f"{node.value!r} is not a number")
        if isinstance(node, ast.Name):
            n = node.id
            if n in self.names:
                return var(n)
            if n == TIME:
                return {(("t",),): 1.0}
            if n in self.params:
                return const(self.params[n])
            if n in CONSTANTS:
                return const(CONSTANTS[n])
            known = sorted(set(self.names) | set(self.params) | {TIME})
            import difflib
            hint = difflib.get_close_matches(n, known, n=1)
            raise ExprError(f"unknown name {n!r}" + (f" (did you mean {hint[0]}?)" if hint
                                                      else f" (known: {', '.join(known)})"))
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
            v = self.walk(node.operand)
            return scale(v, -1.0) if isinstance(node.op, ast.USub) else v
        if isinstance(node, ast.BinOp):
            return self.binop(node)
        if isinstance(node, ast.Call):
            return self.call(node)
        raise ExprError(f"{type(node).__name__} is not allowed in an equation (numbers, names, "
                        f"+ - * / **, sin, cos, abs, tabulated functions)")

    def binop(self, node):
        a = self.walk(node.left)
        if isinstance(node.op, ast.Pow):
            e = constant_value(self.walk(node.right))
            if e is None:
                raise ExprError("a power's exponent must be a number")
            ca = constant_value(a)
            if ca is not None:
                return const(evaluate_expression(f"{ca!r}**{e!r}"))
            if e != int(e) or e < 0 or e > 8:
                raise ExprError(f"power {e:g} of a variable: only whole powers 0..8 are "
                                f"realisable (squarers and multipliers)")
            out = const(1.0)
            for _ in range(int(e)):
                out = mul(out, a)
            return out
        b = self.walk(node.right)
        if isinstance(node.op, ast.Add):
            return add(a, b)
        if isinstance(node.op, ast.Sub):
            return add(a, b, -1.0)
        if isinstance(node.op, ast.Mult):
            return mul(a, b)
        if isinstance(node.op, ast.Div):
            cb = constant_value(b)
            if cb is None:
                raise ExprError("division by a variable is realised only as a whole algebraic "
                                "equation (z = a/b): define the quotient as its own variable")
            if cb == 0:
                raise ExprError("division by zero")
            return scale(a, 1.0 / cb)
        if isinstance(node.op, ast.BitXor):
            raise ExprError("^ is not a power: write **")
        raise ExprError(f"operator {type(node.op).__name__} is not allowed (use + - * / **)")

    def call(self, node):
        if not isinstance(node.func, ast.Name) or node.keywords:
            raise ExprError("only plain calls of named functions are allowed")
        fname = node.func.id
        args = [self.walk(a) for a in node.args]
        consts = [constant_value(a) for a in args]
        if all(c is not None for c in consts) and fname in (("sin", "cos", "abs")
                                                            + NUMERIC_FUNCTIONS):
            text = f"{fname}({', '.join(repr(c) for c in consts)})"
            return const(evaluate_expression(text))
        if fname in self.functions or fname in ("sin", "cos", "abs"):
            if len(args) != 1:
                raise ExprError(f"{fname}() takes one argument, got {len(args)}")
            if fname in self.functions:
                return {(("fn", fname, freeze(args[0])),): 1.0}
            return {((fname, freeze(args[0])),): 1.0}
        if fname in NUMERIC_FUNCTIONS:
            raise ExprError(f"{fname}() of a variable is not realisable here (the machine has "
                            f"squarers, multipliers, resolvers and tabulated function "
                            f"generators): tabulate it under functions:")
        raise ExprError(f"unknown function {fname!r} (sin, cos, abs, {', '.join(NUMERIC_FUNCTIONS)}"
                        f"{', ' if self.functions else ''}{', '.join(self.functions)})")


# ---------------------------------------------------------------------------------------------
# The problem
# ---------------------------------------------------------------------------------------------
@dataclass
class Variable:
    name: str
    kind: str                   # "state" or "algebraic"
    rhs: object                 # dict polynomial or Quotient
    equation: str               # the equation text
    initial: float = 0.0
    max: float | None = None    # the user's estimate of the largest |value|
    unit: str = ""
    record: bool = True
    scale: float | None = None  # the scale factor pinned on the patch sheet (V per unit)
    amplifier: str | None = None  # the machine number pinned on the patch sheet


@dataclass
class Problem:
    file: str
    title: str
    machine: str
    parameters: dict
    variables: dict             # name -> Variable, in equation order
    functions: dict             # name -> (xs, ys) arrays
    t_end: float
    time_unit: str
    max_rate: float | None
    document: dict = field(default_factory=dict)
    order: list = field(default_factory=list)   # algebraic variables in evaluation order
    sheet: dict = field(default_factory=dict)   # what is pinned on the patch sheet (sheet:)

    @property
    def states(self):
        return [v for v in self.variables.values() if v.kind == "state"]

    @property
    def algebraic(self):
        return [self.variables[n] for n in self.order]

    def fail(self, message, name=None, fld=None):
        raise ProblemError(message, file=self.file, component=name and f"equation {name}",
                           field=fld)

    # ----- the digital answer -----
    def algebraic_values(self, env):
        """env (states and t) completed with the algebraic variables, in dependency order."""
        for v in self.algebraic:
            if isinstance(v.rhs, Quotient):
                env[v.name] = (evaluate(v.rhs.numerator, env, self.functions)
                               / evaluate(v.rhs.denominator, env, self.functions))
            else:
                env[v.name] = evaluate(v.rhs, env, self.functions)
        return env

    def derivative(self, t, y):
        env = {TIME: t}
        env.update(zip((s.name for s in self.states), y))
        self.algebraic_values(env)
        return np.array([evaluate(s.rhs, env, self.functions) for s in self.states], float)

    def solve(self, t=None, rtol=1e-11, atol=1e-13):
        """The problem integrated directly (scipy solve_ivp, DOP853) on ``t`` (default an even
        grid over the span): env name -> array for every variable and 't'."""
        from scipy.integrate import solve_ivp

        from .. import defaults
        if t is None:
            t = np.linspace(0.0, self.t_end, defaults.SCALING_PRERUN_SAMPLES)
        t = np.asarray(t, float)
        states = self.states
        y0 = [s.initial for s in states]
        env = {TIME: t}
        if states:
            sol = solve_ivp(self.derivative, (0.0, float(t[-1])), y0, method="DOP853",
                            t_eval=t, rtol=rtol, atol=atol)
            if not sol.success or sol.y.shape[1] != len(t):
                raise ScalingError(f"the digital pre-run failed: {sol.message}", file=self.file)
            env.update(zip((s.name for s in states), sol.y))
        return self.algebraic_values(env)


def problem_schema():
    return json.loads(SCHEMA_PATH.read_text(encoding="utf-8"))


@functools.lru_cache(maxsize=1)
def _validator():
    import jsonschema
    return jsonschema.Draft202012Validator(problem_schema())


def load_problem(path):
    p = Path(path)
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise ProblemError(f"cannot read the problem file: {exc.strerror or exc}",
                           file=str(path)) from None
    return load_problem_text(data, file=str(path))


def load_problem_text(text, file="<problem>"):
    """Read and check a problem document (YAML text)."""
    doc = read_yaml(text, file=file, error=ProblemError)
    if not isinstance(doc, dict):
        raise ProblemError("a problem file is a mapping (problem: 1, equations:, time:)",
                           file=file)
    if isinstance(doc.get("base"), str):
        doc = _with_base(doc, file)
    errors = list(_validator().iter_errors(doc))
    if errors:
        err = min(errors, key=lambda e: line_at(doc, list(e.absolute_path)) or 0)
        msg, path = _describe_schema_error(err)
        fld = ".".join(str(k) for k in path) or None
        raise ProblemError(msg, file=file, line=line_at(doc, path), field=fld)
    return _build(doc, file)


#: sections of a base problem that a problem built on it merges name by name
MERGED = ("parameters", "variables", "functions")


def _with_base(doc, file):
    """A problem built on another (``base: ../vanderpol.yaml``, relative to this file): the
    base's document, this one's sections over it, ``parameters``/``variables``/``functions``
    merged name by name (a variable's entries merged too). The teaching patches pin their
    sheets this way without writing the equations twice."""
    path = Path(file).parent / doc["base"]
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise ProblemError(f"cannot read the base problem {doc['base']}: "
                           f"{exc.strerror or exc}", file=file, line=line_at(doc, ["base"]),
                           field="base") from None
    base = read_yaml(data, file=str(path), error=ProblemError)
    if not isinstance(base, dict) or "base" in base:
        raise ProblemError(f"the base problem {doc['base']} is not a problem mapping without "
                           f"a base of its own", file=file, field="base")
    out = dict(base)
    for key, value in doc.items():
        if key == "base":
            continue
        if key in MERGED and isinstance(value, dict) and isinstance(base.get(key), dict):
            merged = dict(base[key])
            for name, entry in value.items():
                if isinstance(entry, dict) and isinstance(merged.get(name), dict):
                    merged[name] = {**merged[name], **entry}
                else:
                    merged[name] = entry
            out[key] = merged
        else:
            out[key] = value
    return out


def _number(raw, scope, file, line, fld, name=None):
    try:
        v = float(evaluate_expression(raw, scope))
    except ExprError as exc:
        raise ProblemError(f"{exc} in {raw!r}", file=file, line=line,
                           component=name and f"equation {name}", field=fld) from None
    if not math.isfinite(v):
        raise ProblemError(f"{raw!r} is not finite", file=file, line=line, field=fld)
    return v


def _parameters(doc, file):
    raw = doc.get("parameters") or {}
    done, busy = {}, set()

    def get(n):
        if n in done:
            return done[n]
        if n not in raw:
            raise KeyError(n)
        if n in busy:
            raise ProblemError(f"parameter {n} uses itself", file=file, field=f"parameters.{n}")
        busy.add(n)
        done[n] = _number(raw[n], get, file, line_at(doc, ["parameters", n]), f"parameters.{n}")
        busy.discard(n)
        return done[n]

    for n in raw:
        if n == TIME or n in CONSTANTS:
            raise ProblemError(f"{n!r} is reserved (time or a constant)", file=file,
                               line=line_at(doc, ["parameters", n]), field=f"parameters.{n}")
        get(n)
    return done


def _build(doc, file):
    params = _parameters(doc, file)
    vdecl = doc.get("variables") or {}
    eqs = doc["equations"]
    functions = {}
    for fname, spec in (doc.get("functions") or {}).items():
        fld = f"functions.{fname}"
        line = line_at(doc, ["functions", fname])
        xs = [_number(v, params, file, line, fld + ".x") for v in spec["x"]]
        ys = [_number(v, params, file, line, fld + ".y") for v in spec["y"]]
        if len(xs) != len(ys):
            raise ProblemError(f"y has {len(ys)} values but x has {len(xs)}", file=file,
                               line=line, field=fld + ".y")
        if any(b <= a for a, b in zip(xs, xs[1:])):
            raise ProblemError("x must be strictly increasing", file=file, line=line,
                               field=fld + ".x")
        functions[fname] = (np.array(xs), np.array(ys))
    heads = []
    for i, text in enumerate(eqs):
        m = _EQ_RE.match(text)
        line = line_at(doc, ["equations", i])
        if not m:
            raise ProblemError(f"{text!r} is not NAME' = EXPRESSION or NAME = EXPRESSION",
                               file=file, line=line, field=f"equations[{i}]")
        heads.append((m.group(1), bool(m.group(2)), m.group(3), line, i, text.strip()))
    names = [h[0] for h in heads]
    for n in names:
        if names.count(n) > 1:
            raise ProblemError(f"{n} has two equations", file=file, field="equations",
                               component=f"equation {n}")
        if n in params or n in functions or n == TIME or n in CONSTANTS:
            raise ProblemError(f"{n} is a parameter, function or reserved name",
                               file=file, field="equations", component=f"equation {n}")
    for n in vdecl:
        if n not in names:
            raise ProblemError(f"variable {n} has no equation", file=file,
                               line=line_at(doc, ["variables", n]), field=f"variables.{n}")
    parser = _Parser(params, names, list(functions))
    variables = {}
    for n, is_state, rhs_text, line, i, text in heads:
        try:
            rhs = parser.parse(rhs_text, top_level_quotient=not is_state)
        except ExprError as exc:
            raise ProblemError(str(exc), file=file, line=line, component=f"equation {n}",
                               field=f"equations[{i}]") from None
        decl = vdecl.get(n) or {}
        vline = line_at(doc, ["variables", n])
        if not is_state and "initial" in decl:
            raise ProblemError(f"{n} is algebraic ({n} = ...): it has no initial value",
                               file=file, line=vline, field=f"variables.{n}.initial")
        initial = _number(decl.get("initial", 0), params, file, vline,
                          f"variables.{n}.initial", n)
        mx = decl.get("max")
        mx = None if mx is None else _number(mx, params, file, vline, f"variables.{n}.max", n)
        if mx is not None and mx <= 0:
            raise ProblemError(f"max must be positive, got {mx:g}", file=file, line=vline,
                               field=f"variables.{n}.max", component=f"equation {n}")
        pinned = decl.get("scale")
        pinned = None if pinned is None else _number(pinned, params, file, vline,
                                                     f"variables.{n}.scale", n)
        if pinned is not None and pinned <= 0:
            raise ProblemError(f"scale must be positive, got {pinned:g}", file=file, line=vline,
                               field=f"variables.{n}.scale", component=f"equation {n}")
        variables[n] = Variable(n, "state" if is_state else "algebraic", rhs, text, initial, mx,
                                str(decl.get("unit", "")), bool(decl.get("record", True)),
                                pinned, decl.get("amplifier"))
    tdoc = doc["time"]
    t_end = _number(tdoc["end"], params, file, line_at(doc, ["time"]), "time.end")
    if t_end <= 0:
        raise ProblemError(f"time.end must be positive, got {t_end:g}", file=file,
                           field="time.end")
    max_rate = tdoc.get("max_rate")
    max_rate = None if max_rate is None else _number(max_rate, params, file, None,
                                                     "time.max_rate")
    prob = Problem(file=file, title=str(doc.get("title") or Path(file).stem),
                   machine=str(doc.get("machine") or "pace-231r"), parameters=params,
                   variables=variables, functions=functions, t_end=t_end,
                   time_unit=str(tdoc.get("unit", "s")), max_rate=max_rate,
                   document=plain(doc), sheet=plain(doc.get("sheet") or {}))
    for n in prob.sheet.get("parameters", []):
        if n not in params:
            raise ProblemError(f"{n!r} is not a parameter of the problem", file=file,
                               line=line_at(doc, ["sheet", "parameters"]),
                               field="sheet.parameters")
    prob.order = _algebraic_order(prob)
    return prob


def rhs_variables(v):
    if isinstance(v.rhs, Quotient):
        return variables_of(v.rhs.numerator) | variables_of(v.rhs.denominator)
    return variables_of(v.rhs)


def _algebraic_order(prob):
    alg = [v.name for v in prob.variables.values() if v.kind == "algebraic"]
    deps = {n: rhs_variables(prob.variables[n]) & set(alg) for n in alg}
    order, done = [], set()
    while len(order) < len(alg):
        ready = [n for n in alg if n not in done and deps[n] <= done]
        if not ready:
            loop = sorted(n for n in alg if n not in done)
            raise ProblemError(f"algebraic variables depend on each other in a loop: "
                               f"{', '.join(loop)}", file=prob.file, field="equations")
        for n in ready:
            order.append(n)
            done.add(n)
    return order

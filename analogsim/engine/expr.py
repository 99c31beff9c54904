"""Expression nodes: each component's arithmetic, written once.

A component's template (``emit``, ``emit_deriv``, ``emit_reset``; see ``analogsim/component.py``)
returns one node per output (per state) built from leaves and operations:

* leaves: ``const`` (a structural number), ``param`` (a setting that may differ between cases:
  its key, value and declared bounds), ``u`` (an input port), ``x`` (a state), ``t`` (machine
  time), ``array`` (structural numbers, for ``interp``);
* operations: ``+ - * / %``, unary ``-``, comparisons ``< <= > >=``, ``&`` ``|`` ``~`` (logic),
  the functions of ``FUNCS``, ``where(c, a, b)``, ``clip(v, lo, hi)`` (np.clip: NaN stays NaN)
  and ``interp(v, xp, fp)`` (np.interp: clamped ends).

Nodes are immutable and compare (and hash) by structure, so a node used twice is one node: a
DAG. From a list of nodes everything else is derived, never by reading text back:

* ``Renderer``: source text, scalar (math module, plain floats) or batch (numpy), with the
  names of the leaves supplied by the caller; a node used more than once becomes a temporary;
* ``Evaluator``: the evaluation (the component's own ``output``/``deriv``/``reset_state``):
  its nodes rendered once into a small function of ``(t, u, x)``, plain floats or numpy with
  a trailing batch axis, chosen by the arguments;
* ``bounds(nodes, leaf_bounds)``: interval bounds from bounds of the leaves. Every bound is
  computed with the same floating-point operation as the rendered code on the endpoints
  (round to nearest is monotone), so it holds for the rounded values too.
"""
from __future__ import annotations

import bisect
import functools
import math
import operator

import numpy as np

UNBOUNDED = (-math.inf, math.inf)
_LEAVES = frozenset(("const", "param", "u", "x", "t", "array"))
_ATOM, _UNARY = 9, 7


def _corners(f, a, b):
    """Bounds of f, monotone in each argument, on the intervals a and b (inf * 0: unbounded)."""
    c = (f(a[0], b[0]), f(a[0], b[1]), f(a[1], b[0]), f(a[1], b[1]))
    return UNBOUNDED if any(v != v for v in c) else (min(c), max(c))


def _logic(*iv):
    return (0.0, 1.0)


def _abs(a):
    lo, hi = abs(a[0]), abs(a[1])
    return (0.0 if a[0] <= 0.0 <= a[1] else min(lo, hi), max(lo, hi))


def _clip(v, lo, hi):
    iv = (min(max(v[0], lo[0]), hi[0]), min(max(v[1], lo[1]), hi[1]))
    if lo[1] > hi[0]:  # lo may exceed hi: the scalar text may then give lo
        iv = (min(iv[0], lo[0]), max(iv[1], lo[1]))
    return iv


#: functions a template may call: name -> (scalar spelling, batch spelling, interval rule on the
#: arguments' (lo, hi); None: unbounded)
FUNCS = {
    "abs": ("abs", "_np.abs", _abs), "sin": ("_m.sin", "_np.sin", lambda a: (-1.0, 1.0)),
    "cos": ("_m.cos", "_np.cos", lambda a: (-1.0, 1.0)), "tan": ("_m.tan", "_np.tan", None),
    "atan2": ("_m.atan2", "_np.arctan2", lambda a, b: (-math.pi, math.pi)),
    "hypot": ("_m.hypot", "_np.hypot",
              lambda *iv: (0.0, math.hypot(*(max(abs(lo), abs(hi)) for lo, hi in iv)))),
    "sqrt": ("_m.sqrt", "_np.sqrt", None), "exp": ("_m.exp", "_np.exp", None),
    "log": ("_m.log", "_np.log", None), "tanh": ("_m.tanh", "_np.tanh", lambda a: (-1.0, 1.0)),
    "atan": ("_m.atan", "_np.arctan", None), "asin": ("_m.asin", "_np.arcsin", None),
    "acos": ("_m.acos", "_np.arccos", None),
    "floor": ("_m.floor", "_np.floor", lambda a: (float(math.floor(a[0])), float(math.floor(a[1])))
              if all(map(math.isfinite, a)) else UNBOUNDED),
    "min": ("min", "_np.minimum", lambda *iv: (min(v[0] for v in iv), min(v[1] for v in iv))),
    "max": ("max", "_np.maximum", lambda *iv: (max(v[0] for v in iv), max(v[1] for v in iv))),
}

#: the other operations: op -> (scalar text, batch text (None: the scalar one), precedence level
#: of the text, interval rule on the operands' (lo, hi)). In a text ``{i}`` is operand i and
#: ``{i:L}`` operand i, in parentheses unless its own level is L or more.
OPS = {
    "add": ("{0:5} + {1:6}", None, 5, lambda a, b: (a[0] + b[0], a[1] + b[1])),
    "sub": ("{0:5} - {1:6}", None, 5, lambda a, b: (a[0] - b[1], a[1] - b[0])),
    "mul": ("{0:6} * {1:7}", None, 6, lambda a, b: _corners(operator.mul, a, b)),
    # a divisor that keeps its sign: monotone in each argument
    "div": ("{0:6} / {1:7}", None, 6, lambda a, b: _corners(operator.truediv, a, b)
            if b[0] > 0.0 or b[1] < 0.0 else UNBOUNDED),
    "mod": ("{0:6} % {1:7}", None, 6, lambda a, b: (0.0, b[1]) if b[0] == b[1] > 0.0
            else UNBOUNDED),
    "lt": ("{0:5} < {1:5}", None, 4, _logic), "le": ("{0:5} <= {1:5}", None, 4, _logic),
    "gt": ("{0:5} > {1:5}", None, 4, _logic), "ge": ("{0:5} >= {1:5}", None, 4, _logic),
    "and": ("({0:5} and {1:5})", "({0:9} & {1:9})", _ATOM, _logic),
    "or": ("({0:5} or {1:5})", "({0:9} | {1:9})", _ATOM, _logic),
    "not": ("(not {0:5})", "(~{0:9})", _ATOM, _logic),
    "neg": ("-{0:8}", None, _UNARY, lambda a: (-a[1], -a[0])),
    "where": ("({1} if {0:5} else {2})", "_np.where({0}, {1}, {2})", _ATOM,
              lambda c, a, b: (min(a[0], b[0]), max(a[1], b[1]))),
    "clip": ("({2} if {0} > {2} else ({1} if {0} < {1} else {0}))",  # np.clip: NaN stays NaN
             "_np.minimum(_np.maximum({0}, {1}), {2})", _ATOM, _clip),
    # unbounded: its rounding may leave the breakpoints' range
    "interp": ("_interp({0}, {1}, {2})", "_np.interp({0}, {1}, {2})", _ATOM, None),
}
#: scalar texts of functions written without a call: min(a, b) and max(a, b) as the builtins
#: choose (b only if b < a, resp. b > a: the first argument on a tie or a NaN); floor as np.floor
#: (a float)
_INLINE_FN = {("min", 2): "({1:5} if {1:5} < {0:5} else {0:5})",
              ("max", 2): "({1:5} if {1:5} > {0:5} else {0:5})", ("floor", 1): "({0:7} // 1.0)"}


def lit(value):
    """A float as source text (inf and nan through the namespace names ``_INF``, ``_NAN``)."""
    v = float(value)
    if math.isnan(v):
        return "_NAN"
    if math.isinf(v):
        return "_INF" if v > 0 else "(-_INF)"
    return repr(v)


def tuple_text(names):
    """Source text of a tuple of the given names (or expressions), a trailing comma each."""
    return "(" + "".join(f"{n}, " for n in names) + ")"


class Node:
    """One expression node (see the module notes); build with the functions below. The python
    operators build nodes (numbers become constants)."""

    __slots__ = ("op", "args", "children", "_key", "_hash")

    def __init__(self, op, args, key=None):
        args = tuple(args)
        setattr_ = object.__setattr__
        setattr_(self, "op", op)
        setattr_(self, "args", args)
        setattr_(self, "children", () if op in _LEAVES else
                 tuple(a for a in args if isinstance(a, Node)))
        key = (op,) + args if key is None else key
        setattr_(self, "_key", key)
        setattr_(self, "_hash", hash(key))

    def __setattr__(self, name, value):
        raise AttributeError("expression nodes are immutable")

    def __hash__(self):
        return self._hash

    def __eq__(self, other):
        return self is other or (isinstance(other, Node) and self._hash == other._hash and
                                 self._key == other._key)

    def __bool__(self):
        raise TypeError("an expression node has no truth value: use where(), not if")

    def __repr__(self):
        return Renderer(True, lambda leaf: f"{leaf.op}{leaf.args[:1]}").render([self])[1][0]

    def __neg__(self):
        return _neg(self)

    def __invert__(self):
        return Node("not", (self,))


for _py, _op in (("add", "add"), ("sub", "sub"), ("mul", "mul"), ("truediv", "div"),
                 ("mod", "mod"), ("lt", ""), ("le", ""), ("gt", ""), ("ge", ""), ("and", ""),
                 ("or", "")):
    setattr(Node, f"__{_py}__", lambda self, o, op=_op or _py: _bin(op, self, o))
    if _op:  # the reflected form of an arithmetic operator
        setattr(Node, f"__r{_py}__", lambda self, o, op=_op: _bin(op, o, self))


def node(value):
    """A node as it is; a number as a constant."""
    if isinstance(value, Node):
        return value
    if isinstance(value, (int, float, np.floating, np.integer)) and not isinstance(value, bool):
        return const(value)
    raise TypeError(f"not an expression: {value!r}")


def _is(n, value):
    """n is the constant ``value`` (the sign of a zero counts)."""
    return n.op == "const" and repr(n.args[0]) == repr(value)


#: constant operands folded at construction (python floats: the IEEE operation the rendered
#: code would do on the same two numbers)
_FOLD = {"add": operator.add, "sub": operator.sub, "mul": operator.mul, "div": operator.truediv}


def _bin(op, a, b):
    """A binary node, with the folds that are exact for every operand (NaN, infinities and
    signed zeros included, so a folded expression evaluates to the same bits): constant op
    constant; x * 1, 1 * x, x / 1 -> x; x * -1, -1 * x, x / -1 -> -x; x - 0, x + (-0),
    (-0) + x -> x; x + (-y), (-y) + x -> x - y; x - (-y) -> x + y (IEEE defines x - y as
    x + (-y), and addition commutes). Nothing that would reorder an evaluation is done."""
    a, b = node(a), node(b)
    if op in _FOLD:
        if a.op == "const" and b.op == "const" and (op != "div" or b.args[0] != 0.0):
            return const(_FOLD[op](a.args[0], b.args[0]))
        if op in ("mul", "div") and (_is(b, 1.0) or _is(b, -1.0)):
            return a if _is(b, 1.0) else _neg(a)
        if op == "mul" and (_is(a, 1.0) or _is(a, -1.0)):
            return b if _is(a, 1.0) else _neg(b)
        if (op == "sub" and _is(b, 0.0)) or (op == "add" and _is(b, -0.0)):
            return a
        if op == "add" and _is(a, -0.0):
            return b
        if op == "add" and b.op == "neg":
            return Node("sub", (a, b.args[0]))
        if op == "add" and a.op == "neg":
            return Node("sub", (b, a.args[0]))
        if op == "sub" and b.op == "neg":
            return Node("add", (a, b.args[0]))
    return Node(op, (a, b))


def _neg(a):
    """-a; -(-x) -> x, -(constant) -> the constant negated (exact)."""
    if a.op == "neg":
        return a.args[0]
    if a.op == "const":
        return const(-a.args[0])
    return Node("neg", (a,))


def const(value):
    v = float(value)
    return Node("const", (v,), ("const", repr(v)))


def param(key, value, lo=None, hi=None):
    """A setting: rendered as a parameter of the generated program (cases may differ)."""
    return Node("param", (key, float(value), -math.inf if lo is None else float(lo),
                          math.inf if hi is None else float(hi)), ("param", key))


def inp(index, port=""):
    return Node("u", (int(index), port), ("u", int(index)))


def state(j):
    return Node("x", (int(j),))


def array(values):
    return Node("array", (tuple(float(v) for v in np.asarray(values, dtype=float).ravel()),))


TIME = Node("t", ())
ZERO = const(0.0)


def call(name, *args):
    if name not in FUNCS:
        raise KeyError(f"no function {name!r} for templates")
    return Node("fn", (name,) + tuple(node(a) for a in args))


def where(cond, a, b):
    return Node("where", (node(cond), node(a), node(b)))


def clip(v, lo, hi):
    """np.clip semantics: NaN stays NaN."""
    return Node("clip", (node(v), node(lo), node(hi)))


def interp(v, xp, fp):
    """Piecewise-linear through (xp, fp), clamped ends (np.interp); xp, fp: ``array`` nodes."""
    return Node("interp", (node(v), xp, fp))


def _walk(roots, skip=()):
    """(order, uses) of the DAG below ``roots``: every node once, children first and left to
    right (depth first), none below a node of ``skip``; the number of parents of every node."""
    uses, order, stack = {}, [], [(r, False) for r in reversed(roots)]
    while stack:
        n, done = stack.pop()
        if done:
            order.append(n)
            continue
        seen = uses.get(n, 0)
        uses[n] = seen + 1
        if not seen and not (skip and n in skip):
            stack.append((n, True))
            for c in reversed(n.children):
                stack.append((c, False))
    return order, uses


def leaves(nodes):
    """Every distinct leaf the nodes read, in first-seen order (depth first)."""
    return [n for n in _walk(list(nodes))[0] if n.op in _LEAVES]


# -- source text --------------------------------------------------------------------------------
class _Text:
    """A node's text and its precedence level; formatted with a level L (``{i:L}`` in a text of
    ``OPS``) it is put in parentheses when its own level is below L."""

    __slots__ = ("text", "level")

    def __init__(self, text, level=_ATOM):
        self.text, self.level = text, level

    def __format__(self, spec):
        return self.text if not spec or self.level >= int(spec) else f"({self.text})"


def _rereads(n):
    """The scalar text of n reads each operand more than once (clip, min, max, a written-out
    interp)."""
    return (n.op == "clip" or _inline_interp(n) or
            (n.op == "fn" and n.args[0] in ("min", "max") and len(n.args) == 3))


class Renderer:
    """Source text of nodes, scalar (math, plain floats) or batch (numpy) flavour.

    ``name(leaf)`` gives the text of an input, state, parameter, time or array leaf (called once
    per distinct leaf). ``render(roots)`` -> (lines, expressions): ``lines`` assign the
    temporaries (``<prefix><n> = ...``: every node used more than once, and in the scalar
    flavour every operand of a clip, min or max, which its text reads more than once), in order;
    ``helpers`` collects the Python helpers the text calls (``_interp``)."""

    def __init__(self, scalar, name, prefix="_e"):
        self.scalar = scalar
        self.name = name
        self.prefix = prefix
        self.helpers = set()
        self._memo = {}
        self._ntemp = 0

    def render(self, roots):
        roots = [node(r) for r in roots]
        order, uses = _walk(roots, self._memo)
        for n in order if self.scalar else ():
            if _rereads(n):  # its text reads each operand more than once
                for c in n.children:
                    uses[c] += 1
        lines = []
        for n in order:  # children before parents
            text = self._text(n)
            if n.op not in _LEAVES and uses[n] > 1:
                tname = f"{self.prefix}{self._ntemp}"
                self._ntemp += 1
                lines.append(f"{tname} = {text.text}")
                text = _Text(tname)
            self._memo[n] = text
        return lines, [self._memo[r].text for r in roots]

    def _text(self, n):
        op, a = n.op, n.args
        if op == "const":
            t = lit(a[0])
            return _Text(t, _UNARY if t.startswith("-") else _ATOM)
        if op in _LEAVES:
            return _Text(self.name(n))
        kids = list(map(self._memo.__getitem__, n.children))
        if op == "fn":
            inline = self.scalar and _INLINE_FN.get((a[0], len(kids)))
            spelled = FUNCS[a[0]][0 if self.scalar else 1]
            return _Text(inline.format(*kids) if inline else
                         f"{spelled}({', '.join(k.text for k in kids)})")
        if self.scalar and _inline_interp(n):
            return _Text(_interp_text(format(kids[0], "5"), a[1].args[0], a[2].args[0]))
        if self.scalar and op == "interp":
            self.helpers.add("_interp")
        text, batch, level, _ = OPS[op]
        return _Text((text if self.scalar or batch is None else batch).format(*kids), level)


#: an interp of at most this many breakpoints is written out in the scalar flavour
INLINE_INTERP = 33


def _inline_interp(n):
    return n.op == "interp" and len(n.args[1].args[0]) <= INLINE_INTERP


def _interp_text(v, xp, fp):
    """``_interp(v, xp, fp)`` written out: the clamped ends, then a binary search of the
    segments of nonzero width as nested conditionals (the segment of the largest xp[j] <= v,
    as bisect finds it), each segment its slope (the same division of constants) times
    (v - xp[j]) plus fp[j]: the helper's arithmetic, so the same bits; NaN stays NaN."""
    segs = [j for j in range(len(xp) - 1) if xp[j + 1] != xp[j]]

    def tree(js):
        if len(js) == 1:
            j = js[0]
            slope = (fp[j + 1] - fp[j]) / (xp[j + 1] - xp[j])
            return f"{lit(slope)} * ({v} - {lit(xp[j])}) + {lit(fp[j])}"
        mid = len(js) // 2
        return f"({tree(js[mid:])} if {v} >= {lit(xp[js[mid]])} else {tree(js[:mid])})"

    inner = tree(segs) if segs else v  # no segment: only a NaN gets there
    return (f"({lit(fp[0])} if {v} <= {lit(xp[0])} else "
            f"({lit(fp[-1])} if {v} >= {lit(xp[-1])} else {inner}))")


# -- the component's own evaluation, from its nodes ----------------------------------------------
def _interp(v, xp, fp):
    """np.interp for one float (clamped ends)."""
    if v != v:
        return v
    if v <= xp[0]:
        return fp[0]
    if v >= xp[-1]:
        return fp[-1]
    j = bisect.bisect_right(xp, v) - 1
    return (fp[j + 1] - fp[j]) / (xp[j + 1] - xp[j]) * (v - xp[j]) + fp[j]


NAMESPACE = {"_m": math, "_np": np, "_interp": _interp, "_INF": math.inf, "_NAN": math.nan}


@functools.lru_cache(maxsize=4096)
def _function(text):
    ns = dict(NAMESPACE)
    exec(compile(text, "<analogsim component>", "exec"), ns)  # noqa: S102  (rendered from nodes)
    return ns["_f"]


def per_state(values, x):
    """Stack one value per state, each broadcast to the shape of the matching ``x[j]``."""
    out = [np.broadcast_arrays(value, x[j])[0] for j, value in enumerate(values)]
    return np.array(out, dtype=float).reshape((len(out),) + (out[0].shape if out else ()))


def _flat(v):
    if type(v) is np.ndarray:
        return v.ndim <= 1
    return all(np.ndim(e) == 0 for e in v)


_SCALARS = (float, int, np.float64)


class Evaluator:
    """``f(t, u, x)`` of a component's nodes: the nodes rendered once into a function (scalar
    flavour when t and every entry of u and x are plain numbers, else numpy, batch axis last).
    Functions of equal text are shared; parameter values and arrays are arguments.
    ``stacked``: the values are one per state (``per_state``: an array broadcast to x)."""

    def __init__(self, nodes, stacked=False):
        self.nodes = list(nodes)
        self.stacked = stacked
        self._fn = [None, None]  # batch, scalar
        found = leaves(self.nodes)
        params = [leaf for leaf in found if leaf.op == "param"]
        arrays = [leaf for leaf in found if leaf.op == "array"]
        self.P = tuple(leaf.args[1] for leaf in params)
        self.A = (tuple(np.array(leaf.args[0]) for leaf in arrays),
                  tuple(leaf.args[0] for leaf in arrays))
        self._names = {**{leaf: f"P[{i}]" for i, leaf in enumerate(params)},
                       **{leaf: f"A[{i}]" for i, leaf in enumerate(arrays)}, TIME: "t"}

    def function(self, scalar):
        """The rendered function ``(t, u, x, P, A) -> [values]`` of one flavour."""
        fn = self._fn[scalar]
        if fn is None:
            r = Renderer(scalar, lambda n: self._names.get(n) or f"{n.op}[{n.args[0]}]")
            lines, exprs = r.render(self.nodes)
            text = "\n    ".join(["def _f(t, u, x, P, A):"] + lines +
                                  ["return [" + ", ".join(exprs) + "]"]) + "\n"
            fn = self._fn[scalar] = _function(text)
        return fn

    def __call__(self, t, u, x):
        if type(t) in _SCALARS and _flat(u) and _flat(x):
            out = (self._fn[1] or self.function(True))(t, u, x, self.P, self.A[1])
            return np.array(out, dtype=float) if self.stacked else out
        out = self.function(False)(t, u, x, self.P, self.A[0])
        return per_state(out, x) if self.stacked else [np.asarray(v)[()] for v in out]


# -- interval bounds ----------------------------------------------------------------------------
def bounds(nodes, leaf_bounds=lambda leaf: None):
    """(lo, hi) of every node, from ``leaf_bounds(leaf)`` of its inputs, states and time
    (None: unbounded; a parameter's declared bounds and a constant's value are its own), by the
    interval rules of ``OPS`` and ``FUNCS``."""
    memo = {}

    def bd(n):
        iv = memo.get(n)
        if iv is None:
            op, a = n.op, n.args
            if op == "const":
                iv = (a[0], a[0])
            elif op in _LEAVES:
                iv = leaf_bounds(n) or ((a[2], a[3]) if op == "param" else UNBOUNDED)
            else:
                rule = FUNCS[a[0]][2] if op == "fn" else OPS[op][3]
                iv = rule(*map(bd, n.children)) if rule else UNBOUNDED
            iv = memo[n] = UNBOUNDED if iv[0] != iv[0] or iv[1] != iv[1] else iv
        return iv

    with np.errstate(all="ignore"):
        try:
            return [bd(node(n)) for n in nodes]
        except (OverflowError, ValueError, ZeroDivisionError):
            return [UNBOUNDED] * len(nodes)


# -- what a template sees ------------------------------------------------------------------------
class Context:
    """The ``ctx`` handed to a component's templates: its leaves and the node functions.

    ``u(port)`` is an input; an input with no cord reads ground, the constant 0 (before the
    wiring is bound every input is taken as wired); ``wired(port)`` says which; ``x(j)`` a
    state; ``t`` machine time; ``param(key, value)`` a setting (bounds: the declared ones of
    ``PARAMS[key]``, or given); ``const(value)``; ``array(values)``; ``fn(name, *args)``;
    ``where``, ``clip``, ``interp``."""

    t = TIME

    def __init__(self, component=None):
        self.component = component

    def wired(self, port):
        comp = self.component
        return comp is None or not getattr(comp, "wired", False) or port in comp.connected

    def u(self, port):
        comp = self.component
        if comp is None:
            return inp(0, port)
        try:
            i = comp.index[port]
        except KeyError:
            from ..errors import PatchError
            raise PatchError(f"template asks for input {port!r}, which a {comp.type_name} has "
                             f"not", component=comp.name) from None
        return inp(i, port) if self.wired(port) else ZERO

    def param(self, key, value, bounds=None):
        if bounds is None:
            spec = getattr(self.component, "PARAMS", {}).get(key)
            bounds = (getattr(spec, "lo", None), getattr(spec, "hi", None))
        return param(key, value, *bounds)

    x = staticmethod(state)
    const = staticmethod(const)
    array = staticmethod(array)
    fn = staticmethod(call)
    where = staticmethod(where)
    clip = staticmethod(clip)
    interp = staticmethod(interp)

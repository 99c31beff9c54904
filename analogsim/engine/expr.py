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

import numpy as np

UNBOUNDED = (-math.inf, math.inf)

#: functions a template may call: name -> (scalar spelling, batch spelling)
FUNCS = {
    "abs": ("abs", "_np.abs"), "sin": ("_m.sin", "_np.sin"), "cos": ("_m.cos", "_np.cos"),
    "tan": ("_m.tan", "_np.tan"), "atan2": ("_m.atan2", "_np.arctan2"),
    "hypot": ("_m.hypot", "_np.hypot"), "sqrt": ("_m.sqrt", "_np.sqrt"),
    "exp": ("_m.exp", "_np.exp"), "log": ("_m.log", "_np.log"), "tanh": ("_m.tanh", "_np.tanh"),
    "atan": ("_m.atan", "_np.arctan"), "asin": ("_m.asin", "_np.arcsin"),
    "acos": ("_m.acos", "_np.arccos"), "floor": ("_m.floor", "_np.floor"),
    "min": ("min", "_np.minimum"), "max": ("max", "_np.maximum"),
}

#: binary operators: op -> (text, precedence level)
_BIN = {"add": ("+", 5), "sub": ("-", 5), "mul": ("*", 6), "div": ("/", 6), "mod": ("%", 6),
        "lt": ("<", 4), "le": ("<=", 4), "gt": (">", 4), "ge": (">=", 4)}
#: scalar min(a, b) and max(a, b) as the builtins choose (b only if b < a, resp. b > a: the
#: first argument on a tie or a NaN), written as a conditional expression (no call)
_MINMAX = {"min": "<", "max": ">"}


def _minmax(n):
    return n.op == "fn" and n.args[0] in _MINMAX and len(n.args) == 3


_LEAVES = frozenset(("const", "param", "u", "x", "t", "array"))
_ATOM, _UNARY = 9, 7


def lit(value):
    """A float as source text (inf and nan through the namespace names ``_INF``, ``_NAN``)."""
    v = float(value)
    if math.isnan(v):
        return "_NAN"
    if math.isinf(v):
        return "_INF" if v > 0 else "(-_INF)"
    return repr(v)


class Node:
    """One expression node (see the module notes); build with the functions below."""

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

    # arithmetic: python numbers become constants
    def __add__(self, o): return _bin("add", self, o)
    def __radd__(self, o): return _bin("add", o, self)
    def __sub__(self, o): return _bin("sub", self, o)
    def __rsub__(self, o): return _bin("sub", o, self)
    def __mul__(self, o): return _bin("mul", self, o)
    def __rmul__(self, o): return _bin("mul", o, self)
    def __truediv__(self, o): return _bin("div", self, o)
    def __rtruediv__(self, o): return _bin("div", o, self)
    def __mod__(self, o): return _bin("mod", self, o)
    def __rmod__(self, o): return _bin("mod", o, self)
    def __neg__(self): return _neg(self)
    def __lt__(self, o): return _bin("lt", self, o)
    def __le__(self, o): return _bin("le", self, o)
    def __gt__(self, o): return _bin("gt", self, o)
    def __ge__(self, o): return _bin("ge", self, o)
    def __and__(self, o): return _bin("and", self, o)
    def __or__(self, o): return _bin("or", self, o)
    def __invert__(self): return Node("not", (self,))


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
_FOLD = {"add": float.__add__, "sub": float.__sub__, "mul": float.__mul__}


def _bin(op, a, b):
    """A binary node, with the folds that are exact for every operand (NaN, infinities and
    signed zeros included, so a folded expression evaluates to the same bits): constant op
    constant; x * 1, 1 * x, x / 1 -> x; x * -1, -1 * x, x / -1 -> -x; x - 0, x + (-0),
    (-0) + x -> x; x + (-y), (-y) + x -> x - y; x - (-y) -> x + y (IEEE defines x - y as
    x + (-y), and addition commutes). Nothing that would reorder an evaluation is done."""
    a, b = node(a), node(b)
    if op in _FOLD or op == "div":
        if a.op == "const" and b.op == "const" and (op != "div" or b.args[0] != 0.0):
            return const(_FOLD[op](a.args[0], b.args[0]) if op != "div"
                         else a.args[0] / b.args[0])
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


def leaves(nodes):
    """Every distinct leaf the nodes read, in first-seen order (depth first)."""
    out, seen, stack = [], set(), list(reversed(list(nodes)))
    while stack:
        n = stack.pop()
        if n in seen:
            continue
        seen.add(n)
        if n.op in _LEAVES:
            out.append(n)
        else:
            stack.extend(reversed(n.children))
    return out


# -- source text --------------------------------------------------------------------------------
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
        uses, seen, order = {}, set(), []
        stack = [(r, False) for r in reversed(roots)]
        while stack:  # count the parents of every node (a DAG: expand each once)
            n, done = stack.pop()
            if done:
                order.append(n)
                continue
            uses[n] = uses.get(n, 0) + 1
            if n in seen or n in self._memo:
                continue
            seen.add(n)
            stack.append((n, True))
            kids = n.children
            if self.scalar and (n.op == "clip" or _minmax(n) or _inline_interp(n)):
                for c in kids:
                    uses[c] = uses.get(c, 0) + 1  # its text reads each operand more than once
            for c in reversed(kids):
                stack.append((c, False))
        lines = []
        for n in order:  # children before parents
            text = self._text(n)
            if n.op not in _LEAVES and uses[n] > 1:
                tname = f"{self.prefix}{self._ntemp}"
                self._ntemp += 1
                lines.append(f"{tname} = {text[0]}")
                text = (tname, _ATOM)
            self._memo[n] = text
        return lines, [self._memo[r][0] for r in roots]

    def _sub(self, n, min_level):
        text, level = self._memo[n]
        return text if level >= min_level else f"({text})"

    def _text(self, n):
        op, a = n.op, n.args
        if op == "const":
            t = lit(a[0])
            return t, (_UNARY if t.startswith("-") else _ATOM)
        if op in _LEAVES:
            return self.name(n), _ATOM
        if op in ("and", "or"):
            if self.scalar:
                word = " and " if op == "and" else " or "
                return f"({self._sub(a[0], 5)}{word}{self._sub(a[1], 5)})", _ATOM
            word = " & " if op == "and" else " | "
            return f"({self._sub(a[0], _ATOM)}{word}{self._sub(a[1], _ATOM)})", _ATOM
        if op in _BIN:
            sym, level = _BIN[op]
            left = level + 1 if level == 4 else level
            return f"{self._sub(a[0], left)} {sym} {self._sub(a[1], level + 1)}", level
        if op == "neg":
            return f"-{self._sub(a[0], _UNARY + 1)}", _UNARY
        if op == "not":
            return (f"(not {self._sub(a[0], 5)})" if self.scalar
                    else f"(~{self._sub(a[0], _ATOM)})"), _ATOM
        if self.scalar and _minmax(n):  # the builtin's choice, no call
            x, y = (self._sub(c, 5) for c in a[1:])
            return f"({y} if {y} {_MINMAX[a[0]]} {x} else {x})", _ATOM
        if op == "fn" and self.scalar and a[0] == "floor":  # a float, as np.floor (no call)
            return f"({self._sub(a[1], 7)} // 1.0)", _ATOM
        if op == "fn":
            spelled = FUNCS[a[0]][0 if self.scalar else 1]
            return f"{spelled}({', '.join(self._memo[c][0] for c in a[1:])})", _ATOM
        c, x, y = (self._memo[v][0] for v in a)
        if op == "where":
            if self.scalar:
                return f"({x} if {self._sub(a[0], 5)} else {y})", _ATOM
            return f"_np.where({c}, {x}, {y})", _ATOM
        if op == "clip":  # c: value, x: lo, y: hi
            if self.scalar:
                return f"({y} if {c} > {y} else ({x} if {c} < {x} else {c}))", _ATOM
            return f"_np.minimum(_np.maximum({c}, {x}), {y})", _ATOM
        if self.scalar and _inline_interp(n):
            return _interp_text(self._sub(a[0], 5), a[1].args[0], a[2].args[0]), _ATOM
        if self.scalar:  # interp
            self.helpers.add("_interp")
            return f"_interp({c}, {x}, {y})", _ATOM
        return f"_np.interp({c}, {x}, {y})", _ATOM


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
    out = []
    for j, value in enumerate(values):
        shape = np.broadcast_shapes(np.shape(value), np.shape(x[j]))
        out.append(np.broadcast_to(np.asarray(value, dtype=float), shape))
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
        params, arrays = {}, {}
        for leaf in leaves(self.nodes):
            if leaf.op == "param":
                params[leaf] = len(params)
            elif leaf.op == "array":
                arrays[leaf] = len(arrays)
        self.P = tuple(leaf.args[1] for leaf in params)
        self.A = (tuple(np.array(leaf.args[0]) for leaf in arrays),
                  tuple(leaf.args[0] for leaf in arrays))
        self._names = {"u": lambda n: f"u[{n.args[0]}]", "x": lambda n: f"x[{n.args[0]}]",
                       "t": lambda n: "t", "param": lambda n: f"P[{params[n]}]",
                       "array": lambda n: f"A[{arrays[n]}]"}

    def function(self, scalar):
        """The rendered function ``(t, u, x, P, A) -> [values]`` of one flavour."""
        fn = self._fn[scalar]
        if fn is None:
            r = Renderer(scalar, lambda n: self._names[n.op](n))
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
def _mul(a, b):
    c = (a[0] * b[0], a[0] * b[1], a[1] * b[0], a[1] * b[1])
    if any(v != v for v in c):  # inf * 0
        return UNBOUNDED
    return (min(c), max(c))


def _union(a, b):
    return (min(a[0], b[0]), max(a[1], b[1]))


def _bound(op, a, b):
    if op == "add":
        return (a[0] + b[0], a[1] + b[1])
    if op == "sub":
        return (a[0] - b[1], a[1] - b[0])
    if op == "mul":
        return _mul(a, b)
    if op == "div":
        if b[0] > 0.0 or b[1] < 0.0:  # the divisor keeps its sign: monotone in each argument
            return _div(a, b)
        return UNBOUNDED
    if op == "mod":
        return (0.0, b[1]) if b[0] == b[1] and b[0] > 0.0 else UNBOUNDED
    if op in ("lt", "le", "gt", "ge", "and", "or", "not"):
        return (0.0, 1.0)
    return UNBOUNDED


def _div(a, b):
    c = (a[0] / b[0], a[0] / b[1], a[1] / b[0], a[1] / b[1])
    if any(v != v for v in c):
        return UNBOUNDED
    return (min(c), max(c))


def _fn_bound(name, iv):
    if name in ("sin", "cos", "tanh"):
        return (-1.0, 1.0)
    if name in ("atan2",):
        return (-math.pi, math.pi)
    if name == "abs":
        lo, hi = iv[0]
        m = max(abs(lo), abs(hi))
        return (0.0 if lo <= 0.0 <= hi else min(abs(lo), abs(hi)), m)
    if name == "min":
        return (min(iv[0][0], iv[1][0]), min(iv[0][1], iv[1][1]))
    if name == "max":
        return (max(iv[0][0], iv[1][0]), max(iv[0][1], iv[1][1]))
    if name == "hypot":
        m = [max(abs(lo), abs(hi)) for lo, hi in iv]
        return (0.0, math.hypot(*m))
    if name == "floor" and all(map(math.isfinite, iv[0])):
        return (float(math.floor(iv[0][0])), float(math.floor(iv[0][1])))
    return UNBOUNDED


def bounds(nodes, leaf_bounds=lambda leaf: None):
    """(lo, hi) of every node, from ``leaf_bounds(leaf)`` of its inputs, states and time
    (None: unbounded; a parameter's declared bounds and a constant's value are its own)."""
    memo = {}

    def bd(n):
        got = memo.get(n)
        if got is not None:
            return got
        op, a = n.op, n.args
        if op == "const":
            iv = (a[0], a[0])
        elif op == "param":
            iv = leaf_bounds(n) or (a[2], a[3])
        elif op in _LEAVES:
            iv = leaf_bounds(n) or UNBOUNDED
        elif op in _BIN or op in ("and", "or"):
            iv = _bound(op, bd(a[0]), bd(a[1]))
        elif op == "neg":
            lo, hi = bd(a[0])
            iv = (-hi, -lo)
        elif op == "not":
            iv = (0.0, 1.0)
        elif op == "fn":
            iv = _fn_bound(a[0], [bd(c) for c in a[1:]])
        elif op == "where":
            iv = _union(bd(a[1]), bd(a[2]))
        elif op == "clip":
            v, lo, hi = bd(a[0]), bd(a[1]), bd(a[2])
            iv = (min(max(v[0], lo[0]), hi[0]), min(max(v[1], lo[1]), hi[1]))
            if lo[1] > hi[0]:  # lo may exceed hi: the scalar text may then give lo
                iv = _union(iv, lo)
        else:  # interp: unbounded (its rounding may leave the breakpoints' range)
            iv = UNBOUNDED
        if iv[0] != iv[0] or iv[1] != iv[1]:
            iv = UNBOUNDED
        memo[n] = iv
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

    def x(self, j):
        return state(j)

    def param(self, key, value, bounds=None):
        if bounds is None:
            spec = getattr(self.component, "PARAMS", {}).get(key)
            bounds = (getattr(spec, "lo", None), getattr(spec, "hi", None))
        return param(key, value, *bounds)

    const = staticmethod(const)
    array = staticmethod(array)
    fn = staticmethod(call)
    where = staticmethod(where)
    clip = staticmethod(clip)
    interp = staticmethod(interp)

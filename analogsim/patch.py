"""Patch files: YAML -> a validated ``Patch`` (components built, templates expanded, cords wired).

The format is described for users in ``docs/patch-format.md`` and formally in
``analogsim/schema/patch.schema.json``. Loading goes:

1. read the YAML through the guarded file layer (``fileio.read_yaml``): every mapping and list
   remembers the line of each key and item, so every later error can point at its line;
2. validate the structure against the JSON Schema; the first error (earliest in the file)
   becomes one line naming file, line, component and field;
3. resolve the named parameters (with ``--set`` overrides) and evaluate the ``=expr`` values
   with a small safe AST walker (never ``eval``);
4. build the built-in ``REF`` and every component (its own ``Param`` checks and ``_setup``
   refuse bad settings), expand templates into instances;
5. wire the cords, give bare destinations their default input, refuse doubly driven inputs and
   dangling cords, then ``bind_wiring`` every component (missing ICs, ...);
6. check the recorders and the run.

Every failure is a ``PatchError`` (or ``MachineError``): an ``AnalogsimError`` whose
``one_line()`` is what the command line prints. Whether the patch fits the machine is a
separate step, ``check_machine(patch)``.
"""
from __future__ import annotations

import ast
import difflib
import functools
import hashlib
import json
import math
import re
import warnings
from dataclasses import dataclass, field
from pathlib import Path

from . import defaults
from .component import REGISTRY, Component, MachineContext, component_class
from .errors import AnalogsimError, MachineError, PatchError
# the guarded YAML layer: line-recording containers, limits (analogsim/fileio.py)
from .fileio import (LineDict, LineList, cache_get, cache_put, line_at, plain,  # noqa: F401
                     read_input, read_yaml)
from .machine import (DEFAULT_MACHINE, REFERENCE_NAME, InventoryRow, MachineDescription,
                      load_machine)

#: The patch-file format this module reads (``analogsim: 1``).
FORMAT_VERSION = 1
SCHEMA_PATH = Path(__file__).resolve().parent / "schema" / "patch.schema.json"
DEFAULT_MODES = ("IC", "OPERATE", "HOLD")
RUN_METHODS = ("rk4", "adaptive")
#: Keys of a component entry that are not component parameters.
COMPONENT_META_KEYS = ("type", "note")

_NAME_RE = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")
_IDENT_RE = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_REF_RE = re.compile(r"^\s*([+-]?)\s*([A-Za-z][A-Za-z0-9_]*)(?:\.([A-Za-z_][A-Za-z0-9_]*))?\s*$")
_INPUT_N_RE = re.compile(r"^in(\d+)$")


def _path_text(path):
    out = ""
    for key in path:
        if isinstance(key, int):
            out += f"[{key}]"
        else:
            out += f".{key}" if out else str(key)
    return out


# =============================================================================================
# Expressions: "=omega**2/10"
# =============================================================================================
class ExprError(Exception):
    """An expression that cannot be evaluated (turned into a PatchError by the loader)."""


def _fn_min(*args):
    return min(args)


def _fn_max(*args):
    return max(args)


#: name -> (function, least, most arguments; None = any)
FUNCTIONS = {
    "sqrt": (math.sqrt, 1, 1), "sin": (math.sin, 1, 1), "cos": (math.cos, 1, 1),
    "tan": (math.tan, 1, 1), "atan": (math.atan, 1, 1), "atan2": (math.atan2, 2, 2),
    "exp": (math.exp, 1, 1), "log": (math.log, 1, 2), "log10": (math.log10, 1, 1),
    "abs": (abs, 1, 1), "min": (_fn_min, 2, None), "max": (_fn_max, 2, None),
    "round": (round, 1, 2),
}
CONSTANTS = {"pi": math.pi}
RESERVED_NAMES = frozenset(FUNCTIONS) | frozenset(CONSTANTS)
MAX_EXPRESSION_LENGTH = 2000


def _is_real(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _real(v):
    """A real number or ExprError (ints stay ints; huge ints that overflow a float refused)."""
    if not _is_real(v):
        raise ExprError(f"{v!r} is not a number")
    try:
        f = float(v)
    except OverflowError:
        raise ExprError("number too large") from None
    if not math.isfinite(f):
        raise ExprError("result is not a finite number")
    return v


def _pow(a, b):
    try:
        result = math.pow(a, b)
    except OverflowError:
        raise ExprError("power too large") from None
    except ValueError:
        raise ExprError(f"{a!r} ** {b!r} is not a real number") from None
    if isinstance(a, int) and isinstance(b, int) and b >= 0 and abs(result) < 2 ** 53:
        return int(a) ** int(b)
    return result


_BINOPS = {
    ast.Add: lambda a, b: a + b,
    ast.Sub: lambda a, b: a - b,
    ast.Mult: lambda a, b: a * b,
    ast.Div: lambda a, b: a / b,
    ast.Pow: _pow,
}


@functools.lru_cache(maxsize=4096)
def _parse_expression(src):
    """The syntax tree of an expression (a template repeats the same few per copy)."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # "invalid decimal literal" and the like
            return ast.parse(src, mode="eval")
    except SyntaxError as exc:
        raise ExprError(f"not an expression: {exc.msg}") from None
    except (ValueError, RecursionError, MemoryError):
        raise ExprError("not an expression") from None


def evaluate_expression(text, lookup=None):
    """Value of an arithmetic expression (leading ``=`` optional).

    ``lookup``: a mapping or a callable name -> number (raising KeyError when unknown). Allowed:
    numbers, names, + - * / **, unary -/+, parentheses, ``pi`` and the FUNCTIONS. Raises
    ExprError with a short message for anything else.
    """
    if not isinstance(text, str):
        return _real(text)
    src = text.strip()
    if src.startswith("="):
        src = src[1:].strip()
    if not src:
        raise ExprError("empty expression")
    if len(src) > MAX_EXPRESSION_LENGTH:
        raise ExprError(f"expression longer than {MAX_EXPRESSION_LENGTH} characters")
    if lookup is None:
        lookup = {}
    get = lookup.__getitem__ if not callable(lookup) else lookup
    tree = _parse_expression(src)

    def name_value(name):
        if name in CONSTANTS:
            return CONSTANTS[name]
        if name in FUNCTIONS:
            raise ExprError(f"{name} is a function: write {name}(...)")
        try:
            return get(name)
        except KeyError:
            known = sorted(_known_names(lookup))
            hint = difflib.get_close_matches(name, known, n=1)
            msg = f"unknown name {name!r}"
            if hint:
                msg += f" (did you mean {hint[0]}?)"
            elif known:
                msg += f" (parameters: {', '.join(known[:12])}{', ...' if len(known) > 12 else ''})"
            else:
                msg += " (the patch has no parameters)"
            raise ExprError(msg) from None

    def walk(node):
        if isinstance(node, ast.Expression):
            return walk(node.body)
        if isinstance(node, ast.Constant):
            if _is_real(node.value):
                return _real(node.value)
            raise ExprError(f"{node.value!r} is not a number")
        if isinstance(node, ast.Name):
            return _real(name_value(node.id))
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
            v = walk(node.operand)
            return -v if isinstance(node.op, ast.USub) else +v
        if isinstance(node, ast.BinOp):
            op = _BINOPS.get(type(node.op))
            if op is None:
                if isinstance(node.op, ast.BitXor):
                    raise ExprError("^ is not a power: write **")
                raise ExprError(f"operator {type(node.op).__name__} is not allowed "
                                f"(use + - * / **)")
            a, b = walk(node.left), walk(node.right)
            try:
                return _real(op(a, b))
            except ZeroDivisionError:
                raise ExprError("division by zero") from None
            except OverflowError:
                raise ExprError("number too large") from None
        if isinstance(node, ast.Call):
            if not isinstance(node.func, ast.Name) or node.func.id not in FUNCTIONS:
                fname = node.func.id if isinstance(node.func, ast.Name) else "this"
                raise ExprError(f"unknown function {fname!r} (functions: "
                                f"{', '.join(sorted(FUNCTIONS))})")
            if node.keywords or any(isinstance(a, ast.Starred) for a in node.args):
                raise ExprError(f"{node.func.id}() takes plain arguments")
            fn, least, most = FUNCTIONS[node.func.id]
            n = len(node.args)
            if n < least or (most is not None and n > most):
                want = str(least) if least == most else (
                    f"{least} or more" if most is None else f"{least} to {most}")
                raise ExprError(f"{node.func.id}() takes {want} arguments, got {n}")
            args = [walk(a) for a in node.args]
            if node.func.id == "round" and len(args) == 2:
                if float(args[1]) != int(args[1]) or abs(args[1]) > 300:
                    raise ExprError("round(x, n) needs a whole number n")
                args[1] = int(args[1])
            try:
                return _real(fn(*args))
            except (ValueError, OverflowError) as exc:
                raise ExprError(f"{node.func.id}{tuple(args)!r}: {exc}") from None
            except ZeroDivisionError:
                raise ExprError("division by zero") from None
        kind = type(node).__name__
        raise ExprError(f"{kind} is not allowed in an expression (numbers, parameters, "
                        f"+ - * / **, parentheses and {', '.join(sorted(FUNCTIONS))}, pi)")

    try:
        return walk(tree)
    except RecursionError:
        raise ExprError("expression nested too deeply") from None


def _known_names(lookup):
    keys = getattr(lookup, "names", None)
    if keys is not None:
        return list(keys)
    if isinstance(lookup, dict):
        return list(lookup)
    return []


def is_expression(value):
    return isinstance(value, str) and value.lstrip().startswith("=")


_FORMAT_SPEC_RE = re.compile(r"^[<>=^]?[+\- ]?#?0?\d{0,2}[,_]?(?:\.\d{1,2})?[bdeEfFgGoxX%]?$")


_BRACE = re.compile(r"[{}]")


def substitute(text, lookup):
    """Replace ``{expr}`` and ``{expr:spec}`` in a template string (``{{``/``}}`` are braces).

    ``spec`` is a short numeric format such as ``03d`` or ``.2f``. A whole-number value is
    written without a decimal point.
    """
    if "{" not in text and "}" not in text:
        return text
    out = []
    i, n = 0, len(text)
    while i < n:
        k = _BRACE.search(text, i)
        if k is None:
            out.append(text[i:])
            break
        if k.start() > i:
            out.append(text[i:k.start()])
            i = k.start()
        ch = text[i]
        if ch == "{":
            if text.startswith("{{", i):
                out.append("{")
                i += 2
                continue
            j = text.find("}", i + 1)
            if j < 0:
                raise ExprError(f"unclosed '{{' in {text!r}")
            body = text[i + 1:j]
            if "{" in body:
                raise ExprError(f"nested '{{' in {text!r}")
            expr, _, spec = body.partition(":")
            value = evaluate_expression(expr, lookup)
            out.append(_format_value(value, spec.strip(), text))
            i = j + 1
        elif ch == "}":
            if text.startswith("}}", i):
                out.append("}")
                i += 2
                continue
            raise ExprError(f"unmatched '}}' in {text!r}")
    return "".join(out)


def _format_value(value, spec, text):
    if not _FORMAT_SPEC_RE.match(spec):
        raise ExprError(f"format {spec!r} in {text!r} is not allowed (e.g. {{n:03d}}, {{x:.2f}})")
    if isinstance(value, float) and value.is_integer() and abs(value) < 2 ** 53:
        value = int(value)
    if spec.endswith(("d", "b", "o", "x", "X")) and not isinstance(value, int):
        raise ExprError(f"format {spec!r} needs a whole number, got {value!r} in {text!r}")
    try:
        return format(value, spec)
    except (ValueError, OverflowError) as exc:
        raise ExprError(f"cannot format {value!r} as {spec!r}: {exc}") from None


# =============================================================================================
# JSON Schema
# =============================================================================================
@functools.lru_cache(maxsize=1)
def patch_schema():
    """The JSON Schema (draft 2020-12) of the patch format, as a dict."""
    return json.loads(SCHEMA_PATH.read_text(encoding="utf-8"))


@functools.lru_cache(maxsize=1)
def _schema_validator():
    import jsonschema

    return jsonschema.Draft202012Validator(patch_schema())


_TYPE_WORDS = {"number": "a number", "integer": "a whole number", "string": "text",
               "object": "a mapping", "array": "a list", "boolean": "true or false",
               "null": "nothing"}


def _short(value, limit=60):
    text = repr(plain(value))
    return text if len(text) <= limit else text[:limit - 3] + "..."


def _describe_schema_error(err):
    """(message, path) for one jsonschema error; path locates the line and the field."""
    path = list(err.absolute_path)
    schema = err.schema if isinstance(err.schema, dict) else {}
    in_names = "propertyNames" in err.absolute_schema_path
    if in_names:
        key = err.instance
        msg = schema.get("x-message") or err.message
        return f"{key!r}: {msg}", path + [key]
    message = schema.get("x-message")
    validator = err.validator
    if validator in ("anyOf", "oneOf") and err.context and not message:
        depth = len(err.absolute_path)
        useful = [e for e in err.context
                  if not (e.validator == "type" and len(e.absolute_path) == depth)
                  and not (e.validator == "const" and len(e.absolute_path) == depth)]
        if useful:
            best = max(useful, key=lambda e: len(e.absolute_path))
            return _describe_schema_error(best)
        types = [s.get("type") for s in err.validator_value if isinstance(s, dict)]
        words = " or ".join(_TYPE_WORDS.get(t, str(t)) for t in types if t)
        return f"expected {words or 'something else'}, got {_short(err.instance)}", path
    if message:
        return f"{message}, got {_short(err.instance)}", path
    if validator == "required":
        missing = [k for k in err.validator_value if k not in err.instance]
        key = missing[0] if missing else "?"
        if len(path) == 2 and path[0] == "components" or (
                len(path) == 4 and path[0] == "templates" and path[2] == "components"):
            return f"a component needs {key!r} (its kind: summer, integrator, pot, ...)", \
                path + [key]
        return f"missing key {key!r}", path + [key]
    if validator == "additionalProperties":
        props = schema.get("properties", {})
        extras = [k for k in err.instance if k not in props]
        key = extras[0] if extras else "?"
        known = sorted(props)
        hint = difflib.get_close_matches(str(key), known, n=1)
        msg = f"unknown key {key!r}"
        msg += f" (did you mean {hint[0]}?)" if hint else f" (known: {', '.join(known)})"
        return msg, path + [key]
    if validator == "type":
        want = err.validator_value
        want = want if isinstance(want, list) else [want]
        words = " or ".join(_TYPE_WORDS.get(t, t) for t in want)
        return f"expected {words}, got {_short(err.instance)}", path
    if validator == "enum":
        choices = ", ".join(str(c) for c in err.validator_value)
        return f"{_short(err.instance)} is not one of {choices}", path
    if validator == "const":
        return f"expected {err.validator_value!r}, got {_short(err.instance)}", path
    if validator in ("minimum", "exclusiveMinimum", "maximum", "exclusiveMaximum"):
        words = {"minimum": "at least", "exclusiveMinimum": "greater than",
                 "maximum": "at most", "exclusiveMaximum": "less than"}[validator]
        return f"must be {words} {err.validator_value}, got {_short(err.instance)}", path
    if validator == "minItems":
        return f"needs at least {err.validator_value} item(s)", path
    if validator == "maxItems":
        return f"has {len(err.instance)} items, at most {err.validator_value} allowed", path
    if validator == "minLength":
        return "must not be empty", path
    if validator == "uniqueItems":
        return "names a parameter twice", path
    if validator == "pattern":
        return f"{_short(err.instance)} does not have the right form", path
    return " ".join(str(err.message).split()), path


def _error_where(path):
    """(component, field) for a document path."""
    if len(path) >= 2 and path[0] == "components":
        rest = path[2:]
        return str(path[1]), (_path_text(rest) or None)
    if len(path) >= 4 and path[0] == "templates" and path[2] == "components":
        rest = path[4:]
        return str(path[3]), (_path_text(rest) or None)
    return None, (_path_text(path) or None)


@functools.lru_cache(maxsize=1)
def _schema_digest():
    return hashlib.sha256(SCHEMA_PATH.read_bytes()).digest()


def _valid_key(doc):
    """The name of the marker saying this document was found valid against this schema: a hash
    of the schema file and of ``repr(doc)`` (exact: str keys, and each scalar's repr names its
    value and type, so two documents of one repr validate alike)."""
    return hashlib.sha256(_schema_digest() + repr(doc).encode("utf-8", "surrogatepass")).hexdigest()


def validate_document(doc, file=None):
    """Check a parsed document against the schema; raise PatchError for the earliest error.
    A document found valid before (the same text of a study's case, a warm second run) is
    known by its marker (``_valid_key``) and not checked again."""
    key = _valid_key(doc)
    if cache_get("valid", key) is not None:
        return
    errors = list(_schema_validator().iter_errors(doc))
    if not errors:
        cache_put("valid", key, b"", defaults.MAX_VALID_MARKERS)
        return
    described = []
    for err in errors:
        msg, path = _describe_schema_error(err)
        line = line_at(doc, path)
        described.append((line if line is not None else 0, len(path), msg, path))
    described.sort(key=lambda d: (d[0], -d[1]))
    line, _, msg, path = described[0]
    component, fld = _error_where(path)
    if len(path) >= 2 and path[0] == "templates":
        msg = f"{msg} (in template {path[1]})"
    raise PatchError(msg, file=file, line=line or None, component=component, field=fld)


# =============================================================================================
# The patch
# =============================================================================================
@dataclass
class Wire:
    """One patch cord: an output to an input."""

    src: str
    src_port: str
    dst: str
    dst_port: str
    line: int | None = None
    text: str = ""  # the wire as written (after template substitution)

    @property
    def source(self):
        return f"{self.src}.{self.src_port}"

    @property
    def destination(self):
        return f"{self.dst}.{self.dst_port}"


@dataclass
class RunSpec:
    """The ``run:`` section."""

    duration: float  # machine seconds of OPERATE
    modes: list = field(default_factory=lambda: list(DEFAULT_MODES))
    method: str = "rk4"  # "rk4" | "adaptive"
    step: float | None = None  # None: automatic
    record_interval: float = defaults.RECORD_INTERVAL  # machine seconds between samples
    repop_cycles: int = 1
    repop_vary: dict = field(default_factory=dict)  # "P01.setting" -> [value per cycle]
    hold_on: str | None = None  # comparator whose state +100 puts the machine in HOLD
    rtol: float | None = None
    atol: float | None = None


@dataclass
class Patch:
    """A loaded, validated patch."""

    file: str
    title: str
    machine: MachineDescription
    time_scale: float  # the machine's time-scale switch
    beta: float  # machine seconds per problem second
    problem_time_unit: str  # name of the problem time unit
    parameters: dict  # name -> value, after --set overrides
    components: dict  # name -> Component, insertion ordered, REF first
    wires: list  # [Wire]
    recorders: dict  # {"stripchart": [...], "xy": [...], "printout": [...]}, normalised
    run: RunSpec
    lines: dict  # component name -> YAML line (REF has none)
    context: MachineContext | None = None
    notes: dict = field(default_factory=dict)  # component name -> its note:
    origins: dict = field(default_factory=dict)  # component name -> "template node, n=3"
    warnings: list = field(default_factory=list)  # not errors (naming off the numbering)

    @property
    def time_unit(self) -> str:
        return self.problem_time_unit

    def signal_names(self) -> list[str]:
        """Every output of every component, "COMP.port", in component order."""
        return [f"{name}.{port}" for name, comp in self.components.items()
                for port in comp.outputs]

    def resolve_signal(self, ref) -> tuple[str, str]:
        """``"I01"`` -> ("I01", "out"); ``"+REF"`` -> ("REF", "pos"); PatchError if unknown."""
        return _resolve_signal(self.components, ref)

    @property
    def drivers(self) -> dict:
        """(dst, dst_port) -> (src, src_port) for every cord."""
        return {(w.dst, w.dst_port): (w.src, w.src_port) for w in self.wires}

    def connected_inputs(self, name) -> frozenset:
        return frozenset(w.dst_port for w in self.wires if w.dst == name)

    def inventory(self) -> list[InventoryRow]:
        return self.machine.inventory(self)

    # notebooks: the block diagram and the inventory inline (analogsim/notebook.py)
    def _repr_svg_(self):
        from .notebook import patch_svg
        return patch_svg(self)

    def _repr_html_(self):
        from .notebook import patch_html
        return patch_html(self)


def _resolve_signal(components, ref):
    m = _REF_RE.match(ref) if isinstance(ref, str) else None
    if not m:
        raise PatchError(f"{ref!r} is not a signal (COMPONENT or COMPONENT.port)")
    sign, name, port = m.groups()
    if sign:
        if name != REFERENCE_NAME or port:
            raise PatchError(f"{ref!r}: a sign belongs only to +REF and -REF")
        return REFERENCE_NAME, "pos" if sign == "+" else "neg"
    comp = components.get(name)
    if comp is None:
        raise PatchError(f"no component {name}", component=name)
    if port is None:
        port = comp.default_output
    if port not in comp.outputs:
        if port in comp.inputs:
            raise PatchError(f"{name}.{port} is an input; record an output "
                             f"({', '.join(comp.outputs) or 'none'})", component=name)
        raise PatchError(f"{name} has no output {port!r} (outputs: "
                         f"{', '.join(comp.outputs) or 'none'})", component=name)
    return name, port


def lookup_type(type_name):
    """The Component class of a type name, or None."""
    try:
        return component_class(type_name)
    except ImportError:
        # a component family not yet installed: use what registered before the failure
        return REGISTRY.get(type_name)


def known_types() -> list[str]:
    lookup_type("reference")
    return sorted(REGISTRY)


# =============================================================================================
# Loading
# =============================================================================================
def load_patch(path, overrides: dict | None = None, *, machine=None, time_scale=None) -> Patch:
    """Read and validate a patch file.

    ``overrides``: parameter name -> number or expression text (``--set omega=2``).
    ``machine``: a description name, path or MachineDescription replacing the file's
    ``machine:`` (``--machine``). ``time_scale``: replaces the file's ``time_scale:``.
    """
    p = Path(path)
    data = read_input(p, PatchError, "patch file")
    return load_patch_text(data, file=str(path), overrides=overrides, machine=machine,
                           time_scale=time_scale, base_dir=p.parent)


def load_patch_text(text, file="<patch>", overrides: dict | None = None, *, machine=None,
                    time_scale=None, base_dir=None) -> Patch:
    """Load a patch from YAML text (str or bytes); ``file`` names it in error messages."""
    return _PatchLoader(file, overrides, machine, time_scale, base_dir).load(text)


def check_machine(patch: Patch) -> list[InventoryRow]:
    """The inventory of ``patch`` on its machine, or MachineError when it does not fit.

    The message names each resource exceeded and, when a built-in description fits, says so:
    ``does not fit: uses 41 integrators, the pace-231r has 40; use --machine pace-231r-large``.
    """
    return patch.machine.check_fits(patch)


class _ParamScope:
    """Name lookup for expressions: template parameters over the patch parameters."""

    def __init__(self, params, local=None):
        self.params = params
        self.local = local or {}

    def __call__(self, name):
        if name in self.local:
            return self.local[name]
        return self.params[name]

    @property
    def names(self):
        return list(self.local) + [n for n in self.params if n not in self.local]


class _PatchLoader:
    def __init__(self, file, overrides, machine, time_scale, base_dir):
        self.file = str(file) if file is not None else None
        self.overrides = overrides
        self.machine_arg = machine
        self.time_scale_arg = time_scale
        self.base_dir = base_dir
        self.components: dict[str, Component] = {}
        self.lines: dict[str, int] = {}
        self.field_lines: dict[str, dict] = {}
        self.raw_params: dict[str, dict] = {}
        self.notes: dict[str, str] = {}
        self.origins: dict[str, str] = {}
        self.doc = None

    # -- helpers ------------------------------------------------------------------------------
    def fail(self, message, *, line=None, component=None, field=None, path=None):
        if path is not None and line is None:
            line = line_at(self.doc, path)
        if component is not None and component in self.origins:
            message = f"{message} (from {self.origins[component]})"
        raise PatchError(message, file=self.file, line=line, component=component, field=field)

    def value(self, raw, scope, *, path, component=None, fld=None, base=None, base_path=None):
        """Evaluate ``=expr`` strings anywhere inside ``raw`` (lists, mappings).

        ``path`` locates ``raw`` in the document; for generated (template) entries ``base`` and
        ``base_path`` locate it in the substituted entry instead, for the line number.
        """
        try:
            return self._eval_tree(raw, scope, [])
        except _TreeError as exc:
            sub = exc.subpath
            if base is not None:
                line = line_at(base, list(base_path or []) + sub)
            else:
                line = line_at(self.doc, list(path) + sub)
            if component is not None:
                fld_text = _path_text(([fld] if fld else []) + sub) or None
            else:
                fld_text = _path_text(list(path) + sub)
            self.fail(str(exc), line=line, component=component, field=fld_text)

    def _eval_tree(self, raw, scope, sub):
        if is_expression(raw):
            try:
                return evaluate_expression(raw, scope)
            except ExprError as exc:
                raise _TreeError(f"{exc} in {raw.strip()!r}", sub) from None
        if isinstance(raw, dict):
            return {k: self._eval_tree(v, scope, sub + [k]) for k, v in raw.items()}
        if isinstance(raw, list):
            return [self._eval_tree(v, scope, sub + [i]) for i, v in enumerate(raw)]
        return raw

    def number(self, raw, scope, *, path, positive=False, nonzero=False, minimum=None,
               maximum=None, integer=False, what=None):
        v = self.value(raw, scope, path=path)
        fld = _path_text(path)
        if not _is_real(v):
            self.fail(f"expected a number, got {_short(v)}", path=path, field=fld)
        try:
            finite = math.isfinite(v)
        except OverflowError:
            finite = False
        if not finite:
            self.fail(f"expected a finite number, got {_short(v)}", path=path, field=fld)
        if integer:
            if not float(v).is_integer():
                self.fail(f"expected a whole number, got {v!r}", path=path, field=fld)
            v = int(v)
        if positive and v <= 0:
            self.fail(f"{what or 'value'} must be greater than 0, got {v!r}", path=path,
                      field=fld)
        if nonzero and v == 0:
            self.fail(f"{what or 'value'} must not be 0", path=path, field=fld)
        if minimum is not None and v < minimum:
            self.fail(f"{what or 'value'} must be at least {minimum:g}, got {v!r}", path=path,
                      field=fld)
        if maximum is not None and v > maximum:
            self.fail(f"{what or 'value'} must be at most {maximum:g}, got {v!r}", path=path,
                      field=fld)
        return v

    # -- the steps ----------------------------------------------------------------------------
    def load(self, text) -> Patch:
        doc = read_yaml(text, file=self.file)
        if doc is None:
            raise PatchError("empty patch file (it needs at least 'analogsim: 1' and a run:)",
                             file=self.file, line=1)
        if not isinstance(doc, dict):
            kind = "a list" if isinstance(doc, list) else _short(doc)
            raise PatchError(f"a patch file is a mapping of keys (analogsim, title, "
                             f"components, wires, run, ...), not {kind}",
                             file=self.file, line=getattr(doc, "line", None) or 1)
        self.doc = doc
        validate_document(doc, file=self.file)
        self.machine = self.load_machine_description()
        self.params = self.resolve_parameters()
        scope = _ParamScope(self.params)
        self.time_scale = self.resolve_time_scale(scope)
        self.ctx = self.machine.context(self.time_scale)
        beta, unit = self.resolve_problem_time(scope)

        self.build_reference()
        for name, entry in (doc.get("components") or {}).items():
            self.build_component(name, entry, scope, path=["components", name])
        instance_wires = self.expand_instances(scope)
        wire_items = []
        top = doc.get("wires") or []
        for i, item in enumerate(top):
            wire_items.append((item, line_at(doc, ["wires", i]), ["wires", i], ""))
        wire_items += instance_wires
        wires = self.wire(wire_items)
        self.bind(wires)
        run = self.resolve_run(scope)
        recorders = self.resolve_recorders(scope, run)
        title = doc.get("title")
        if title is None:
            title = Path(self.file).stem if self.file and not self.file.startswith("<") else ""
        patch = Patch(
            file=self.file, title=title, machine=self.machine, time_scale=self.time_scale,
            beta=beta, problem_time_unit=unit, parameters=dict(self.params),
            components=self.components, wires=wires, recorders=recorders, run=run,
            lines=dict(self.lines), context=self.ctx, notes=dict(self.notes),
            origins=dict(self.origins))
        patch.warnings = self.machine.naming_warnings(self.components)
        return patch

    def load_machine_description(self):
        arg = self.machine_arg
        if isinstance(arg, MachineDescription):
            return arg
        from_file = arg is None
        name = self.doc.get("machine", DEFAULT_MACHINE) if from_file else arg
        try:
            return load_machine(name, base_dir=self.base_dir)
        except MachineError as err:
            if err.file is None:  # not found: point at the patch (or the --machine option)
                line = line_at(self.doc, ["machine"]) if from_file and "machine" in self.doc \
                    else None
                raise MachineError(err.message, file=self.file, line=line,
                                   field="machine") from None
            raise

    def resolve_parameters(self):
        raw = dict(self.doc.get("parameters") or {})
        for name in raw:
            if name in RESERVED_NAMES:
                self.fail(f"{name!r} is the name of a function or constant; choose another",
                          path=["parameters", name], field=f"parameters.{name}")
        overridden = set()
        for name, value in (self.overrides or {}).items():
            if name not in raw:
                known = sorted(raw)
                hint = difflib.get_close_matches(str(name), known, n=1)
                msg = f"--set {name}: the patch has no parameter {name!r}"
                msg += f" (did you mean {hint[0]}?)" if hint else (
                    f" (parameters: {', '.join(known)})" if known else " (it has no parameters)")
                self.fail(msg, line=line_at(self.doc, ["parameters"]) if raw else None,
                          field=f"parameters.{name}")
            if isinstance(value, str):
                text = value.strip()
                value = text if text.startswith("=") else "=" + text
            elif not _is_real(value):
                self.fail(f"--set {name}: expected a number or an expression, got "
                          f"{_short(value)}", field=f"parameters.{name}")
            raw[name] = value
            overridden.add(name)
        values: dict = {}
        active: list = []

        def resolve(name):
            if name in values:
                return values[name]
            if name not in raw:
                raise KeyError(name)
            if name in active:
                cycle = " -> ".join(active[active.index(name):] + [name])
                raise ExprError(f"parameters refer to each other in a circle: {cycle}")
            active.append(name)
            try:
                v = raw[name]
                v = evaluate_expression(v, lookup) if is_expression(v) else _real(v)
            except ExprError as exc:
                text = raw[name]
                msg = f"{exc} in {text.strip()!r}" if isinstance(text, str) else str(exc)
                if name in overridden:
                    msg = f"--set {name}: {msg}"
                self.fail(msg, path=None if name in overridden else ["parameters", name],
                          field=f"parameters.{name}")
            finally:
                active.pop()
            values[name] = v
            return v

        lookup = _ParamScope(_LazyParams(raw, resolve))
        for name in raw:
            resolve(name)
        return {name: values[name] for name in raw}

    def resolve_time_scale(self, scope):
        if self.time_scale_arg is not None:
            value = self.time_scale_arg
            path = None
        else:
            value = self.doc.get("time_scale", self.machine.time_scales[0])
            path = ["time_scale"]
        if path is not None:
            value = self.number(value, scope, path=path, positive=True, what="time scale")
        if not self.machine.has_time_scale(value):
            allowed = " or ".join(f"{s:g}" for s in self.machine.time_scales)
            self.fail(f"time scale {value!r} is not one the {self.machine.name} has ({allowed})",
                      path=path, field="time_scale")
        return float(value)

    def resolve_problem_time(self, scope):
        pt = self.doc.get("problem_time") or {}
        beta = 1.0
        if "beta" in pt:
            beta = float(self.number(pt["beta"], scope, path=["problem_time", "beta"],
                                     positive=True, what="beta"))
        unit = pt.get("unit", "s")
        return beta, unit

    def build_reference(self):
        cls = lookup_type("reference")
        if cls is None:
            raise PatchError("the component type 'reference' (the built-in REF) is not "
                             "installed", file=self.file)
        self.components[REFERENCE_NAME] = self._construct(cls, REFERENCE_NAME, {}, None, {})

    def build_component(self, name, entry, scope, *, path, generated=False, origin="",
                        line=None, field_lines=None):
        """Build one component from its entry (for templates: the substituted entry)."""
        if line is None:
            line = line_at(self.doc, path)
        if field_lines is None:
            field_lines = dict(getattr(entry, "key_lines", {}) or {})
        if origin:
            self.origins[name] = origin
        if name == REFERENCE_NAME:
            self.fail("REF is the built-in reference supply (+REF, -REF); give this component "
                      "another name", line=line, component=name)
        if not _NAME_RE.match(name):
            self.fail(f"{name!r} is not a component name (a letter followed by letters, digits "
                      f"or _)", line=line, component=name)
        if name in self.components:
            other = self.lines.get(name)
            self.fail(f"component {name} is defined twice" + (f" (also at line {other})"
                                                               if other else ""),
                      line=line, component=name)
        type_name = entry.get("type")
        cls = lookup_type(type_name) if isinstance(type_name, str) else None
        if cls is None:
            known = known_types()
            hint = difflib.get_close_matches(str(type_name), known, n=1)
            msg = f"unknown component type {type_name!r} ("
            if hint:
                msg += f"did you mean {hint[0]}? "
            msg += f"known: {', '.join(known)})"
            self.fail(msg, line=field_lines.get("type", line), component=name, field="type")
        params = {}
        for key, raw in entry.items():
            if key in COMPONENT_META_KEYS:
                continue
            if generated:
                params[key] = self.value(raw, scope, path=path + [key], component=name,
                                         fld=key, base=entry, base_path=[key])
            else:
                params[key] = self.value(raw, scope, path=path + [key], component=name,
                                         fld=key)
        note = entry.get("note")
        if isinstance(note, str):
            self.notes[name] = note
        self.lines[name] = line
        self.field_lines[name] = field_lines
        self.raw_params[name] = params
        self.components[name] = self._construct(cls, name, params, line, field_lines)

    def _construct(self, cls, name, params, line, field_lines):
        try:
            return cls(name, plain(params), self.ctx, file=self.file)
        except AnalogsimError as err:
            fld = err.field
            ln = line
            if fld:
                ln = field_lines.get(str(fld).split(".")[0], line)
            self.fail(err.message, line=ln, component=name, field=fld)
        except Exception as exc:  # noqa: BLE001 - a component refusing a value it did not expect
            self.fail(f"cannot set up this {getattr(cls, 'type_name', 'component')}: "
                      f"{type(exc).__name__}: {exc}", line=line, component=name)

    # -- templates ----------------------------------------------------------------------------
    def expand_instances(self, scope):
        """Build every instance's components; return its wires as (item, line, path, origin)."""
        templates = self.doc.get("templates") or {}
        instances = self.doc.get("instances") or []
        wires = []
        planned = len(self.components)
        for k, inst in enumerate(instances):
            ipath = ["instances", k]
            tname = inst.get("template")
            if tname not in templates:
                known = ", ".join(sorted(templates)) or "none"
                self.fail(f"no template {tname!r} (templates: {known})",
                          path=ipath + ["template"], field=_path_text(ipath + ["template"]))
            template = templates[tname]
            declared = template.get("parameters") or []
            if isinstance(declared, dict):
                defaults_ = dict(declared)
            else:
                defaults_ = {p: None for p in declared}
            for pname in inst:
                if pname == "template":
                    continue
                if pname not in defaults_:
                    known = ", ".join(defaults_) or "none"
                    self.fail(f"template {tname} has no parameter {pname!r} (parameters: "
                              f"{known})", path=ipath + [pname],
                              field=_path_text(ipath + [pname]))
            columns = {}
            length = None
            for pname, default in defaults_.items():
                if pname in RESERVED_NAMES:
                    self.fail(f"template parameter {pname!r} is the name of a function or "
                              f"constant", path=["templates", tname, "parameters"],
                              field=f"templates.{tname}.parameters")
                if pname in inst:
                    raw, ppath = inst[pname], ipath + [pname]
                elif default is not None:
                    raw, ppath = default, ["templates", tname, "parameters", pname]
                else:
                    self.fail(f"instance of {tname} needs a value for {pname!r}",
                              path=ipath, field=_path_text(ipath + [pname]))
                if isinstance(raw, list):
                    vals = [self.number(v, scope, path=ppath + [i]) for i, v in enumerate(raw)]
                    if length is not None and len(vals) != length:
                        self.fail(f"the lists of an instance go together and must be as long "
                                  f"as each other ({pname!r} has {len(vals)}, another "
                                  f"{length})", path=ppath, field=_path_text(ppath))
                    length = len(vals)
                    columns[pname] = vals
                else:
                    columns[pname] = self.number(raw, scope, path=ppath)
            count = length if length is not None else 1
            planned += count * max(1, len(template.get("components") or {}))
            if planned > defaults.MAX_COMPONENTS:
                self.fail(f"the instances make more than {defaults.MAX_COMPONENTS:,} components "
                          f"(the largest machine described holds a few thousand); refused "
                          f"before they are built", path=ipath, field=_path_text(ipath))
            for j in range(count):
                local = {p: (v[j] if isinstance(v, list) else v) for p, v in columns.items()}
                desc = ", ".join(f"{p}={_num_text(v)}" for p, v in local.items())
                origin = f"template {tname}" + (f" with {desc}" if desc else "") + \
                    f", instance at line {line_at(self.doc, ipath)}"
                wires += self.instantiate(tname, template, _ParamScope(self.params, local),
                                          origin)
        return wires

    def instantiate(self, tname, template, scope, origin):
        tpath = ["templates", tname]
        out = []
        comps = template.get("components") or {}
        for raw_name, entry in comps.items():
            cpath = tpath + ["components", raw_name]
            line = line_at(self.doc, cpath)
            try:
                name = substitute(raw_name, scope)
            except ExprError as exc:
                self.fail(f"{exc} (in template {tname}, {origin})", line=line,
                          component=raw_name)
            sub_entry, field_lines = self._substitute_entry(entry, scope, cpath, name, origin)
            self.build_component(name, sub_entry, scope, path=cpath, generated=True,
                                 origin=origin, line=line, field_lines=field_lines)
        for i, item in enumerate(template.get("wires") or []):
            wpath = tpath + ["wires", i]
            try:
                item = self._subst_tree(item, scope, [])
            except _TreeError as exc:
                self.fail(f"{exc} ({origin})", path=wpath, field=_path_text(wpath))
            out.append((item, line_at(self.doc, wpath), wpath, origin))
        return out

    def _substitute_entry(self, entry, scope, cpath, name, origin):
        try:
            sub = self._subst_tree(entry, scope, [])
        except _TreeError as exc:
            self.origins[name] = origin
            self.fail(str(exc), line=line_at(entry, exc.subpath) or line_at(self.doc, cpath),
                      component=name, field=_path_text(exc.subpath) or None)
        field_lines = {}
        for key, line in (getattr(entry, "key_lines", {}) or {}).items():
            try:
                field_lines[substitute(key, scope)] = line
            except ExprError:
                pass
        return sub, field_lines

    def _subst_tree(self, raw, scope, sub):
        if isinstance(raw, str):
            try:
                return substitute(raw, scope)
            except ExprError as exc:
                raise _TreeError(str(exc), sub) from None
        if isinstance(raw, dict):
            out = LineDict()
            out.line = getattr(raw, "line", None)
            for k, v in raw.items():
                key = self._subst_tree(k, scope, sub + [k]) if isinstance(k, str) else k
                out[key] = self._subst_tree(v, scope, sub + [k])
                out.key_lines[key] = getattr(raw, "key_lines", {}).get(k)
            return out
        if isinstance(raw, list):
            out = LineList()
            out.line = getattr(raw, "line", None)
            for i, v in enumerate(raw):
                out.append(self._subst_tree(v, scope, sub + [i]))
                out.item_lines[i] = getattr(raw, "item_lines", {}).get(i)
            return out
        return raw

    # -- wiring -------------------------------------------------------------------------------
    def wire(self, items):
        """Resolve cords; bare destinations get the default or first free inN input."""
        parsed = []  # (src, src_port, dst, port-or-None, line, text, origin, path)
        for item, line, path, origin in items:
            src_text, dst_texts, text = self._split_wire(item, line, path, origin)
            src, src_port = self._wire_source(src_text, text, line, path, origin)
            for dst_text in dst_texts:
                dst, port = self._wire_destination(dst_text, text, line, path, origin)
                parsed.append((src, src_port, dst, port, line, text, origin, path))
        taken = {}  # (dst, port) -> index into parsed
        for k, (src, sp, dst, port, line, text, origin, path) in enumerate(parsed):
            if port is None:
                continue
            if (dst, port) in taken:
                self._doubly_driven(dst, port, parsed[taken[(dst, port)]], parsed[k])
            taken[(dst, port)] = k
        wires = []
        for k, (src, sp, dst, port, line, text, origin, path) in enumerate(parsed):
            if port is None:
                port = self._free_input(dst, taken, parsed, k)
                taken[(dst, port)] = k
            wires.append(Wire(src, sp, dst, port, line, text))
        return wires

    def _wire_fail(self, message, line, path, origin, component=None):
        if origin:
            message = f"{message} ({origin})"
        raise PatchError(message, file=self.file, line=line, component=component,
                         field=_path_text(path))

    def _split_wire(self, item, line, path, origin):
        if isinstance(item, dict):
            src = item.get("from")
            dsts = item.get("to")
            dsts = [dsts] if isinstance(dsts, str) else list(dsts or [])
            text = f"{src} -> {', '.join(map(str, dsts))}"
            if not isinstance(src, str) or not dsts or not all(isinstance(d, str) for d in dsts):
                self._wire_fail(f"wire {text!r}: needs from: SRC and to: DST", line, path,
                                origin)
            for d in dsts:
                if not d.strip():
                    self._wire_fail(f"wire {text!r}: an empty destination", line, path, origin)
            return src, [d for d in dsts], text
        if not isinstance(item, str):
            self._wire_fail(f"a wire is 'SRC -> DST', got {_short(item)}", line, path, origin)
        text = " ".join(item.split())
        parts = item.split("->")
        if len(parts) != 2:
            self._wire_fail(f"wire {text!r}: write one '->' between the source and the "
                            f"destinations (SRC -> DST1, DST2)", line, path, origin)
        dsts = parts[1].split(",")
        if not parts[0].strip() or not all(d.strip() for d in dsts):
            self._wire_fail(f"wire {text!r}: an empty source or destination", line, path,
                            origin)
        return parts[0], dsts, text

    def _parse_ref(self, ref, text, line, path, origin):
        m = _REF_RE.match(ref)
        if not m:
            self._wire_fail(f"wire {text!r}: {ref.strip()!r} is not COMPONENT or "
                            f"COMPONENT.port", line, path, origin)
        sign, name, port = m.groups()
        if sign:
            if name != REFERENCE_NAME or port:
                self._wire_fail(f"wire {text!r}: a sign belongs only to +REF and -REF", line,
                                path, origin)
            return REFERENCE_NAME, "pos" if sign == "+" else "neg", True
        return name, port, False

    def _wire_source(self, ref, text, line, path, origin):
        name, port, _ = self._parse_ref(ref, text, line, path, origin)
        comp = self.components.get(name)
        if comp is None:
            self._wire_fail(f"wire {text!r} starts at {name}, which is not in the patch "
                            f"(a dangling cord){self._did_you_mean(name)}", line, path, origin,
                            component=name)
        if port is None:
            port = comp.default_output
        if port not in comp.outputs:
            if port in comp.inputs:
                msg = f"wire {text!r}: {name}.{port} is an input; a cord starts at an output"
            else:
                msg = f"wire {text!r}: {name} has no output {port!r}"
            outs = ", ".join(comp.outputs) or "none"
            self._wire_fail(f"{msg} (outputs of {_a(comp.type_name)}: {outs})", line, path,
                            origin, component=name)
        return name, port

    def _wire_destination(self, ref, text, line, path, origin):
        name, port, signed = self._parse_ref(ref, text, line, path, origin)
        if signed:
            self._wire_fail(f"wire {text!r} ends at {ref.strip()}: the reference has no inputs",
                            line, path, origin, component=REFERENCE_NAME)
        comp = self.components.get(name)
        if comp is None:
            self._wire_fail(f"wire {text!r} goes to {name}, which is not in the patch (a "
                            f"dangling cord){self._did_you_mean(name)}", line, path, origin,
                            component=name)
        if not comp.inputs:
            self._wire_fail(f"wire {text!r}: {name} ({_a(comp.type_name)}) has no inputs", line,
                            path, origin, component=name)
        if port is not None and port not in comp.inputs:
            if port in comp.outputs:
                msg = f"wire {text!r}: {name}.{port} is an output; a cord ends at an input"
            else:
                msg = f"wire {text!r}: {name} has no input {port!r}"
            self._wire_fail(f"{msg} (inputs of {_a(comp.type_name)}: {', '.join(comp.inputs)})",
                            line, path, origin, component=name)
        return name, port

    def _did_you_mean(self, name):
        hint = difflib.get_close_matches(name, list(self.components), n=1)
        return f"; did you mean {hint[0]}?" if hint else ""

    def _free_input(self, dst, taken, parsed, k):
        comp = self.components[dst]
        default = getattr(comp, "default_input", None)
        numbered = [p for p in comp.inputs if _INPUT_N_RE.match(p)]
        if default in comp.inputs and not _INPUT_N_RE.match(default):
            if (dst, default) in taken:
                self._doubly_driven(dst, default, parsed[taken[(dst, default)]], parsed[k])
            return default
        if default in comp.inputs:
            numbered = numbered[numbered.index(default):] if default in numbered else numbered
        for port in numbered:
            if (dst, port) not in taken:
                return port
        src, sp, _, _, line, text, origin, path = parsed[k]
        if numbered:
            self._wire_fail(f"wire {text!r}: every input of {dst} is already in use "
                            f"({numbered[0]}..{numbered[-1]})", line, path, origin,
                            component=dst)
        self._wire_fail(f"wire {text!r}: {dst} ({_a(comp.type_name)}) has no default input; "
                        f"name the port ({', '.join(comp.inputs)})", line, path, origin,
                        component=dst)

    def _doubly_driven(self, dst, port, first, second):
        if (first[4] or 0) > (second[4] or 0):  # blame the cord later in the file
            first, second = second, first
        a_text, a_line = first[5], first[4]
        b_text, b_line, origin, path = second[5], second[4], second[6], second[7]
        where_a = f" (line {a_line})" if a_line else ""
        self._wire_fail(f"input {dst}.{port} is doubly driven: by {a_text!r}{where_a} and by "
                        f"{b_text!r}; an input takes one cord", b_line, path, origin,
                        component=dst)

    def bind(self, wires):
        connected = {name: set() for name in self.components}
        for w in wires:
            connected[w.dst].add(w.dst_port)
        for name, comp in self.components.items():
            try:
                comp.bind_wiring(frozenset(connected[name]))
            except AnalogsimError as err:
                fl = self.field_lines.get(name, {})
                line = fl.get(str(err.field), self.lines.get(name)) if err.field else \
                    self.lines.get(name)
                self.fail(err.message, line=line, component=name, field=err.field)
            except Exception as exc:  # noqa: BLE001
                self.fail(f"cannot wire this {comp.type_name}: {type(exc).__name__}: {exc}",
                          line=self.lines.get(name), component=name)

    # -- run and recorders --------------------------------------------------------------------
    def resolve_run(self, scope):
        raw = self.doc["run"]
        base = ["run"]
        duration = float(self.number(raw["duration"], scope, path=base + ["duration"],
                                     positive=True, what="duration"))
        modes = [str(m) for m in raw.get("modes", DEFAULT_MODES)]
        method = raw.get("method", "rk4")
        step = raw.get("step")
        if step == "auto":
            step = None
        if step is not None:
            step = float(self.number(step, scope, path=base + ["step"], positive=True,
                                     what="step"))
            if step > duration:
                self.fail(f"step {step:g} s is longer than the run ({duration:g} s)",
                          path=base + ["step"], field="run.step")
        rec = defaults.RECORD_INTERVAL
        if "record_interval" in raw:
            rec = float(self.number(raw["record_interval"], scope,
                                    path=base + ["record_interval"], positive=True,
                                    what="record_interval"))
        tol = {}
        for key in ("rtol", "atol"):
            tol[key] = None
            if key in raw:
                tol[key] = float(self.number(raw[key], scope, path=base + [key], positive=True,
                                             what=key))
        cycles, vary = self.resolve_repop(raw.get("repop") or {}, scope)
        hold_on = raw.get("hold_on")
        if hold_on is not None:
            comp = self.components.get(hold_on)
            if comp is None:
                self.fail(f"hold_on names {hold_on}, which is not in the patch"
                          f"{self._did_you_mean(hold_on)}", path=base + ["hold_on"],
                          component=hold_on, field="run.hold_on")
            if comp.type_name != "comparator":
                self.fail(f"hold_on names {hold_on}, {_a(comp.type_name)}; it must be a "
                          f"comparator", path=base + ["hold_on"], component=hold_on,
                          field="run.hold_on")
        return RunSpec(duration=duration, modes=modes, method=method, step=step,
                       record_interval=rec, repop_cycles=cycles, repop_vary=vary,
                       hold_on=hold_on, rtol=tol["rtol"], atol=tol["atol"])

    def resolve_repop(self, repop, scope):
        base = ["run", "repop"]
        cycles = repop.get("cycles")
        if cycles is not None:
            cycles = int(cycles)
        vary = {}
        for key, values in (repop.get("vary") or {}).items():
            vpath = base + ["vary", key]
            name, _, fld = key.partition(".")
            comp = self.components.get(name)
            if comp is None or name == REFERENCE_NAME:
                self.fail(f"repop varies {key}, but there is no component {name}"
                          f"{self._did_you_mean(name)}", path=vpath, component=name,
                          field=f"run.repop.vary.{key}")
            if fld not in comp.PARAMS:
                known = ", ".join(sorted(comp.PARAMS)) or "none"
                self.fail(f"repop varies {key}, but {_a(comp.type_name)} has no setting {fld!r} "
                          f"(settings: {known})", path=vpath, component=name,
                          field=f"run.repop.vary.{key}")
            if cycles is None:
                cycles = len(values)
            if len(values) != cycles:
                self.fail(f"repop varies {key} over {len(values)} values but runs {cycles} "
                          f"cycles; give one value per cycle", path=vpath, component=name,
                          field=f"run.repop.vary.{key}")
            checked = []
            cls = type(comp)
            for i, raw in enumerate(values):
                v = self.value(raw, scope, path=vpath + [i])
                params = dict(self.raw_params.get(name, {}))
                params[fld] = v
                try:
                    trial = cls(name, plain(params), self.ctx, file=self.file)
                except AnalogsimError as err:
                    self.fail(f"repop cycle {i + 1}: {err.message}", path=vpath + [i],
                              component=name, field=f"run.repop.vary.{key}[{i}]")
                except Exception as exc:  # noqa: BLE001
                    self.fail(f"repop cycle {i + 1}: {type(exc).__name__}: {exc}",
                              path=vpath + [i], component=name,
                              field=f"run.repop.vary.{key}[{i}]")
                checked.append(trial.params[fld])
            vary[key] = checked
        return (cycles if cycles is not None else 1), vary

    def signal(self, ref, path):
        try:
            name, port = _resolve_signal(self.components, ref)
        except PatchError as err:
            msg = err.message
            if err.component and err.component not in self.components:
                msg = f"recorded signal {ref.strip()!r}: {msg}{self._did_you_mean(err.component)}"
            self.fail(msg, path=path, component=err.component, field=_path_text(path))
        return f"{name}.{port}"

    def resolve_recorders(self, scope, run):
        """Check the recorders; normalise them for the recorder writers.

        ``{"stripchart": [chart, ...], "xy": [pen, ...], "printout": dict or None}``. Every
        entry keeps what the patch wrote (signals as written, ``=expr`` values evaluated) and
        adds the resolved ``ref`` ("COMP.port"); a channel without a scale has ``scale: None``
        (recorded in volts).
        """
        raw = self.doc.get("recorders") or {}
        base = ["recorders"]
        out = {"stripchart": [], "xy": [], "printout": None}

        def as_list(key):
            v = raw.get(key)
            if v is None:
                return []
            if isinstance(v, dict):
                return [(v, base + [key])]
            return [(item, base + [key, i]) for i, item in enumerate(v)]

        max_ch = self.machine.oscillograph_channels
        for chart, cpath in as_list("stripchart"):
            if len(chart["channels"]) > max_ch:
                self.fail(f"{len(chart['channels'])} channels on one strip chart; an "
                          f"oscillograph of the {self.machine.name} has {max_ch} (use a list "
                          f"of charts)", path=cpath + ["channels", max_ch],
                          field=_path_text(cpath + ["channels"]))
            channels = []
            for i, ch in enumerate(chart["channels"]):
                chpath = cpath + ["channels", i]
                if isinstance(ch, str):
                    ch, spath = {"signal": ch}, chpath
                else:
                    spath = chpath + ["signal"]
                entry = plain(self.value(ch, scope, path=chpath))
                entry["signal"] = entry["signal"].strip()
                entry["ref"] = self.signal(entry["signal"], spath)
                entry.setdefault("label", None)
                entry["scale"] = self._scale(entry, "scale", scope, chpath)
                entry.setdefault("unit", None)
                self._full_scale(entry, "full_scale", chpath)
                channels.append(entry)
            out["stripchart"].append({"title": chart.get("title"), "channels": channels})
        for pen, ppath in as_list("xy"):
            entry = plain(self.value(pen, scope, path=ppath))
            for axis in ("x", "y"):
                entry[axis] = entry[axis].strip()
                entry[f"{axis}_ref"] = self.signal(entry[axis], ppath + [axis])
                entry[f"{axis}_scale"] = self._scale(entry, f"{axis}_scale", scope, ppath)
                entry.setdefault(f"{axis}_unit", None)
                self._full_scale(entry, f"{axis}_full_scale", ppath)
            entry.setdefault("label", None)
            self._full_scale(entry, "full_scale", ppath)
            out["xy"].append(entry)
        pr = raw.get("printout")
        if pr is not None:
            ppath = base + ["printout"]
            signals = [s.strip() for s in pr["signals"]]
            refs = [self.signal(s, ppath + ["signals", i]) for i, s in enumerate(signals)]
            at = []
            for i, t in enumerate(pr.get("at", ["end"])):
                if t == "end":
                    at.append("end")
                    continue
                t = float(self.number(t, scope, path=ppath + ["at", i], minimum=0.0,
                                      what="print-out time"))
                if t > run.duration:
                    self.fail(f"print-out at {t:g} s is after the end of OPERATE "
                              f"({run.duration:g} s)", path=ppath + ["at", i],
                              field=_path_text(ppath + ["at", i]))
                at.append(t)
            out["printout"] = {"signals": signals, "refs": refs, "at": at,
                               "label": pr.get("label")}
        return out

    def _scale(self, entry, key, scope, path):
        if entry.get(key) is None:
            return None
        return float(self.number(entry[key], scope, path=path + [key], nonzero=True, what=key))

    def _full_scale(self, entry, key, path):
        v = entry.get(key)
        if v is None or v == "auto":
            return
        if not _is_real(v) or not math.isfinite(v) or v <= 0:
            self.fail(f"{key} is volts at the edge of the chart (greater than 0) or auto, got "
                      f"{_short(v)}", path=path + [key], field=_path_text(path + [key]))
        entry[key] = float(v)


class _TreeError(Exception):
    def __init__(self, message, subpath):
        super().__init__(message)
        self.subpath = list(subpath)


class _LazyParams:
    """A read-only mapping view resolving parameters on demand (for forward references)."""

    def __init__(self, raw, resolve):
        self.raw = raw
        self.resolve = resolve

    def __getitem__(self, name):
        return self.resolve(name)

    def __contains__(self, name):
        return name in self.raw

    def __iter__(self):
        return iter(self.raw)


def _a(word):
    """``integrator`` -> ``an integrator``."""
    return f"an {word}" if word[:1].lower() in "aeiou" else f"a {word}"


def _num_text(v):
    if isinstance(v, float) and v.is_integer():
        return str(int(v))
    return f"{v:g}" if isinstance(v, float) else str(v)

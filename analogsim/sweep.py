"""Studies: one patch run over many parameter values (``analogsim sweep STUDY.yaml``).

A study file (format in ``docs/sweep-format.md``) names a patch, the values to vary (named
parameters, or ``COMP.field`` component settings), the design (``factorial`` or ``zip``) and
the signals to report. ``load_study`` validates it (one-line errors naming file, line and
field, as the patch loader does); ``Study.cases()`` expands it into cases, each a dict of
values with a stable id (``case_id``: a hash of the values).

``run_cases(cases, case_function, out_dir, ...)`` is the generic runner: it appends one CSV row
per finished case to ``OUT/results.csv`` (flushed and fsynced), so an interrupted study resumes
where it stopped: on restart the case ids already in the file are skipped and a half-written
last line is dropped. The cases run in this process, on ``jobs`` processes
(``ProcessPoolExecutor``), or on a dask.distributed cluster (``dask=ADDRESS``, ``"local"`` or a
``Client``); only this process writes the file. ``run_study`` is ``run_cases`` with a study's
cases and, by default, ``PatchCase``: load the patch with the case's values, run it, report
final value, peak |V| and overload count of each output signal.

A case function is any picklable callable ``f(params: dict) -> dict`` (a module-level function,
or an instance of a module-level class). It may say which columns it returns
(``f.fieldnames``), and may offer ``f.batch(list_of_params) -> list of (dict | Exception)`` to
run a chunk of cases together (``PatchCase`` offers it when the engine has ``run_batch``).
"""
from __future__ import annotations

import csv
import dataclasses
import hashlib
import importlib
import io
import itertools
import json
import math
import os
import pickle
import sys
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path

from . import defaults
from .errors import AnalogsimError, PatchError

#: The study-file format this module reads (``analogsim_study: 1``).
STUDY_FORMAT = 1
RESULTS = "results.csv"
STUDY_COPY = "study.yaml"
MANIFEST = "manifest.json"
LOCK = ".sweep.lock"
#: Columns every results.csv has besides the case's values and the case function's columns.
CASE_COLUMN, INDEX_COLUMN, ERROR_COLUMN = "case", "index", "error"
#: A study expanding to more cases than this is refused (a factorial design grows fast); the
#: default of the ``cases`` budget (``--limit cases=N``, analogsim/budget.py).
MAX_CASES = int(defaults.BUDGET_LIMITS["cases"])
#: Cases per chunk handed to a batch function (``f.batch``) at most.
BATCH_CHUNK = 32
#: Report columns ``PatchCase`` writes for each output signal.
OUTPUT_KINDS = ("final", "peak", "overloads")
DESIGNS = ("factorial", "zip")


class StudyError(AnalogsimError):
    """A study file that cannot be loaded or does not validate; a results folder that does not
    belong to the study; a runner option that cannot be honoured."""


# =============================================================================================
# The study file
# =============================================================================================
_VALUES_MESSAGE = ("give a list of numbers, {range: [start, stop, num]} or "
                   "{logspace: [a, b, num]}")
_TRIPLE = {"type": "array", "minItems": 3, "maxItems": 3,
           "prefixItems": [{"type": "number"}, {"type": "number"},
                           {"type": "integer", "minimum": 1}]}

STUDY_SCHEMA = {
    "$schema": "https://json-schema.org/draft/2020-12/schema",
    "title": "analogsim study",
    "description": "One patch run over many values; the users' reference is "
                   "docs/sweep-format.md.",
    "type": "object",
    "required": ["analogsim_study", "patch", "vary"],
    "additionalProperties": False,
    "properties": {
        "analogsim_study": {"const": STUDY_FORMAT,
                            "x-message": "the study format version is analogsim_study: 1"},
        "title": {"type": "string"},
        "patch": {"type": "string", "minLength": 1},
        "vary": {
            "type": "object", "minProperties": 1,
            "propertyNames": {
                "pattern": r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)?$",
                "x-message": "is neither a parameter name nor COMPONENT.field"},
            "additionalProperties": {
                "x-message": _VALUES_MESSAGE,
                "oneOf": [
                    {"type": "array", "minItems": 1, "items": {"type": "number"}},
                    {"type": "object", "required": ["range"], "additionalProperties": False,
                     "properties": {"range": _TRIPLE}},
                    {"type": "object", "required": ["logspace"], "additionalProperties": False,
                     "properties": {"logspace": _TRIPLE}},
                ]},
        },
        "design": {"enum": list(DESIGNS)},
        "outputs": {"type": "array", "minItems": 1,
                    "items": {"type": "string", "minLength": 1}},
        "set": {"type": ["object", "null"], "additionalProperties": {"type": "number"}},
        "duration": {"type": "number", "exclusiveMinimum": 0},
    },
}


#: The mooring studies a study file may name instead of a patch (``mooring: NAME``), each a
#: module of ``analogsim.mooring`` with ``VARIABLES``, ``check_value`` and a case function.
MOORING_STUDIES = ("multiplicity",)

MOORING_STUDY_SCHEMA = {
    "$schema": "https://json-schema.org/draft/2020-12/schema",
    "title": "analogsim mooring study",
    "description": "A TR65-79 mooring study over its own variables (docs/sweep-format.md).",
    "type": "object",
    "required": ["analogsim_study", "mooring", "vary"],
    "additionalProperties": False,
    "properties": {
        "analogsim_study": {"const": STUDY_FORMAT,
                            "x-message": "the study format version is analogsim_study: 1"},
        "title": {"type": "string"},
        "mooring": {"enum": list(MOORING_STUDIES)},
        "vary": {
            "type": "object", "minProperties": 1,
            "propertyNames": {"pattern": r"^[A-Za-z_][A-Za-z0-9_]*$",
                              "x-message": "is not a variable name"},
            "additionalProperties": {
                "x-message": "give a list of values (numbers or words), "
                             "{range: [start, stop, num]} or {logspace: [a, b, num]}",
                "oneOf": [
                    {"type": "array", "minItems": 1,
                     "items": {"type": ["number", "string"]}},
                    {"type": "object", "required": ["range"], "additionalProperties": False,
                     "properties": {"range": _TRIPLE}},
                    {"type": "object", "required": ["logspace"], "additionalProperties": False,
                     "properties": {"logspace": _TRIPLE}},
                ]},
        },
        "design": {"enum": list(DESIGNS)},
        "set": {"type": ["object", "null"],
                "additionalProperties": {"type": ["number", "string"]}},
    },
}


@dataclass
class Study:
    """A loaded, validated study."""

    file: str  # the study file as named
    text: bytes  # its bytes (copied to OUT/study.yaml)
    title: str
    patch_file: str  # the patch, relative to the working folder (resolved from the study)
    patch_text: bytes
    vary: dict  # name -> [values], in file order
    design: str  # "factorial" | "zip"
    outputs: list  # signals as written
    duration: float | None = None  # machine seconds of OPERATE, replacing the patch's
    fixed: dict = field(default_factory=dict)  # set: parameter -> value, for every case
    patch: object = None  # the base Patch (with ``set`` applied)
    mooring: str | None = None  # a mooring study (``mooring: NAME``) instead of a patch

    @property
    def count(self) -> int:
        lengths = [len(v) for v in self.vary.values()]
        return math.prod(lengths) if self.design == "factorial" else lengths[0]

    def cases(self) -> list[dict]:
        """The cases in a fixed order: factorial varies the last name fastest."""
        return expand(self.vary, self.design)

    def case_function(self, use_batch=None, limits=None) -> PatchCase:
        if self.mooring:
            return _mooring_module(self.mooring).study_case_function(self.vary, self.fixed)
        return PatchCase(self.patch_file, self.outputs, text=self.patch_text,
                         duration=self.duration, fixed=self.fixed,
                         machine=getattr(self.patch, "machine", None), use_batch=use_batch,
                         limits=limits)

    def fingerprint(self) -> str:
        """What the results depend on besides the cases: the patch and the reporting."""
        if self.mooring:
            mod = _mooring_module(self.mooring)
            return _sha256(json.dumps({
                "mooring": self.mooring, "model": getattr(mod, "MODEL_VERSION", None),
                "set": {k: _canon(v) for k, v in self.fixed.items()}}, sort_keys=True).encode())
        return _sha256(json.dumps({
            "patch": hashlib.sha256(self.patch_text).hexdigest(), "outputs": self.outputs,
            "duration": self.duration, "set": {k: _canon(v) for k, v in self.fixed.items()},
        }, sort_keys=True).encode())


def expand(vary: dict, design: str = "factorial") -> list[dict]:
    """``{"a": [1, 2], "b": [3, 4]}`` -> factorial ``[{a:1,b:3}, {a:1,b:4}, {a:2,b:3}, ...]``
    or zip ``[{a:1,b:3}, {a:2,b:4}]``."""
    names = list(vary)
    if design == "factorial":
        combos = itertools.product(*(vary[n] for n in names))
    elif design == "zip":
        lengths = {len(vary[n]) for n in names}
        if len(lengths) > 1:
            raise StudyError(f"a zip design needs lists of one length, got "
                             f"{', '.join(f'{n}: {len(vary[n])}' for n in names)}",
                             field="design")
        combos = zip(*(vary[n] for n in names))
    else:
        raise StudyError(f"design {design!r} is not one of {', '.join(DESIGNS)}",
                         field="design")
    return [dict(zip(names, combo)) for combo in combos]


def sample_cases(cases, n, seed=0):
    """A deterministic sample of ``n`` of ``cases`` (all of them when ``n`` is not smaller),
    in design order: ``random.Random(seed)`` draws which."""
    import random
    n = int(n)
    if n < 1:
        raise StudyError(f"--sample must be at least 1, got {n}", field="--sample")
    if n >= len(cases):
        return list(cases)
    keep = sorted(random.Random(seed).sample(range(len(cases)), n))
    return [cases[i] for i in keep]


def _canon(v):
    """A value as hashed into a case id: numbers as floats (1 and 1.0 are one case)."""
    if isinstance(v, bool) or v is None or isinstance(v, str):
        return v
    try:
        return float(v)
    except (TypeError, ValueError):
        return repr(v)


def case_id(params: dict) -> str:
    """A stable id of one case: 12 hex digits of the SHA-256 of its values (names sorted)."""
    text = json.dumps({str(k): _canon(v) for k, v in params.items()}, sort_keys=True)
    return _sha256(text.encode())[:12]


def _sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def _study_error(message, file, doc=None, path=None, line=None):
    from .patch import _path_text, line_at
    if line is None and doc is not None and path is not None:
        line = line_at(doc, path)
    return StudyError(message, file=file, line=line,
                      field=_path_text(path) if path else None)


def _validate_study_document(doc, file, schema=None):
    import jsonschema

    from .patch import _describe_schema_error, line_at
    errors = list(jsonschema.Draft202012Validator(schema or STUDY_SCHEMA).iter_errors(doc))
    if not errors:
        return
    described = []
    for err in errors:
        msg, path = _describe_schema_error(err)
        line = line_at(doc, path)
        described.append((line if line is not None else 0, len(path), msg, path))
    described.sort(key=lambda d: (d[0], -d[1]))
    line, _, msg, path = described[0]
    raise _study_error(msg, file, line=line or None, path=path)


def _values(raw, file, doc, path, distinct=True, limit=MAX_CASES):
    """One ``vary`` entry -> a list of plain numbers (a range of more than ``limit`` values,
    the cases budget, refused before it is made)."""
    import numpy as np
    if isinstance(raw, list):
        values = [v if isinstance(v, int) else float(v) for v in raw]
    else:
        (kind, (a, b, num)), = raw.items()
        if num > limit:
            raise _study_error(f"a {kind} of {num:,} values is more than the {int(limit):,} "
                               f"cases a study may have (raise it with --limit cases=N)", file,
                               doc, path + [kind, 2])
        arr = np.linspace(a, b, int(num)) if kind == "range" else np.logspace(a, b, int(num))
        # 15 significant digits: 0.6, not 0.6000000000000001, in the cases and the CSV
        values = [float(f"{float(v):.15g}") for v in arr]
    bad = [v for v in values if not math.isfinite(v)]
    if bad:
        raise _study_error(f"{bad[0]!r} is not a finite number", file, doc, path)
    seen = {}
    for i, v in enumerate(values if distinct else []):
        key = _canon(v)
        if key in seen:
            raise _study_error(f"the value {v!r} appears twice (items {seen[key] + 1} and "
                               f"{i + 1})", file, doc, path)
        seen[key] = i
    return values


def _did_you_mean(name, known):
    import difflib
    hint = difflib.get_close_matches(str(name), list(known), n=1)
    if hint:
        return f" (did you mean {hint[0]}?)"
    return f" (known: {', '.join(sorted(known))})" if known else ""


def load_study(path, budget=None) -> Study:
    """Read and validate a study file; load its patch to check names, signals and fit, and
    check the study against ``budget`` (default limits without one): its cases, and the run of
    its patch (steps, records, memory) before any case starts."""
    from .budget import Budget
    from .fileio import plain, read_input, read_yaml
    from .patch import load_patch
    budget = budget or Budget()
    file = str(path)
    data = read_input(path, StudyError, "study file")
    doc = read_yaml(data, file=file, error=StudyError)
    if doc is None:
        raise StudyError("empty study file (it needs analogsim_study: 1, patch: and vary:)",
                         file=file, line=1)
    if not isinstance(doc, dict):
        raise StudyError("a study file is a mapping of keys (analogsim_study, patch, vary, "
                         "design, outputs, ...)", file=file, line=getattr(doc, "line", 1) or 1)
    if "analogsim" in doc and "analogsim_study" not in doc:
        raise StudyError("this is a patch file, not a study (a study starts with "
                         "analogsim_study: 1 and names its patch: under it)", file=file,
                         line=doc.key_lines.get("analogsim", 1))
    if "mooring" in doc:
        if "patch" in doc:
            raise StudyError("a study names either patch: (one patch over its parameters) or "
                             "mooring: (a mooring study), not both", file=file,
                             line=doc.key_lines.get("mooring"), field="mooring")
        return _load_mooring_study(doc, file, data, budget)
    _validate_study_document(doc, file)

    # the patch, as written relative to the study file
    patch_rel = doc["patch"]
    patch_path = Path(patch_rel)
    if not patch_path.is_absolute():
        patch_path = Path(file).parent / patch_path
    try:
        patch_text = read_input(patch_path, StudyError, "patch file")
    except StudyError as err:
        raise _study_error(f"the patch {patch_rel!r} ({patch_path}): {err.message}", file,
                           doc, ["patch"]) from None
    base = load_patch(patch_path)  # the patch's own errors name the patch file
    fixed = plain(doc.get("set") or {})
    for name in fixed:
        if name not in base.parameters:
            raise _study_error(f"the patch has no parameter {name!r}"
                               f"{_did_you_mean(name, base.parameters)}", file, doc,
                               ["set", name])
    patch = load_patch(patch_path, overrides=fixed) if fixed else base

    vary = {}
    for name, raw in doc["vary"].items():
        vpath = ["vary", name]
        comp_name, dot, fld = name.partition(".")
        if dot:
            comp = patch.components.get(comp_name)
            if comp is None or comp_name == "REF":
                raise _study_error(f"the patch has no component {comp_name}"
                                   f"{_did_you_mean(comp_name, patch.components)}", file, doc,
                                   vpath)
            if fld not in comp.PARAMS:
                raise _study_error(f"{comp_name} ({comp.type_name}) has no setting {fld!r} "
                                   f"(settings: {', '.join(sorted(comp.PARAMS)) or 'none'})",
                                   file, doc, vpath)
        else:
            if name not in patch.parameters:
                raise _study_error(f"the patch has no parameter {name!r}"
                                   f"{_did_you_mean(name, patch.parameters)}", file, doc, vpath)
            if name in fixed:
                raise _study_error(f"{name} is both varied and fixed under set:", file, doc,
                                   vpath)
        vary[name] = _values(plain(raw), file, doc, vpath,
                             distinct=doc.get("design", "factorial") == "factorial",
                             limit=budget.limits["cases"])
        if dot:  # a setting out of range is a mistake in the study, not a failed case
            import copy
            trial = copy.deepcopy(comp)
            for i, v in enumerate(vary[name]):
                try:
                    trial.set_param(fld, v)
                except AnalogsimError as err:
                    raise _study_error(err.message, file, doc,
                                       vpath + ([i] if isinstance(raw, list) else [])) \
                        from None

    design = doc.get("design", "factorial")
    if design == "zip":
        lengths = {len(v) for v in vary.values()}
        if len(lengths) > 1:
            first = next(iter(vary))
            odd = next(n for n in vary if len(vary[n]) != len(vary[first]))
            raise _study_error(f"a zip design needs one value per case in every list: {first} "
                               f"has {len(vary[first])}, {odd} has {len(vary[odd])}", file,
                               doc, ["vary", odd])
        seen = {}
        for i, case in enumerate(expand(vary, "zip")):
            key = case_id(case)
            if key in seen:
                raise _study_error(f"cases {seen[key] + 1} and {i + 1} of the zip design have "
                                   f"the same values", file, doc, ["vary"])
            seen[key] = i
    count = math.prod(len(v) for v in vary.values()) if design == "factorial" \
        else len(next(iter(vary.values())))
    _check_cases(budget, count, design, len(vary), file, doc)

    if "outputs" in doc:
        outputs = [s.strip() for s in doc["outputs"]]
        for i, sig in enumerate(outputs):
            try:
                patch.resolve_signal(sig)
            except PatchError as err:
                hint = _did_you_mean(err.component, patch.components) \
                    if err.component and err.component not in patch.components else ""
                raise _study_error(f"output {sig!r}: {err.message}{hint}", file, doc,
                                   ["outputs", i]) from None
        dupes = [s for i, s in enumerate(outputs) if s in outputs[:i]]
        if dupes:
            raise _study_error(f"output {dupes[0]!r} is named twice", file, doc, ["outputs"])
    else:
        printout = (patch.recorders or {}).get("printout")
        if not printout:
            raise _study_error("name the signals to report under outputs: (the patch has no "
                               "printout: to take them from)", file, doc, None, line=doc.line)
        outputs = list(printout["signals"])

    duration = doc.get("duration")
    if duration is not None:
        duration = float(duration)
        if patch.run.step is not None and patch.run.step > duration:
            raise _study_error(f"the patch's step {patch.run.step:g} s is longer than the "
                               f"run ({duration:g} s)", file, doc, ["duration"])
        printout = (patch.recorders or {}).get("printout") or {}
        late = [t for t in printout.get("at", []) if t != "end" and t > duration]
        if late:
            raise _study_error(f"the patch prints out at {late[0]:g} s, after the end of "
                               f"OPERATE ({duration:g} s)", file, doc, ["duration"])
    patch.machine.check_fits(patch)
    trial = dataclasses.replace(patch, run=dataclasses.replace(patch.run, duration=duration)) \
        if duration is not None else patch
    budget.check_run(trial)  # one case's run, before the first case
    title = doc.get("title") or Path(file).stem
    return Study(file=file, text=data, title=title, patch_file=os.path.normpath(patch_path),
                 patch_text=patch_text, vary=vary, design=design, outputs=outputs,
                 duration=duration, fixed=fixed, patch=patch)


def _mooring_module(name):
    return importlib.import_module(f"analogsim.mooring.{name}")


def _check_cases(budget, count, design, columns, file, doc):
    from .budget import BudgetError
    try:
        budget.check_cases(count, columns + len(OUTPUT_KINDS) * 4)
    except BudgetError as err:
        raise _study_error(f"the {design} design has {count:,} cases: {err.message}", file,
                           doc, ["design"] if "design" in doc else ["vary"]) from None


def _load_mooring_study(doc, file, data, budget=None) -> Study:
    """A study of the mooring model over its own variables (``mooring: multiplicity``): the
    values are checked by the study's module (``check_value``), each naming file, line, field."""
    from .budget import Budget
    from .patch import plain
    budget = budget or Budget()
    _validate_study_document(doc, file, MOORING_STUDY_SCHEMA)
    name = doc["mooring"]
    mod = _mooring_module(name)
    design = doc.get("design", "factorial")
    fixed = {}
    for key, value in plain(doc.get("set") or {}).items():
        try:
            mod.check_name(key)
            fixed[key] = mod.check_value(key, value)
        except ValueError as exc:
            raise _study_error(str(exc), file, doc, ["set", key]) from None
    vary = {}
    for key, raw in doc["vary"].items():
        vpath = ["vary", key]
        try:
            mod.check_name(key)
        except ValueError as exc:
            raise _study_error(str(exc), file, doc, vpath) from None
        raw_plain = plain(raw)
        if isinstance(raw_plain, list):
            values = []
            for i, v in enumerate(raw_plain):
                try:
                    values.append(mod.check_value(key, v))
                except ValueError as exc:
                    raise _study_error(str(exc), file, doc, vpath + [i]) from None
        else:
            values = _values(raw_plain, file, doc, vpath, distinct=False,
                             limit=budget.limits["cases"])
            for v in values:
                try:
                    mod.check_value(key, v)
                except ValueError as exc:
                    raise _study_error(str(exc), file, doc, vpath) from None
        if key in fixed:
            raise _study_error(f"{key} is both varied and fixed under set:", file, doc, vpath)
        if design == "factorial":
            seen = {}
            for i, v in enumerate(values):
                if _canon(v) in seen:
                    raise _study_error(f"the value {v!r} appears twice (items {seen[_canon(v)] + 1}"
                                       f" and {i + 1})", file, doc, vpath)
                seen[_canon(v)] = i
        vary[key] = values
    if design == "zip" and len({len(v) for v in vary.values()}) > 1:
        first = next(iter(vary))
        odd = next(n for n in vary if len(vary[n]) != len(vary[first]))
        raise _study_error(f"a zip design needs one value per case in every list: {first} has "
                           f"{len(vary[first])}, {odd} has {len(vary[odd])}", file, doc,
                           ["vary", odd])
    count = math.prod(len(v) for v in vary.values()) if design == "factorial" \
        else len(next(iter(vary.values())))
    _check_cases(budget, count, design, len(vary), file, doc)
    return Study(file=file, text=data, title=doc.get("title") or Path(file).stem,
                 patch_file=f"mooring: {name}", patch_text=b"", vary=vary, design=design,
                 outputs=[], fixed=fixed, mooring=name)


# =============================================================================================
# The default case function: one patch run per case
# =============================================================================================
def find_batch_runner():
    """The engine's ``run_batch(patches) -> list[Result]`` when it has one, else None."""
    for module in ("analogsim.engine", "analogsim.engine.batch"):
        try:
            mod = importlib.import_module(module)
        except ImportError:
            continue
        fn = getattr(mod, "run_batch", None)
        if callable(fn):
            return fn
    return None


def _structure(patch):
    """Patches with equal keys differ only in settings: one batch can run them together."""
    run = patch.run
    return (tuple((n, c.type_name) for n, c in patch.components.items()),
            tuple((w.src, w.src_port, w.dst, w.dst_port) for w in patch.wires),
            patch.time_scale, patch.beta, run.duration, tuple(run.modes), run.method, run.step,
            run.record_interval, run.repop_cycles, run.hold_on)


class PatchCase:
    """Case function of a study: load the patch with a case's values, run it, report.

    A case's values are named patch parameters (``omega``: the ``--set`` overrides) or
    component settings (``P01.setting``: set on the loaded component, checked like the patch
    value). The row: ``overloads`` (overload lamps lit in the run), and for each output signal
    ``SIG.final`` (volts at the end), ``SIG.peak`` (peak |V|) and ``SIG.overloads`` (its lamps).
    Picklable: it carries the patch text, so workers need not see the study's files.
    """

    def __init__(self, patch_file, outputs, *, text=None, duration=None, fixed=None,
                 machine=None, use_batch=None, limits=None):
        self.patch_file = str(patch_file)
        self.text = Path(patch_file).read_bytes() if text is None else text
        self.outputs = list(outputs)
        self.duration = None if duration is None else float(duration)
        self.fixed = dict(fixed or {})
        self.machine = machine  # a MachineDescription: workers need not find the file
        self.use_batch = use_batch  # None: when the engine has run_batch; False: never
        self.limits = dict(limits) if limits else None  # the budgets of each case's run

    @property
    def fieldnames(self):
        return ["overloads"] + [f"{s}.{k}" for s in self.outputs for k in OUTPUT_KINDS]

    def load(self, params):
        from .patch import load_patch_text
        overrides = dict(self.fixed)
        fields = {}
        for name, value in params.items():
            (fields if "." in name else overrides)[name] = value
        patch = load_patch_text(self.text, file=self.patch_file, overrides=overrides or None,
                                machine=self.machine, base_dir=Path(self.patch_file).parent)
        for name, value in fields.items():
            comp_name, fld = name.split(".", 1)
            comp = patch.components.get(comp_name)
            if comp is None:
                raise PatchError(f"no component {comp_name}", file=self.patch_file,
                                 component=comp_name)
            comp.set_param(fld, value)
        if self.duration is not None:
            patch.run = dataclasses.replace(patch.run, duration=self.duration)
        self.budget().check_run(patch)  # a case's values may make it longer: refused alone
        return patch

    def budget(self):
        from .budget import Budget
        return Budget(getattr(self, "limits", None))

    def report(self, patch, result):
        row = {"overloads": len(result.overloads)}
        for sig in self.outputs:
            name, port = patch.resolve_signal(sig)
            ref = f"{name}.{port}"
            trace = result.signals[ref]
            peak = result.peaks.get(ref)
            if peak is None:
                peak = float(max(abs(float(trace.max())), abs(float(trace.min()))))
            row[f"{sig}.final"] = float(trace[-1])
            row[f"{sig}.peak"] = float(peak)
            row[f"{sig}.overloads"] = sum(1 for o in result.overloads if o.signal == ref)
        return row

    def __call__(self, params):
        from . import run
        patch = self.load(params)
        return self.report(patch, run(patch, budget=self.budget()))

    @property
    def batch(self):
        """``run_chunk`` when the engine can run a batch, else None (one by one)."""
        if self.use_batch is False or find_batch_runner() is None:
            return None
        return self.run_chunk

    def run_chunk(self, params_list):
        """Rows (or the exception of a case) for a chunk: the patches of one structure go to
        the engine's ``run_batch`` together; a batch that fails runs case by case."""
        from . import run
        run_batch = find_batch_runner()
        out = [None] * len(params_list)
        groups = {}
        for i, params in enumerate(params_list):
            try:
                patch = self.load(params)
            except Exception as exc:  # noqa: BLE001 - reported in the case's row
                out[i] = exc
                continue
            groups.setdefault(_structure(patch), []).append((i, patch))
        for members in groups.values():
            results, tried = None, False
            if run_batch is not None and len(members) > 1:
                tried = True
                try:
                    results = list(run_batch([p for _, p in members]))
                except (AnalogsimError, NotImplementedError):
                    results = None  # isolate the case that failed, or an unsupported patch
            for k, (i, patch) in enumerate(members):
                try:
                    if results is None:
                        if tried:  # the failed batch may have touched the patch: load afresh
                            patch = self.load(params_list[i])
                        res = run(patch, budget=self.budget())
                    else:
                        res = results[k]
                    out[i] = self.report(patch, res)
                except Exception as exc:  # noqa: BLE001
                    out[i] = exc
        return out


# =============================================================================================
# Running cases, writing rows
# =============================================================================================
@dataclass
class StudyReport:
    """What ``run_cases`` / ``run_study`` did."""

    out_dir: Path
    columns: list
    rows: list  # every case's row (values parsed back from results.csv), in case order
    cases: int
    resumed: int  # rows found from an earlier run
    ran: int  # cases run now
    failed: int  # rows with an error (of all cases)
    elapsed: float
    backend: str

    @property
    def results_csv(self) -> Path:
        return self.out_dir / RESULTS

    def failures(self):
        return [r for r in self.rows if r.get(ERROR_COLUMN)]


def _error_text(exc):
    if isinstance(exc, AnalogsimError):
        return exc.one_line()
    return " ".join(f"{type(exc).__name__}: {exc}".split())


def _run_chunk(case_function, chunk):
    """Run a chunk [(index, id, params)] -> [(index, id, row or None, error text or None)].
    Runs where the cases run (this process, a worker process, a dask worker)."""
    params = [c[2] for c in chunk]
    outs = None
    many = getattr(case_function, "batch", None) if len(chunk) > 1 else None
    if many is not None:
        try:
            outs = list(many(params))
            if len(outs) != len(params):
                raise ValueError(f"{len(outs)} results for {len(params)} cases")
        except Exception as exc:  # noqa: BLE001
            warnings.warn(f"batch run failed ({_error_text(exc)}); running the chunk case by "
                          f"case", RuntimeWarning, stacklevel=1)
            outs = None
    if outs is None:
        outs = []
        for p in params:
            try:
                outs.append(case_function(p))
            except Exception as exc:  # noqa: BLE001 - reported in the case's row
                outs.append(exc)
    done = []
    for (index, cid, _), out in zip(chunk, outs):
        if isinstance(out, BaseException):
            done.append((index, cid, None, _error_text(out)))
        else:
            done.append((index, cid, dict(out), None))
    return done


#: Seconds between two looks of a worker's watch at its parent.
PARENT_WATCH_INTERVAL = 0.5
_PR_SET_PDEATHSIG = 1


def watch_parent(parent_pid):
    """Make this process (a worker) die with ``parent_pid``, its parent, even when the parent
    is killed with SIGKILL: the kernel's parent-death signal on Linux (prctl PR_SET_PDEATHSIG,
    through ctypes), and everywhere a daemon thread that looks at the parent every
    ``PARENT_WATCH_INTERVAL`` seconds and ends the process when it has gone (reparented).
    Does nothing when ``parent_pid`` is not this process's parent (a remote worker)."""
    import signal
    import threading
    if os.getppid() != parent_pid:
        return False
    if sys.platform.startswith("linux"):
        try:
            import ctypes
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
        except (OSError, AttributeError):
            pass
    if os.getppid() != parent_pid:  # the parent died before the signal was armed
        os._exit(1)

    def watch():
        while True:
            time.sleep(PARENT_WATCH_INTERVAL)
            if os.getppid() != parent_pid:
                os._exit(1)

    threading.Thread(target=watch, name="analogsim-parent-watch", daemon=True).start()
    return True


def _worker_init(parent_pid):
    """A process-pool worker: Ctrl-C is the parent's to handle; it dies with its parent."""
    import signal
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    watch_parent(parent_pid)


def max_jobs():
    """The most worker processes a sweep starts: ``defaults.JOBS_PER_CORE`` per core."""
    from . import defaults
    return max(1, (os.cpu_count() or 1) * defaults.JOBS_PER_CORE)


def _format_value(v):
    import numpy as np
    if v is None:
        return ""
    if isinstance(v, (bool, np.bool_)):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        return repr(float(v))
    return " ".join(str(v).split())  # one physical line per row


def parse_value(text):
    """A results.csv cell -> None, int, float or the text."""
    if text == "":
        return None
    if text in ("true", "false"):
        return text == "true"
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


def _parse_row(columns, cells):
    row = {}
    for col, cell in zip(columns, cells):
        row[col] = cell if col in (CASE_COLUMN, ERROR_COLUMN) else parse_value(cell)
    if row.get(ERROR_COLUMN) == "":
        row[ERROR_COLUMN] = None
    return row


def _read_results_file(path, *, repair):
    """(header, [(line number, cells)]) of a results.csv; a half-written last line is dropped
    (and, with ``repair``, cut from the file so that appending starts on a fresh line)."""
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        return None, []
    keep = data if data.endswith(b"\n") or not data else data[:data.rfind(b"\n") + 1]
    if repair and len(keep) != len(data):
        with open(path, "r+b") as fh:
            fh.truncate(len(keep))
            fh.flush()
            os.fsync(fh.fileno())
    try:
        text = keep.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = keep[:exc.start].count(b"\n") + 1
        raise StudyError("results.csv is damaged (not UTF-8 text)", file=str(path),
                         line=line) from None
    lines = text.splitlines()
    if not lines:
        return None, []
    header = next(csv.reader([lines[0]]))
    rows = []
    for n, line in enumerate(lines[1:], start=2):
        cells = next(csv.reader([line]), [])
        if len(cells) != len(header):
            if n == len(lines) and repair:
                # a damaged last row (a crash mid-write): drop it, the case runs again
                cut = len(keep) - len(lines[-1].encode("utf-8")) - 1
                with open(path, "r+b") as fh:
                    fh.truncate(cut)
                    fh.flush()
                    os.fsync(fh.fileno())
                break
            raise StudyError(f"damaged row ({len(cells)} fields, the header has "
                             f"{len(header)}); fix or remove the line", file=str(path), line=n)
        rows.append((n, cells))
    return header, rows


def read_results(out_dir) -> list[dict]:
    """Every row of ``OUT/results.csv`` (the last row of a case id wins), values parsed."""
    path = Path(out_dir) / RESULTS
    header, rows = _read_results_file(path, repair=False)
    if header is None:
        return []
    by_id = {}
    for _, cells in rows:
        row = _parse_row(header, cells)
        by_id[row.get(CASE_COLUMN)] = row
    return sorted(by_id.values(), key=lambda r: (r.get(INDEX_COLUMN) is None,
                                                  r.get(INDEX_COLUMN) or 0))


class _Lock:
    """One sweep per results folder at a time: a POSIX record lock (``lockf``) on
    ``OUT/.sweep.lock``, holding the owner's pid. Such a lock belongs to the process alone
    (forked workers do not inherit it) and the kernel drops it when its owner dies, however
    it dies: a lock file left by a killed sweep is stale and taken over."""

    _held = set()  # folders locked by this process (lockf does not refuse its own process)

    def __init__(self, folder):
        self.path = Path(folder) / LOCK
        self.fh = None
        self.key = None

    def _refuse(self, detail=""):
        return StudyError(f"another sweep{detail} is writing to this folder; wait for it or "
                          f"use another --out", file=str(self.path.parent))

    def __enter__(self):
        try:
            import fcntl
        except ImportError:  # not POSIX: no lock
            return self
        self.key = os.path.realpath(self.path)
        if self.key in _Lock._held:
            raise self._refuse(" of this process")
        try:
            self.fh = open(self.path, "a+")
        except OSError as exc:
            raise StudyError(f"cannot make the lock file: {exc.strerror or exc}",
                             file=str(self.path)) from None
        try:
            fcntl.lockf(self.fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            self.fh.seek(0)
            owner = self.fh.read().strip()
            self.fh.close()
            self.fh = None
            raise self._refuse(f" (pid {owner})" if owner.isdigit() else "") from None
        self.fh.seek(0)
        self.fh.truncate()
        self.fh.write(f"{os.getpid()}\n")
        self.fh.flush()
        _Lock._held.add(self.key)
        return self

    def __exit__(self, *exc):
        if self.fh is not None:
            _Lock._held.discard(self.key)
            self.fh.close()
        return False


def _atomic_write(path, data: bytes):
    from .output import write_bytes
    write_bytes(path, data)


def _csv_line(cells):
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerow(cells)
    return buf.getvalue()


class Progress:
    """A small progress bar on stderr: ``[#####.....] 12/40 cases  0:05, ~0:12 left``.
    On a terminal it redraws one line; elsewhere (a log) it writes a line every 10 %."""

    def __init__(self, total, done=0, *, label="sweep", stream=None, enabled=True):
        self.total, self.done, self.failed = total, done, 0
        self.start_done = done
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = enabled and total > 0
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.t0 = time.monotonic()
        self.last_draw = 0.0
        self.last_decile = done * 10 // total if total else 0
        if self.enabled and self.tty:
            self.draw()

    @staticmethod
    def _clock(seconds):
        seconds = int(round(seconds))
        h, rest = divmod(seconds, 3600)
        m, s = divmod(rest, 60)
        return f"{h}:{m:02d}:{s:02d}" if h else f"{m}:{s:02d}"

    def text(self):
        width = 24
        frac = self.done / self.total if self.total else 1.0
        bar = "#" * int(frac * width) + "." * (width - int(frac * width))
        elapsed = time.monotonic() - self.t0
        ran = self.done - self.start_done
        left = ""
        if 0 < ran and self.done < self.total:
            left = f", ~{self._clock(elapsed / ran * (self.total - self.done))} left"
        failed = f", {self.failed} failed" if self.failed else ""
        return (f"{self.label} [{bar}] {self.done}/{self.total} cases{failed}  "
                f"{self._clock(elapsed)}{left}")

    def draw(self):
        try:
            self.stream.write("\r" + self.text() + "\x1b[K")
            self.stream.flush()
        except (OSError, ValueError):
            self.enabled = False

    def update(self, n=1, failed=0):
        self.done += n
        self.failed += failed
        if not self.enabled:
            return
        if self.tty:
            now = time.monotonic()
            if now - self.last_draw >= 0.1 or self.done >= self.total:
                self.last_draw = now
                self.draw()
        else:
            decile = self.done * 10 // self.total
            if decile > self.last_decile:
                self.last_decile = decile
                try:
                    print(self.text(), file=self.stream, flush=True)
                except (OSError, ValueError):
                    self.enabled = False

    def close(self):
        if self.enabled and self.tty:
            try:
                self.stream.write("\n")
                self.stream.flush()
            except (OSError, ValueError):
                pass


def _dask_client(spec, jobs, cases=None):
    """(client, [things to close]) for ``dask``: "local", a scheduler address, a Client or a
    cluster object. A local cluster has ``jobs`` workers (the cores when ``jobs`` is 1), never
    more than ``cases``, each dying with this process (``watch_parent``)."""
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError:
        raise StudyError("--dask needs dask.distributed, which is not installed "
                         "(pip install 'analogsim[dask]')", field="--dask") from None
    if not isinstance(spec, str):
        if hasattr(spec, "submit"):
            return spec, []
        if hasattr(spec, "scheduler_address"):
            client = Client(spec)
            return client, [client]
        raise StudyError(f"dask= takes 'local', a scheduler address, a Client or a cluster, "
                         f"not {type(spec).__name__}", field="--dask")
    if spec.strip().lower() == "local":
        n = jobs if jobs > 1 else (os.cpu_count() or 1)
        n = max(1, min(n, max_jobs(), cases if cases else n))
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, dashboard_address=None)
        client = Client(cluster)
        try:
            client.run(watch_parent, os.getpid())
        except Exception:  # noqa: BLE001 - a worker that cannot watch still runs its cases
            pass
        return client, [client, cluster]
    try:
        client = Client(spec.strip(), timeout="15s")
    except (OSError, TimeoutError, ValueError) as exc:
        text = " ".join(str(exc).split()) or type(exc).__name__
        raise StudyError(f"cannot reach the dask scheduler at {spec}: {text}",
                         field="--dask") from None
    return client, [client]


def _chunks(pending, size):
    return [pending[i:i + size] for i in range(0, len(pending), size)]


def _chunk_size(n, workers, has_batch, requested):
    if requested:
        return max(1, int(requested))
    if workers <= 1:
        return BATCH_CHUNK if has_batch else 1
    size = max(1, math.ceil(n / (workers * 4)))
    return min(size, BATCH_CHUNK if has_batch else 8)


def _check_picklable(case_function):
    try:
        pickle.dumps(case_function)
    except Exception as exc:  # noqa: BLE001
        raise StudyError(f"the case function cannot be sent to other processes "
                         f"({_error_text(exc)}); make it a module-level function or an "
                         f"instance of a module-level class", field="case_function") from None


def _execute(pending, case_function, jobs, dask, chunk_size, on_chunk):
    """Run the pending cases; ``on_chunk`` gets each finished chunk's results, here. Returns
    the number of workers that ran them."""
    has_batch = getattr(case_function, "batch", None) is not None
    if chunk_size is None:  # the case function's own (e.g. the cases that share a pre-run)
        chunk_size = getattr(case_function, "chunk_size", None)
    if dask is not None:
        _check_picklable(case_function)
        client, closers = _dask_client(dask, jobs, cases=len(pending))
        try:
            from dask.distributed import as_completed
            try:
                workers = sum(client.nthreads().values()) or 1
            except Exception:  # noqa: BLE001
                workers = 1
            chunks = _chunks(pending, _chunk_size(len(pending), workers, has_batch,
                                                  chunk_size))
            futures = [client.submit(_run_chunk, case_function, ch, pure=False)
                       for ch in chunks]
            try:
                for fut in as_completed(futures):
                    on_chunk(fut.result())
            except BaseException:
                client.cancel(futures)
                raise
        finally:
            for c in closers:
                try:
                    c.close()
                except Exception:  # noqa: BLE001
                    pass
        return workers
    jobs = min(jobs, max_jobs())
    if jobs <= 1:
        for ch in _chunks(pending, _chunk_size(len(pending), 1, has_batch, chunk_size)):
            on_chunk(_run_chunk(case_function, ch))
        return 1
    _check_picklable(case_function)
    from concurrent.futures import ProcessPoolExecutor, as_completed
    chunks = _chunks(pending, _chunk_size(len(pending), jobs, has_batch, chunk_size))
    workers = min(jobs, len(chunks))
    ex = ProcessPoolExecutor(max_workers=workers, initializer=_worker_init,
                             initargs=(os.getpid(),))
    try:
        futures = [ex.submit(_run_chunk, case_function, ch) for ch in chunks]
        for fut in as_completed(futures):
            on_chunk(fut.result())
    except BaseException:
        # interrupted (or a row refused): stop the workers now, the finished rows are written
        procs = list((getattr(ex, "_processes", None) or {}).values())
        for proc in procs:
            try:
                proc.terminate()
            except Exception:  # noqa: BLE001
                pass
        ex.shutdown(wait=False, cancel_futures=True)
        raise
    else:
        ex.shutdown(wait=True)
    return workers


def _backend_text(jobs, dask, used=None):
    """What ran the cases, truthfully: the workers started, and the --jobs asked for when that
    was not what ran."""
    if dask is not None:
        text = f"dask {dask}" if isinstance(dask, str) else f"dask {type(dask).__name__}"
        return text + (f", {used} workers" if used else "")
    n = used if used is not None else min(jobs, max_jobs())
    text = f"{n} processes" if n > 1 else "1 process"
    if used is not None and n != jobs:
        why = f"at most {max_jobs()} on {os.cpu_count() or 1} cores" if jobs > max_jobs() \
            else "one per chunk of cases"
        text += f" (--jobs {jobs}: {why})"
    return text


def run_cases(cases, case_function, out_dir, jobs=1, dask=None, fieldnames=None, *,
              chunk_size=None, progress=True, fingerprint=None, retry_failed=False,
              files=None, manifest=None, label="sweep", budget=None) -> StudyReport:
    """Run every case not already in ``OUT/results.csv``; append a row per finished case.

    ``cases``: list of dicts of values (each a case; its id is ``case_id(values)``).
    ``case_function(values) -> dict`` of the columns ``fieldnames`` (default: its
    ``fieldnames`` attribute, else the keys of the first case's row). A case whose function
    raises gets a row with the ``error`` column filled (and is not run again on resume unless
    ``retry_failed``). ``jobs``: processes; ``dask``: "local", a scheduler address, or a
    dask.distributed Client. ``fingerprint``: text identifying what else the rows depend on
    (a results folder written with another fingerprint is refused). ``files``: name -> bytes
    written into OUT beside the results (``study.yaml``); ``manifest``: extra manifest fields.

    ``budget``: a ``Budget`` (analogsim/budget.py): the cases and the memory of their rows are
    checked before the first case, its wall clock between finished chunks (the rows so far
    kept, the study resumable).

    results.csv columns: ``case, index, <value names>, <fieldnames>, error``; when every case
    has finished the file is rewritten in case order.
    """
    from .budget import Budget
    budget = budget or Budget()
    budget.check_cases(len(cases), len(fieldnames or []) + 3)
    budget.start()
    t0 = time.monotonic()
    out = Path(out_dir)
    used = 0
    if not isinstance(jobs, int) or isinstance(jobs, bool) or jobs < 1:
        raise StudyError(f"jobs must be a whole number of at least 1, got {jobs!r}",
                         field="--jobs")
    cases = [dict(c) for c in cases]
    ids = [case_id(c) for c in cases]
    first_at = {}
    for i, cid in enumerate(ids):
        if cid in first_at:
            raise StudyError(f"cases {first_at[cid] + 1} and {i + 1} have the same values "
                             f"{cases[i]}", field="cases")
        first_at[cid] = i
    names = []
    for c in cases:
        names.extend(k for k in c if k not in names)
    from .output import OutputError, check_output_dir, clean_stale
    try:
        check_output_dir(out)
        out.mkdir(parents=True, exist_ok=True)
    except OutputError as err:
        raise StudyError(err.message, file=str(out)) from None
    except OSError as exc:
        raise StudyError(f"cannot make the results folder: {exc.strerror or exc}",
                         file=str(out)) from None
    clean_stale(out)
    results_path = out / RESULTS
    with _Lock(out):
        header, old_rows = _read_results_file(results_path, repair=True)
        fixed_cols = [CASE_COLUMN, INDEX_COLUMN, *names]
        if fieldnames is None:
            fieldnames = getattr(case_function, "fieldnames", None)
        if fieldnames is None and header is not None:
            fieldnames = [c for c in header if c not in fixed_cols and c != ERROR_COLUMN]
        discovered = None
        if fieldnames is None and cases:
            # ask the first case for the columns (it is then not run again)
            discovered = _run_chunk(case_function, [(0, ids[0], cases[0])])[0]
            if discovered[2] is None:
                raise StudyError(f"cannot tell the result columns, the first case failed: "
                                 f"{discovered[3]} (give fieldnames)", field="fieldnames")
            fieldnames = list(discovered[2])
        fieldnames = list(fieldnames or [])
        clash = [f for f in fieldnames if f in fixed_cols or f == ERROR_COLUMN]
        if clash:
            raise StudyError(f"result column {clash[0]!r} is also a case value or a column of "
                             f"the runner", field="fieldnames")
        columns = fixed_cols + fieldnames + [ERROR_COLUMN]
        fp = _sha256(json.dumps({"columns": columns, "cases": ids, "extra": fingerprint},
                                sort_keys=True).encode())
        manifest_path = out / MANIFEST
        old_manifest = None
        if manifest_path.exists():
            try:
                old_manifest = json.loads(manifest_path.read_text(encoding="utf-8"))
            except (OSError, ValueError):
                old_manifest = None
        refuse = (f"{out} holds the results of another study (its cases, columns or patch "
                  f"differ); use another --out or remove the folder")
        if header is not None and header != columns:
            raise StudyError(refuse, file=str(out))
        if header is not None and isinstance(old_manifest, dict) and \
                old_manifest.get("fingerprint") not in (None, fp):
            raise StudyError(refuse, file=str(out))
        done, done_cells = {}, {}  # case id -> parsed row, and its cells as written
        for n, cells in old_rows:
            row = _parse_row(columns, cells)
            cid = row[CASE_COLUMN]
            if cid not in first_at:
                raise StudyError(f"row of case {cid}, which is not a case of this study; "
                                 f"{refuse}", file=str(results_path), line=n)
            done[cid], done_cells[cid] = row, cells  # a later row of a case wins
        if retry_failed:
            done = {k: r for k, r in done.items() if not r.get(ERROR_COLUMN)}
        resumed = len(done)

        for name, data in (files or {}).items():
            _atomic_write(out / name, data)
        started = time.strftime("%Y-%m-%dT%H:%M:%S%z")
        meta = {"analogsim_results": 1, "fingerprint": fp, "columns": columns,
                "cases": len(cases), "started": started, "backend": _backend_text(jobs, dask)}
        try:
            from . import __version__
            meta["analogsim_version"] = __version__
        except ImportError:
            pass
        meta.update(manifest or {})

        def write_manifest(complete, failed):
            meta.update(done=len(done), failed=failed, complete=complete,
                        updated=time.strftime("%Y-%m-%dT%H:%M:%S%z"),
                        elapsed_s=round(time.monotonic() - t0, 3))
            _atomic_write(manifest_path, (json.dumps(meta, indent=2) + "\n").encode())

        write_manifest(False, sum(1 for r in done.values() if r.get(ERROR_COLUMN)))
        if header is None:
            with open(results_path, "w", encoding="utf-8", newline="") as fh:
                fh.write(_csv_line(columns))
                fh.flush()
                os.fsync(fh.fileno())

        pending = [(i, cid, cases[i]) for i, cid in enumerate(ids) if cid not in done]
        bar = Progress(len(cases), len(done), label=label, enabled=bool(progress))
        ran = 0
        allowed = set(fieldnames)
        fh = open(results_path, "a", encoding="utf-8", newline="")

        def on_chunk(results):
            nonlocal ran
            for index, cid, row, error in results:
                row = row or {}
                extra = [k for k in row if k not in allowed]
                if extra:
                    raise StudyError(f"the case function returned column {extra[0]!r}, which "
                                     f"is not one of the result columns "
                                     f"({', '.join(fieldnames)})", field="fieldnames")
                record = {CASE_COLUMN: cid, INDEX_COLUMN: index, **cases[index], **row,
                          ERROR_COLUMN: error}
                cells = [_format_value(record.get(c)) for c in columns]
                fh.write(_csv_line(cells))
                fh.flush()
                os.fsync(fh.fileno())
                done[cid], done_cells[cid] = _parse_row(columns, cells), cells
                ran += 1
                bar.update(1, failed=1 if error else 0)
            if budget.wall_clock is not None and len(done) < len(cases):
                budget.check_study_wall_clock(len(done), len(cases))

        try:
            if discovered is not None and ids[0] not in done:
                pending = [p for p in pending if p[1] != ids[0]]
                on_chunk([discovered])
            if pending:
                with budget.guard(lambda: budget.study_spent(len(done), len(cases))):
                    used = _execute(pending, case_function, jobs, dask, chunk_size, on_chunk)
        except BaseException:
            fh.close()
            bar.close()
            try:
                write_manifest(False, sum(1 for r in done.values() if r.get(ERROR_COLUMN)))
            except OSError:
                pass
            raise
        fh.close()
        bar.close()
        rows = [done[cid] for cid in ids]
        # every case has its row: rewrite the file in case order, one row per case
        body = _csv_line(columns) + "".join(_csv_line(done_cells[cid]) for cid in ids)
        _atomic_write(results_path, body.encode("utf-8"))
        failed = sum(1 for r in rows if r.get(ERROR_COLUMN))
        write_manifest(True, failed)
    return StudyReport(out_dir=out, columns=columns, rows=rows, cases=len(cases),
                       resumed=resumed, ran=ran, failed=failed,
                       elapsed=time.monotonic() - t0,
                       backend=_backend_text(jobs, dask, used or None))


def run_study(study, out_dir, jobs=1, dask=None, case_function=None, *, progress=True,
              retry_failed=False, chunk_size=None, sample=None, budget=None) -> StudyReport:
    """Run a study (a ``Study`` or a study file) into ``out_dir``; see ``run_cases``.

    ``case_function``: default ``study.case_function()`` (a ``PatchCase``, or the mooring
    study's). ``sample``: run only a deterministic sample of that many cases
    (``sample_cases``)."""
    if not isinstance(study, Study):
        study = load_study(study, budget)
    default = case_function is None
    if default:
        case_function = study.case_function(limits=budget.limits if budget else None)
    who = "" if default else f"{type(case_function).__module__}." \
        f"{getattr(case_function, '__qualname__', type(case_function).__qualname__)}"
    cases = study.cases()
    if sample is not None:
        cases = sample_cases(cases, sample)
    if study.mooring:
        manifest = {"study": study.file, "title": study.title, "mooring": study.mooring,
                    "design": study.design, "vary": list(study.vary), "set": study.fixed}
    else:
        manifest = {"study": study.file, "title": study.title, "patch": study.patch_file,
                    "patch_sha256": _sha256(study.patch_text), "design": study.design,
                    "vary": list(study.vary), "outputs": study.outputs}
    if sample is not None:
        manifest["sample"] = {"requested": int(sample), "of": study.count, "seed": 0}
    return run_cases(
        cases, case_function, out_dir, jobs=jobs, dask=dask,
        fieldnames=getattr(case_function, "fieldnames", None), chunk_size=chunk_size,
        progress=progress, fingerprint=study.fingerprint() + who, retry_failed=retry_failed,
        files={STUDY_COPY: study.text}, manifest=manifest, label=Path(study.file).stem,
        budget=budget)


# =============================================================================================
# Command line: analogsim sweep STUDY.yaml [--out DIR] [--jobs N] [--dask ADDRESS|local]
# =============================================================================================
def _jobs(text):
    import argparse
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"expected at least 1, got {n}")
    return n


def add_sweep_parser(subparsers):
    sp = subparsers.add_parser(
        "sweep", help="run a study: one patch over many parameter values",
        description="Run every case of a study file; rows go to OUT/results.csv as cases "
                    "finish, and the same command resumes an interrupted study.")
    sp.add_argument("study", help="study file (YAML, docs/sweep-format.md)")
    sp.add_argument("--out", metavar="DIR",
                    help="folder for results.csv, study.yaml and manifest.json "
                         "(default runs/STUDY-NAME)")
    sp.add_argument("--jobs", type=_jobs, default=1, metavar="N",
                    help="run the cases on N processes (with --dask local: N workers)")
    sp.add_argument("--dask", metavar="ADDRESS|local",
                    help="run the cases on the dask.distributed scheduler at ADDRESS, or on a "
                         "LocalCluster started for the study")
    sp.add_argument("--retry-failed", action="store_true",
                    help="run again the cases whose rows hold an error")
    sp.add_argument("--sample", type=_jobs, metavar="N",
                    help="run a deterministic sample of N of the study's cases (seeded: the "
                         "same N gives the same cases)")
    from .budget import add_budget_options
    add_budget_options(sp)
    sp.set_defaults(func=cmd_sweep)
    return sp


def cmd_sweep(args):
    from .budget import Budget
    budget = Budget.from_args(args)
    study = load_study(args.study, budget)
    out = Path(args.out) if args.out else Path("runs") / Path(args.study).stem
    sample = getattr(args, "sample", None)
    print(f"{study.title}: {study.count} cases ({study.design}: "
          f"{' x '.join(f'{n} {len(v)}' for n, v in study.vary.items())}) of "
          f"{study.patch_file}" + (f"; a sample of {min(sample, study.count)}" if sample else ""),
          flush=True)
    try:
        report = run_study(study, out, jobs=args.jobs, dask=args.dask,
                           retry_failed=args.retry_failed, sample=sample, budget=budget)
    except KeyboardInterrupt:
        print(f"analogsim: interrupted; the finished cases are in {out / RESULTS}: run the "
              f"same command to resume", file=sys.stderr)
        return 130
    print(f"{report.cases} cases: {report.resumed} from an earlier run, {report.ran} run now "
          f"({report.backend}), {report.failed} failed; {report.elapsed:.3g} s")
    print(f"results: {report.results_csv}")
    if report.failed:
        first = report.failures()[0]
        values = ", ".join(f"{k}={first[k]}" for k in study.vary)
        print(f"{report.failed} case(s) failed; the first ({values}): {first[ERROR_COLUMN]}",
              file=sys.stderr)
        return 1
    return 0

"""One loaded, compiled Figure 29 program per case family, each case's numbers set on it.

Every number of a generated Phase II patch is a named parameter (``phase2.patch_document``):
the patches of one case family (segments, start) differ only in values, never in components
or wires. Writing, loading and compiling a patch per case (YAML text, schema, template
expansion, code generation) costs more than running it. Here the first case of a family is
loaded and compiled once (:class:`SharedPrograms`); for every further case the values of its
patch document are evaluated with the expressions the loader evaluates (``=name``, template
columns, ``{...}`` names: :func:`document_values`) and set on the loaded components
(``Component.set_param``, checked as the loader checks a value), on the run section and on the
recorders (:func:`apply_document`). The compiled program (``engine.compiled.FastProgram``)
then changes only numbers: every setting, input gains included, is a parameter of the
generated code, so the whole study is one structure; the new parameter values are read off the
components' expression nodes (no code generated or compiled again), and the matrix form is
refilled from the last one (``VectorPath.build(..., like=...)``: the components whose settings
are unchanged are not probed again, the layout and the levels' code are kept).

The result is the run of the case's own patch: ``tests/mooring/test_phase2_shared.py`` compares
every component setting with a freshly loaded patch, and the multiplicity rows with the
one-patch-per-case path.
"""
from __future__ import annotations

import functools
import math
import re
from dataclasses import replace

from ..patch import (COMPONENT_META_KEYS, RESERVED_NAMES, evaluate_expression, is_expression,
                     substitute)


def _value(raw, scope):
    """``raw`` with every ``=expr`` inside it evaluated in ``scope`` (lists, mappings). A plain
    ``=name`` of a finite float or an int is that number (what the loader's evaluator returns
    for it, without its parse); anything else goes through the loader's evaluator."""
    if is_expression(raw):
        name = _plain_name(raw)
        if name is not None:
            v = scope.get(name)
            if (type(v) is float and math.isfinite(v)) or (type(v) is int and abs(v) < 2 ** 63):
                return v
        return evaluate_expression(raw, scope)
    if isinstance(raw, dict):
        return {k: _value(v, scope) for k, v in raw.items()}
    if isinstance(raw, list):
        return [_value(v, scope) for v in raw]
    return raw


_NAME = re.compile(r"=\s*([A-Za-z_]\w*)\s*")


@functools.lru_cache(maxsize=8192)
def _plain_name(raw):
    """The name of an expression ``=name`` (not a reserved name such as ``pi``), else None."""
    m = _NAME.fullmatch(raw.strip())
    return m.group(1) if m and m.group(1) not in RESERVED_NAMES else None


def _fields(entry):
    return {k: v for k, v in entry.items() if k not in COMPONENT_META_KEYS}


def _member_scope(local, par):
    """The names a template instance's member sees: its columns (``local``, evaluated) over the
    document's parameters."""
    scope = dict(par)
    scope.update((p, _value(v, par)) for p, v in local.items())
    return scope


def document_layout(doc) -> list:
    """The components of a patch document, template instances expanded, their values left
    unevaluated (:func:`document_values` evaluates them): groups (raw template columns of one
    instance member, or None for the document's own components; [(name, raw fields)]).
    Component names are the structure of a case family: worked out with this document's
    parameters, they hold for every patch of the family (the ``{10*n:03d}`` names are of the
    instances' literal columns)."""
    par = dict(doc.get("parameters") or {})
    own = doc.get("components") or {}
    out = [(None, [(name, _fields(entry)) for name, entry in own.items()])]
    templates = doc.get("templates") or {}
    for inst in doc.get("instances") or []:
        template = templates[inst["template"]]
        declared = template.get("parameters") or {}
        declared = dict(declared) if isinstance(declared, dict) else {p: None for p in declared}
        raws = {p: inst.get(p, default) for p, default in declared.items()}
        count = max((len(v) for v in raws.values() if isinstance(v, list)), default=1)
        for j in range(count):
            local = {p: (v[j] if isinstance(v, list) else v) for p, v in raws.items()}
            scope = _member_scope(local, par)
            out.append((local, [(substitute(raw_name, scope), _fields(entry))
                                for raw_name, entry in (template.get("components") or {}).items()]))
    return out


def document_values(doc, layout=None) -> dict:
    """The values a patch document gives its components, run and recorders, evaluated as the
    patch loader evaluates them: ``{"parameters", "components": {name: {field: value}},
    "run": {field: value}, "beta", "recorders": {...}, "title"}``. Components of template
    instances are named and valued from the instance's columns (``{10*n:03d}`` names).
    ``layout``: :func:`document_layout` of a document of the same family (default: this
    one's)."""
    par = dict(doc.get("parameters") or {})
    comps = {}
    for local, entries in layout if layout is not None else document_layout(doc):
        scope = par if local is None else _member_scope(local, par)
        for name, fields in entries:
            comps[name] = {k: _value(v, scope) for k, v in fields.items()}
    rec = doc.get("recorders") or {}
    charts = rec.get("stripchart") or []
    charts = [charts] if isinstance(charts, dict) else charts
    return {"parameters": par, "components": comps,
            "run": {k: _value(v, par) for k, v in (doc.get("run") or {}).items()},
            "beta": _value((doc.get("problem_time") or {}).get("beta", 1.0), par),
            "recorders": {"stripchart": [[_value(ch, par) for ch in c["channels"]]
                                         for c in charts],
                          "xy": [_value(pen, par) for pen in rec.get("xy") or []]},
            "title": doc.get("title")}


def _skeleton(doc):
    """A document without the numbers of its case: equal for two patches of one family."""
    return {k: v for k, v in doc.items() if k not in ("parameters", "title")}


#: run-section fields a case sets (the modes, method and rep-op are the family's)
RUN_FIELDS = ("duration", "step", "record_interval")


def apply_document(patch, doc, layout=None):
    """Set the values of patch document ``doc`` (of the loaded ``patch``'s family) on
    ``patch``; a component setting is changed only where it differs. -> settings changed.
    ``layout``: :func:`document_layout` of the family (default: worked out from ``doc``)."""
    vals = document_values(doc, layout)
    changed = 0
    for name, fields in vals["components"].items():
        comp = patch.components[name]
        for key, value in fields.items():
            if key not in comp.PARAMS:
                continue
            if comp.params.get(key) != comp.PARAMS[key].check(value, component=name,
                                                               field_name=key):
                comp.set_param(key, value)
                changed += 1
    patch.parameters = dict(vals["parameters"])
    patch.beta = float(vals["beta"])
    patch.title = vals["title"] or patch.title
    patch.run = replace(patch.run, **{k: float(vals["run"][k]) for k in RUN_FIELDS
                                      if k in vals["run"]})
    for chart, channels in zip(patch.recorders.get("stripchart") or [],
                               vals["recorders"]["stripchart"]):
        for entry, ch in zip(chart["channels"], channels):
            entry["scale"] = None if ch.get("scale") is None else float(ch["scale"])
    for entry, pen in zip(patch.recorders.get("xy") or [], vals["recorders"]["xy"]):
        for key in ("x_scale", "y_scale"):
            entry[key] = None if pen.get(key) is None else float(pen[key])
        if "phase_marks" in pen:
            entry["phase_marks"] = pen["phase_marks"]
    return changed


class SharedPrograms:
    """The loaded patch and compiled program of each case family seen (keyed by segments,
    start and console), reused for every case of the family with its values set on it."""

    def __init__(self):
        self._programs = {}

    def program(self, dsg, document):
        """(patch, FastProgram) carrying the design ``dsg`` (its ``document``:
        ``phase2.patch_document(dsg)``)."""
        from ..engine import compile_fast
        from . import phase2
        key = (dsg.N, dsg.ic, str(document.get("machine")))
        got = self._programs.get(key)
        if got is None:
            from ..scaling import builder
            patch = phase2.load_design_patch(dsg, builder.document_text(
                document, [], digits=phase2.PATCH_DIGITS))
            got = self._programs[key] = (patch, compile_fast(patch), _skeleton(document),
                                         document_layout(document))
        else:
            skeleton = _skeleton(document)
            if skeleton != got[2]:              # not the family's structure: lay it out anew
                got = self._programs[key] = got[:2] + (skeleton, document_layout(document))
            apply_document(got[0], document, got[3])
        return got[:2]

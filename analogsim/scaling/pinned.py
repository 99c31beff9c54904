"""What the programmer pins on the patch sheet, applied to the patch ``analogsim scale`` builds.

A problem file may fix what a programmer writes on the sheet before the patch is drawn up
(docs/scaling.md, "Pinned on the sheet"): a variable's scale factor (``variables.x.scale``) and
the machine number of its amplifier (``variables.x.amplifier``), and under ``sheet:`` the
patch's title and header notes, beta and the time-scale switch, the machine numbers of the
other units (``numbers``: generated number -> the sheet's), the problem parameters carried into
the patch (``parameters``), the settings written as expressions of them (``settings``), the
recorders and the run section.

Nothing pinned is taken on trust: every pinned setting must equal the one the scaler computes
(a pot within its four-digit dial, any other field within 1e-9), at the problem's parameters
and again with each carried parameter nudged, so an expression that is right only at the
nominal value is refused. A coefficient that depends on a carried parameter is realised on a
pot even where its weight is exactly 1 or 10, so that the parameter has a dial to act on.
"""
from __future__ import annotations

import re

from ..patch import ExprError, evaluate_expression
from .builder import PREFIX
from .factors import POT_DIGITS, ScalingError
from .problem import Quotient

#: the relative nudge of a carried parameter when pinned settings are checked
NUDGE = 0.99
#: a pinned pot may differ from the computed setting by half its last digit
POT_TOLERANCE = 0.5 * 10.0 ** -POT_DIGITS + 1e-12
FIELD_TOLERANCE = 1e-9


def pinned_scales(problem):
    return {v.name: v.scale for v in problem.variables.values() if v.scale is not None}


def beta(problem):
    b = _value(problem.sheet["beta"], problem.parameters, None, "sheet.beta")
    if not b > 0:
        raise ScalingError(f"beta must be positive, got {b:g}", field="sheet.beta")
    return b


def carried(problem):
    return list(problem.sheet.get("parameters", []))


def nudged(problem, name):
    """The problem with parameter ``name`` nudged (a fresh Problem from its document)."""
    from .problem import _build
    doc = dict(problem.document)
    params = dict(doc.get("parameters") or {})
    value = problem.parameters[name]
    params[name] = value * NUDGE if value else 1.0 - NUDGE
    doc["parameters"] = params
    return _build(doc, problem.file)


def _polys(v):
    if isinstance(v.rhs, Quotient):
        return {"numerator": v.rhs.numerator, "denominator": v.rhs.denominator}
    return {"": v.rhs}


def parameter_terms(problem, variants):
    """(variable, monomial) of every term whose coefficient changes in one of ``variants``."""
    out = set()
    for other in variants:
        for name, v in problem.variables.items():
            for part, poly in _polys(v).items():
                alt = _polys(other.variables[name])[part]
                for m in set(poly) | set(alt):
                    if poly.get(m, 0.0) != alt.get(m, 0.0):
                        out.add((name, m))
    return out


_NUMBER = re.compile(r"\b[A-Z]+[0-9]+\b")


def renamer(mapping):
    """signal or text -> the same under the sheet's numbers."""
    def ren(text):
        return _NUMBER.sub(lambda m: mapping.get(m.group(0), m.group(0)), str(text))
    return ren


def numbers(problem, doc, var_amps):
    """generated number -> the sheet's, checked: every key exists, no two units collide."""
    sheet = problem.sheet
    mapping = dict(sheet.get("numbers", {}))
    for v in problem.variables.values():
        if v.amplifier:
            mapping[var_amps[v.name]] = v.amplifier
    comps = doc["components"]
    for old in mapping:
        if old not in comps:
            raise ScalingError(f"{old} is not a unit of the generated patch (it has "
                               f"{', '.join(comps)})", component=old, field="sheet.numbers")
    final = [mapping.get(n, n) for n in comps]
    for n in final:
        if final.count(n) > 1:
            raise ScalingError(f"two units would be numbered {n}", component=n,
                               field="sheet.numbers")
    return mapping


def _value(raw, params, name, fld):
    try:
        return float(evaluate_expression(raw, params))
    except ExprError as exc:
        raise ScalingError(f"{exc} in {raw!r}", component=name, field=fld) from None


def _pinned_fields(settings):
    for name, spec in settings.items():
        fields = spec if isinstance(spec, dict) else {"setting": spec}
        for fld, raw in fields.items():
            yield name, fld, raw


def check_settings(problem, comps, where=""):
    """Every pinned setting equals the generated one (``comps``: final numbers)."""
    params = problem.parameters
    for name, fld, raw in _pinned_fields(problem.sheet.get("settings", {})):
        if name not in comps:
            raise ScalingError(f"no unit {name} in the generated patch",
                               component=name, field="sheet.settings")
        got = comps[name].get(fld)
        if not isinstance(got, (int, float)):
            raise ScalingError(f"the generated {comps[name]['type']} has no numeric {fld} "
                               f"(it is {got!r})", component=name, field="sheet.settings")
        want = _value(raw, params, name, f"sheet.settings.{name}")
        tol = POT_TOLERANCE if fld == "setting" else FIELD_TOLERANCE * max(1.0, abs(got))
        if abs(want - got) > tol:
            raise ScalingError(f"{fld} {raw!r} is {want:.6g}{where} but the scaling gives "
                               f"{got:.6g}", component=name, field=f"sheet.settings.{name}")


def renumbered(problem, doc, mapping, pin=True):
    """The patch document under the sheet's numbers, with its settings, title, recorders and
    run; the cords written as the sheet writes them (``SOURCE -> DESTINATION``)."""
    ren = renamer(mapping)
    sheet = problem.sheet
    out = {k: v for k, v in doc.items() if k not in ("components", "wires", "recorders", "run")}
    out["title"] = sheet.get("title") or problem.title
    if carried(problem):
        raw = problem.document.get("parameters") or {}
        out["parameters"] = {n: raw[n] for n in carried(problem)}
    comps = {}
    for name, entry in doc["components"].items():
        entry = dict(entry)
        if isinstance(entry.get("note"), str):
            entry["note"] = ren(entry["note"])
        comps[ren(name)] = entry
    for name, fld, raw in _pinned_fields(sheet.get("settings", {}) if pin else {}):
        comps[name][fld] = raw
    out["components"] = dict(sorted(comps.items(), key=_machine_order))
    out["wires"] = [f"{ren(w['from'])} -> {ren(w['to'])}" for w in doc["wires"]]
    recorders = sheet.get("recorders")
    if recorders is None and "recorders" in doc:
        recorders = _rename_all(doc["recorders"], ren)
    if recorders is not None:
        out["recorders"] = recorders
    out["run"] = dict(doc["run"], **(sheet.get("run") or {}))
    return out


def _machine_order(item):
    """Integrators, the other amplifiers, the other units, pots last, as a sheet lists them."""
    name, entry = item
    kind = entry.get("type")
    kinds = [k for k in PREFIX if k not in ("integrator", "summer", "inverter", "highgain")]
    rank = (0 if kind == "integrator" else 1 if kind in ("summer", "inverter", "highgain")
            else len(kinds) + 2 if kind == "pot" else 2 + kinds.index(kind) if kind in kinds
            else len(kinds) + 1)
    return (rank, name)


def _rename_all(obj, ren):
    if isinstance(obj, dict):
        return {k: (ren(v) if k in ("signal", "x", "y") and isinstance(v, str)
                    else _rename_all(v, ren)) for k, v in obj.items()}
    if isinstance(obj, list):
        return [ren(v) if isinstance(v, str) else _rename_all(v, ren) for v in obj]
    return obj


def has_sheet(problem):
    return bool(problem.sheet) or any(v.amplifier for v in problem.variables.values())

""""Save patch": the dialled pot settings written back to a patch file.

The patch sheet is kept as written (layout, comments, expressions elsewhere): only the value
after ``setting:`` of each changed pot is replaced, on the pot's own line in ``components:``
(flow form ``P03: {type: pot, setting: 0.625}`` or block form with ``setting:`` below it). A
pot made by a template has no line of its own; then, or if the edited text does not load back
with exactly the dialled settings, the patch is written as a clean YAML dump of the loaded
patch (components with their settings, wires, recorders, run), checked the same way.

The file is written whole or not at all (a temporary file in the same folder, then renamed),
never over something that is not a regular file.
"""
from __future__ import annotations

import re
from pathlib import Path

import yaml

from ..errors import PatchError
from ..patch import load_patch_text
from ..recorders import atomic_write

_SETTING = re.compile(r"(\bsetting\s*:\s*)(\"[^\"]*\"|'[^']*'|[^,}\s#]+)")
_KEY = re.compile(r"^(\s*)[\"']?([A-Za-z0-9_{}*+\-: ]+?)[\"']?\s*:")


def default_target(path):
    """Where "save patch" writes when the user names no file: beside the original."""
    p = Path(path)
    return p.with_name(f"{p.stem}-console{p.suffix or '.yaml'}")


def save_patch(patch, settings, target, *, original=None, time_scale=None):
    """Write ``patch``'s file with the pot ``settings`` (name -> value) into ``target``;
    ``original``: the settings as loaded (only the pots turned since are edited). Returns
    "edited" (the sheet kept) or "dumped" (a clean dump)."""
    target = Path(target)
    if target.exists() and not target.is_file():
        raise PatchError("not a regular file; choose another name", file=str(target),
                         field="save")
    if not target.parent.is_dir():
        raise PatchError("no such folder", file=str(target.parent), field="save")
    try:
        text = Path(patch.file).read_text()
    except OSError as exc:
        raise PatchError(f"cannot read the patch file: {exc.strerror or exc}",
                         file=str(patch.file)) from None
    if time_scale is not None:
        text = _set_top(text, "time_scale", time_scale)
    turned = {n: v for n, v in settings.items()
              if original is None or float(original.get(n, -1.0)) != float(v)}
    edited = _edit(text, patch, turned)
    how = "edited"
    if edited is None or not _reproduces(edited, target, patch, settings, time_scale):
        edited, how = dump(patch, settings, time_scale), "dumped"
        if not _reproduces(edited, target, patch, settings, time_scale):
            raise PatchError("the dialled settings could not be written as a patch that loads "
                             "back the same", file=str(target), field="save")
    with atomic_write(target) as fh:
        fh.write(edited)
    return how


def _num(v):
    return repr(float(v))


def _edit(text, patch, settings):
    lines = text.splitlines(keepends=True)
    for name, value in settings.items():
        line = patch.lines.get(name)
        if not line or patch.origins.get(name):
            return None  # a template's pot: no line of its own
        i = line - 1
        if i >= len(lines) or name not in lines[i]:
            return None
        head = _KEY.match(lines[i])
        indent = len(head.group(1)) if head else 0
        for j in range(i, len(lines)):
            if j > i:
                stripped = lines[j].strip()
                if stripped and not stripped.startswith("#") and \
                        len(lines[j]) - len(lines[j].lstrip()) <= indent:
                    return None  # the next entry: no setting found
            code, hash_, comment = _split_comment(lines[j])
            new, n = _SETTING.subn(lambda m: m.group(1) + _num(value).ljust(len(m.group(2))),
                                   code, count=1)
            if n:
                lines[j] = new + hash_ + comment
                break
        else:
            return None
    return "".join(lines)


def _split_comment(line):
    """(code, "#", comment) of a YAML line; a # inside quotes is not a comment."""
    quote = None
    for k, ch in enumerate(line):
        if quote:
            if ch == quote:
                quote = None
        elif ch in "\"'":
            quote = ch
        elif ch == "#" and (k == 0 or line[k - 1].isspace()):
            return line[:k], "#", line[k + 1:]
    return line, "", ""


def _set_top(text, key, value):
    pat = re.compile(rf"(?m)^({re.escape(key)}\s*:\s*)([^#\n]*?)(\s*(#.*)?)$")
    if pat.search(text):
        return pat.sub(lambda m: m.group(1) + f"{float(value):g}" + m.group(3), text, count=1)
    return text.rstrip("\n") + f"\n{key}: {float(value):g}\n"


def dump(patch, settings, time_scale=None):
    """The loaded patch as plain YAML data, with ``settings`` on its pots."""
    comps = {}
    for name, comp in patch.components.items():
        if name == "REF":
            continue
        entry = {"type": comp.type_name}
        for key, value in comp.params.items():
            if value is None:
                continue
            entry[key] = _plain(value)
        if name in settings:
            entry["setting"] = float(settings[name])
        note = patch.notes.get(name)
        if note:
            entry["note"] = note
        comps[name] = entry
    wires = [f"{_end(w.src, w.src_port)} -> {_end(w.dst, w.dst_port)}" for w in patch.wires]
    # parameters, recorders and run as the sheet gives them (never made by templates)
    sheet = yaml.safe_load(Path(patch.file).read_text()) or {}
    doc = {"analogsim": 1, "title": patch.title, "machine": patch.machine.name,
           "time_scale": float(time_scale if time_scale is not None else patch.time_scale),
           "problem_time": {"beta": patch.beta, "unit": patch.problem_time_unit}}
    if sheet.get("parameters"):
        doc["parameters"] = sheet["parameters"]
    doc.update({"components": comps, "wires": wires})
    for key in ("recorders", "run"):
        if key in sheet:
            doc[key] = sheet[key]
    head = (f"# written by analogsim console from {Path(patch.file).name}: the loaded patch "
            f"(templates expanded) with the dialled pot settings\n")
    return head + yaml.safe_dump(doc, sort_keys=False, default_flow_style=None, width=100)


def _end(comp, port):
    if comp == "REF":
        return "+REF" if port == "pos" else "-REF"
    return f"{comp}.{port}"


def _plain(v):
    if isinstance(v, dict):
        return {str(k): _plain(x) for k, x in v.items() if x is not None}
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    if hasattr(v, "item"):
        return v.item()
    return v


def _reproduces(text, target, patch, settings, time_scale):
    """The text loads (as if it were ``target``) with exactly the dialled settings."""
    try:
        new = load_patch_text(text, file=str(target), base_dir=Path(patch.file).parent)
    except Exception:  # noqa: BLE001  (any failure: try the other form)
        return False
    if time_scale is not None and float(new.time_scale) != float(time_scale):
        return False
    if set(new.components) != set(patch.components):
        return False
    for name, comp in patch.components.items():
        want = settings.get(name, comp.params.get("setting")) if comp.type_name == "pot" else None
        if want is not None and float(new.components[name].params["setting"]) != float(want):
            return False
    return True

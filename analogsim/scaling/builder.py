"""The patch builder: a patch assembled as Python dicts and lists, dumped with yaml.safe_dump.

Components get the machine's own numbers per kind (I01.., A01.., P01.., SM1.., SR1..), wires
are ``{from, to}`` mappings, and the result is an ordinary patch document that
``analogsim.patch.load_patch_text`` reads. No text is pasted together: ``document()`` is the
patch as data, ``text()`` its YAML.
"""
from __future__ import annotations

import math

import yaml


#: Machine numbering prefix and digits per component type.
PREFIX = {"integrator": ("I", 2), "summer": ("A", 2), "inverter": ("A", 2),
          "highgain": ("A", 2), "pot": ("P", 2), "servo_multiplier": ("SM", 1),
          "resolver": ("SR", 1), "sine_cosine": ("SC", 1), "squarer": ("Q", 2),
          "function_generator": ("F", 2), "ramp": ("R", 1), "step": ("S", 1),
          "limiter": ("L", 2), "comparator": ("C", 2)}
#: Numbered inputs of a summing amplifier or integrator.
AMPLIFIER_INPUTS = 6


def number(v, digits=12):
    """A number as the patch file carries it: whole numbers as int, others to ``digits``
    significant digits (no binary tails)."""
    if isinstance(v, bool):
        return v
    if isinstance(v, int):
        return v
    v = float(v)
    if v == int(v) and abs(v) < 1e15:
        return int(v)
    return float(f"{v:.{digits}g}")


class Cords(list):
    """A patch's cords, written one a line as on the sheet (``- I01 -> P01.in``)."""


def _numbers(obj, digits=12):
    if isinstance(obj, dict):
        return {k: _numbers(v, digits) for k, v in obj.items()}
    if isinstance(obj, Cords):
        return Cords(obj)
    if isinstance(obj, (list, tuple)):
        return [_numbers(v, digits) for v in obj]
    if isinstance(obj, (int, float)) and not isinstance(obj, bool):
        return number(obj, digits)
    if hasattr(obj, "item"):  # numpy scalars
        return number(obj.item(), digits)
    return obj


class PatchBuilder:
    """One patch under construction."""

    def __init__(self, title, machine="pace-231r", time_scale=1, beta=1.0, unit="s"):
        self.title = title
        self.machine = machine
        self.time_scale = int(time_scale)
        self.beta = float(beta)
        self.unit = unit
        self.parameters = {}
        self.components = {}
        self.wires = []
        self.recorders = {}
        self.run = {}
        self._count = {}
        self._used_inputs = {}

    # ----- components and cords -----
    def add(self, type_, note=None, name=None, **settings):
        if name is None:
            prefix, digits = PREFIX[type_]
            k = self._count.get(prefix, 0) + 1
            self._count[prefix] = k
            name = f"{prefix}{k:0{digits}d}"
        entry = {"type": type_}
        entry.update({k: v for k, v in settings.items() if v is not None})
        if note:
            entry["note"] = note
        self.components[name] = entry
        return name

    def wire(self, source, destination):
        self.wires.append({"from": source, "to": destination})

    def free_input(self, amp, what):
        """The next numbered input of a summer, integrator or high-gain amplifier."""
        k = self._used_inputs.get(amp, 0) + 1
        if k > AMPLIFIER_INPUTS:
            from .factors import ScalingError
            raise ScalingError(f"{what}: amplifier {amp} would need more than "
                               f"{AMPLIFIER_INPUTS} inputs (split the equation with an "
                               f"algebraic variable)")
        self._used_inputs[amp] = k
        return f"in{k}"

    def set_gain(self, amp, port, gain):
        if gain != 1:
            self.components[amp].setdefault("gains", {})[port] = int(gain)

    # ----- the document -----
    def document(self):
        doc = {"analogsim": 1, "title": self.title, "machine": self.machine,
               "time_scale": self.time_scale,
               "problem_time": {"beta": self.beta, "unit": self.unit}}
        if self.parameters:
            doc["parameters"] = dict(self.parameters)
        doc["components"] = self.components
        doc["wires"] = self.wires
        if self.recorders:
            doc["recorders"] = self.recorders
        doc["run"] = self.run
        return _numbers(doc)

    def text(self, header=None):
        return document_text(self.document(), header)


def document_text(doc, header=None, digits=12, sheet=False):
    """A patch document as YAML text (numbers to ``digits`` significant digits), after
    ``header`` lines as comments (the sheet's margin); ``sheet``: lists indented under their
    key and cords one a line, as a hand-written patch sheet has them."""
    if sheet:
        body = _sheet_text(_numbers(doc, digits))
    else:
        body = dump(_numbers(doc, digits))
    if header:
        return "".join(f"# {h}\n" if h else "#\n" for h in header) + body
    return body


def _sheet_text(doc):
    """The document as a patch sheet: each component's note a comment at the end of its own
    line (a comment is not data; the fragments are each dumped by yaml)."""
    comps = doc.get("components", {})
    bare = {name: {k: v for k, v in entry.items() if k != "note"}
            for name, entry in comps.items()}
    head = dump({k: v for k, v in doc.items() if k not in ("components", "wires", "recorders",
                                                             "run")}, True)
    lines = ["components:"]
    for name, entry in bare.items():
        line = "  " + yaml.dump({name: entry}, Dumper=_SheetDumper, sort_keys=False,
                                default_flow_style=True, width=10 ** 6,
                                allow_unicode=True).strip()[1:-1]
        note = comps[name].get("note")
        lines.append(f"{line}  # {note}" if note else line)
    tail = dump({k: doc[k] for k in ("wires", "recorders", "run") if k in doc}, True)
    return head + "\n".join(lines) + "\n" + tail


class _SheetDumper(yaml.SafeDumper):
    """safe_dump's dumper with block sequences indented under their key."""

    def increase_indent(self, flow=False, indentless=False):
        return super().increase_indent(flow, False)


_SheetDumper.add_representer(Cords, lambda d, data: d.represent_sequence(
    "tag:yaml.org,2002:seq", list(data), flow_style=False))


#: The dumper of a document that is not a sheet: libyaml's emitter where PyYAML was built with
#: it (the same text as PyYAML's own, checked on every patch of the dynamic study, in a
#: quarter of the time), else PyYAML's.
_DUMPER = getattr(yaml, "CSafeDumper", yaml.SafeDumper)


def dump(doc, sheet=False):
    """YAML text of a document (insertion order kept, block style, short flow mappings)."""
    return yaml.dump(doc, Dumper=_SheetDumper if sheet else _DUMPER, sort_keys=False,
                     default_flow_style=None, width=100, allow_unicode=True)


def record_interval(duration, samples):
    """A record interval of about duration/samples machine seconds, from the series."""
    from .factors import nice_floor
    return nice_floor(duration / samples) if duration > 0 and math.isfinite(duration) else 0.01

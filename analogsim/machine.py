"""Machine descriptions: what a PACE 231-R console has, and whether a patch fits on it.

A description is data, not code (pyanalog's ``fpaa/*.yml`` style): a YAML file in
``analogsim/machines/`` (``pace-231r.yaml``, ``pace-231r-large.yaml``) or anywhere on disk,
giving the reference voltage, the amplifier input gains, the time scales, the cups on servo
shafts, the number of each resource (amplifiers, integrators, servo multipliers, resolvers,
pots, ...), the recording equipment and the console's component numbering.

Usage::

    machine = load_machine("pace-231r")          # or a path to a .yaml file
    ctx = machine.context(time_scale=10)         # MachineContext for the components
    rows = machine.inventory(patch)              # [InventoryRow(resource, used, available)]
    machine.check_fits(patch)                    # MachineError naming the resource

Counting rule: each component declares the resources it uses (``Component.resources``); an
integrator uses ``{amplifier: 1, integrator: 1}``, so the amplifier count of a description
includes its integrators. The built-in reference supply ``REF`` is never counted.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from . import defaults
from .component import MachineContext
from .errors import MachineError

#: Directory of the built-in descriptions.
MACHINES_DIR = Path(__file__).resolve().parent / "machines"

#: The description a patch uses when it names none.
DEFAULT_MACHINE = "pace-231r"

#: Name of the built-in reference supply component; it uses no inventory.
REFERENCE_NAME = "REF"

_TOP_KEYS = {
    "name", "title", "v_ref", "gains", "amplifier_inputs", "high_gain", "pot_digits",
    "time_scales", "servo_cups", "resolver_cups", "resources", "type_resources",
    "resource_aliases", "recorders", "id_prefixes", "extra",
}
_RECORDER_KEYS = {"oscillographs", "oscillograph_channels", "xy_plotters", "typewriters"}
_RECORDER_DEFAULTS = {"oscillographs": 2, "oscillograph_channels": 8, "xy_plotters": 1,
                      "typewriters": 1}


@dataclass
class InventoryRow:
    """One line of the inventory: how much of a resource a patch uses and the machine has."""

    resource: str
    used: int
    available: int
    users: tuple = ()  # component names (or recorder entries) that use it, in patch order

    @property
    def fits(self):
        return self.used <= self.available

    def __iter__(self):
        """``for resource, used, available in machine.inventory(patch)``."""
        return iter((self.resource, self.used, self.available))

    @property
    def spare(self):
        return self.available - self.used


@dataclass
class MachineDescription:
    """An analog computer as a patch sees it (one YAML description)."""

    name: str
    title: str = ""
    v_ref: float = defaults.V_REF
    gains: tuple = defaults.AMPLIFIER_GAINS
    amplifier_inputs: int = defaults.AMPLIFIER_INPUTS
    high_gain: float = defaults.HIGH_GAIN
    pot_digits: int = defaults.POT_DIGITS
    time_scales: tuple = (1.0, 10.0)
    servo_cups: int = defaults.SERVO_MULTIPLIER_CUPS
    resolver_cups: int = defaults.RESOLVER_SPARE_CUPS
    #: resource name -> how many the machine has.
    resources: dict = field(default_factory=dict)
    #: component type -> resources counted for it when its class declares them not.
    type_resources: dict = field(default_factory=dict)
    #: other spelling -> resource name.
    resource_aliases: dict = field(default_factory=dict)
    #: oscillographs, oscillograph_channels, xy_plotters, typewriters.
    recorders: dict = field(default_factory=lambda: dict(_RECORDER_DEFAULTS))
    #: component type -> name prefix (or tuple of prefixes) of the console's numbering.
    id_prefixes: dict = field(default_factory=dict)
    #: anything else, handed to components as ``MachineContext.extra``.
    extra: dict = field(default_factory=dict)
    #: the file it was read from (None when built in code).
    path: Path | None = None

    # -- derived views ------------------------------------------------------------------------
    @property
    def oscillographs(self) -> int:
        return int(self.recorders.get("oscillographs", _RECORDER_DEFAULTS["oscillographs"]))

    @property
    def oscillograph_channels(self) -> int:
        return int(self.recorders.get("oscillograph_channels",
                                      _RECORDER_DEFAULTS["oscillograph_channels"]))

    @property
    def xy_plotters(self) -> int:
        return int(self.recorders.get("xy_plotters", _RECORDER_DEFAULTS["xy_plotters"]))

    def has_time_scale(self, value) -> bool:
        try:
            return any(abs(float(value) - s) <= 1e-12 * max(1.0, s) for s in self.time_scales)
        except (TypeError, ValueError, OverflowError):
            return False

    def context(self, time_scale=None) -> MachineContext:
        """The MachineContext components are built with, for one setting of the time-scale
        switch (default: the first of ``time_scales``)."""
        if time_scale is None:
            time_scale = self.time_scales[0]
        if not self.has_time_scale(time_scale):
            allowed = ", ".join(f"{s:g}" for s in self.time_scales)
            raise MachineError(f"time scale {time_scale!r} is not one the {self.name} has "
                               f"({allowed})", field="time_scale")
        return MachineContext(
            v_ref=float(self.v_ref),
            gains=tuple(float(g) for g in self.gains),
            amplifier_inputs=int(self.amplifier_inputs),
            high_gain=float(self.high_gain),
            pot_digits=int(self.pot_digits),
            servo_cups=int(self.servo_cups),
            resolver_cups=int(self.resolver_cups),
            time_scales=tuple(float(s) for s in self.time_scales),
            time_scale=float(time_scale),
            extra=dict(self.extra),
        )

    def id_prefix(self, type_name) -> str | None:
        """The console's name prefix for a component type (``integrator`` -> ``I``)."""
        prefixes = self.id_prefix_list(type_name)
        return prefixes[0] if prefixes else None

    def id_prefix_list(self, type_name) -> tuple:
        """Every prefix the numbering accepts for a type (the first is the usual one)."""
        v = self.id_prefixes.get(type_name)
        if v is None:
            return ()
        return (v,) if isinstance(v, str) else tuple(v)

    def naming_warnings(self, components) -> list[str]:
        """Components whose names do not follow the console's numbering (prefix + digits)."""
        out = []
        for name, comp in _components_of(components).items():
            if name == REFERENCE_NAME:
                continue
            prefixes = self.id_prefix_list(getattr(comp, "type_name", ""))
            if not prefixes:
                continue
            if not any(name.startswith(p) and name[len(p):].isdigit() for p in prefixes):
                prefix = prefixes[0]
                out.append(f"component {name}: a {comp.type_name} on the {self.name} is "
                           f"numbered {prefix}<n> (e.g. {prefix}01)")
        return out

    # -- inventory ----------------------------------------------------------------------------
    def canonical_resource(self, resource: str) -> str:
        return self.resource_aliases.get(resource, resource)

    def usage(self, comp) -> dict:
        """Resources one component uses: its own declaration, with the description's
        ``type_resources`` filling in what the class does not declare."""
        used = {}
        for res, n in dict(getattr(comp, "resources", None) or {}).items():
            res = self.canonical_resource(str(res))
            used[res] = used.get(res, 0) + int(n)
        for res, n in self.type_resources.get(getattr(comp, "type_name", ""), {}).items():
            used.setdefault(self.canonical_resource(res), int(n))
        return {r: n for r, n in used.items() if n}

    def inventory(self, patch) -> list[InventoryRow]:
        """Per-resource used/available rows for a patch (or a mapping name -> component).

        Rows come in the description's order, then resources the machine does not have
        (available 0), then the oscillographs (one per strip chart) when a Patch with recorders
        is given. X-Y plots are not counted: with more plots than plotters the report recorded
        them in successive runs.
        """
        components = _components_of(patch)
        used: dict[str, int] = {}
        users: dict[str, list] = {}
        for name, comp in components.items():
            if name == REFERENCE_NAME or getattr(comp, "type_name", "") == "reference":
                continue  # the reference supply is built in
            for res, n in self.usage(comp).items():
                used[res] = used.get(res, 0) + n
                users.setdefault(res, []).append(name)
        rows = [InventoryRow(res, used.get(res, 0), int(avail), tuple(users.get(res, ())))
                for res, avail in self.resources.items()]
        for res in used:
            if res not in self.resources:
                rows.append(InventoryRow(res, used[res], 0, tuple(users[res])))
        recorders = getattr(patch, "recorders", None)
        if isinstance(recorders, dict):
            charts = list(recorders.get("stripchart") or [])
            if isinstance(charts, dict):
                charts = [charts]
            rows.append(InventoryRow("oscillograph", len(charts), self.oscillographs,
                                     tuple(f"stripchart[{i}]" for i in range(len(charts)))))
        return rows

    def check_fits(self, patch, suggest=True) -> list[InventoryRow]:
        """Return the inventory, or raise MachineError naming every resource exceeded.

        ``does not fit: uses 41 integrators, the pace-231r has 40; use --machine
        pace-231r-large`` (the hint when ``suggest`` and a built-in description fits).
        The error carries ``exceeded`` (the rows), ``resource`` (the first), ``machine`` and
        ``suggestion`` (a description name or None).
        """
        rows = self.inventory(patch)
        over = [r for r in rows if not r.fits]
        if over:
            parts = []
            for r in over:
                has = f"has {r.available}" if r.available else "has none"
                parts.append(f"uses {r.used} {resource_words(r.resource, r.used)}, "
                             f"the {self.name} {has}")
            hint = suggest_machine(patch, exclude=self.name) if suggest else None
            msg = "does not fit: " + "; ".join(parts)
            if hint:
                msg += f"; use --machine {hint}"
            err = MachineError(msg, file=getattr(patch, "file", None))
            err.exceeded = over
            err.resource = over[0].resource
            err.machine = self.name
            err.suggestion = hint
            raise err
        return rows

    def fits(self, patch) -> bool:
        return all(r.fits for r in self.inventory(patch))


def resource_words(resource: str, count: int = 2) -> str:
    """``servo_multiplier`` -> ``servo multipliers`` (plural unless count is 1)."""
    words = resource.replace("_", " ")
    if count == 1:
        return words
    if words.endswith("s"):
        return words
    return words + "s"


def suggest_machine(patch, exclude=None) -> str | None:
    """The smallest built-in description (other than ``exclude``) the patch fits on."""
    fitting = []
    for name in available_machines():
        if name == exclude:
            continue
        try:
            m = load_machine(name)
        except MachineError:
            continue
        if m.fits(patch):
            fitting.append((sum(m.resources.values()), name))
    return min(fitting)[1] if fitting else None


def _components_of(patch) -> dict:
    comps = getattr(patch, "components", patch)
    return dict(comps or {})


# -- loading ----------------------------------------------------------------------------------
def available_machines() -> list[str]:
    """Names of the built-in descriptions."""
    return sorted(p.stem for p in MACHINES_DIR.glob("*.yaml"))


def machine_path(name_or_path, base_dir=None) -> Path:
    """Where a description named in a patch (or on the command line) lives.

    A bare name (``pace-231r``) is a built-in description; anything with a path separator or a
    ``.yaml``/``.yml`` ending is a file, relative to ``base_dir`` (the patch's directory) when it
    exists there, else to the working directory.
    """
    text = str(name_or_path)
    looks_like_path = ("/" in text or "\\" in text or text.endswith((".yaml", ".yml")))
    if not looks_like_path:
        builtin = MACHINES_DIR / f"{text}.yaml"
        if builtin.is_file():
            return builtin
        known = ", ".join(available_machines())
        raise MachineError(f"no machine description {text!r} (built in: {known}; or give a "
                           f"path to a .yaml file)", field="machine")
    path = Path(text).expanduser()
    if not path.is_absolute() and base_dir is not None and (Path(base_dir) / path).is_file():
        path = Path(base_dir) / path
    if not path.exists():
        raise MachineError(f"machine description file {text!r} not found", field="machine")
    return path


def load_machine(name_or_path=DEFAULT_MACHINE, base_dir=None) -> MachineDescription:
    """Read a machine description by built-in name or path; MachineError if it is bad."""
    if isinstance(name_or_path, MachineDescription):
        return name_or_path
    from .fileio import read_input
    path = machine_path(name_or_path, base_dir)
    data = read_input(path, MachineError, "machine description")
    return machine_from_text(data, file=str(path), path=path)


def machine_from_text(text, file="<machine>", path=None) -> MachineDescription:
    """Build a MachineDescription from YAML text (str or bytes)."""
    from .fileio import read_yaml  # the guarded, line-recording YAML reader

    doc = read_yaml(text, file=file, error=MachineError)
    if not isinstance(doc, dict):
        raise MachineError("a machine description is a mapping of keys (name, v_ref, "
                           "resources, ...)", file=file, line=1)
    return machine_from_mapping(doc, file=file, path=path)


def machine_from_mapping(doc: dict, file="<machine>", path=None) -> MachineDescription:
    """Validate a parsed description (with line information when read by ``read_yaml``)."""

    def line_of(mapping, key):
        lines = getattr(mapping, "key_lines", None) or {}
        return lines.get(key, getattr(mapping, "line", None))

    def bad(msg, key, mapping=doc, fld=None, line=None):
        raise MachineError(msg, file=file, line=line or line_of(mapping, key),
                           field=fld or key)

    def number(key, *, mapping=doc, positive=True, integer=False, fld=None, minimum=None,
               line=None):
        v = mapping[key]
        fld = fld or key

        def refuse(msg):
            bad(msg, key, mapping, fld, line)

        if isinstance(v, bool) or not isinstance(v, (int, float)):
            refuse(f"expected a number, got {v!r}")
        try:
            finite = math.isfinite(v)
        except OverflowError:
            finite = False
        if not finite:
            refuse(f"expected a finite number, got {v!r}")
        if integer and float(v) != int(v):
            refuse(f"expected a whole number, got {v!r}")
        if positive and v <= 0:
            refuse(f"must be greater than 0, got {v!r}")
        if minimum is not None and v < minimum:
            refuse(f"must be at least {minimum}, got {v!r}")
        return int(v) if integer else float(v)

    def numbers(key):
        v = doc[key]
        if not isinstance(v, list) or not v:
            bad(f"expected a list of numbers, got {v!r}", key)
        holder = dict(enumerate(v))
        item_lines = getattr(v, "item_lines", None) or {}
        return tuple(number(i, mapping=holder, fld=f"{key}[{i}]",
                            line=item_lines.get(i, line_of(doc, key))) for i in holder)

    def mapping_of(key, mapping=doc):
        v = mapping[key]
        if not isinstance(v, dict):
            bad(f"expected a mapping, got {v!r}", key, mapping)
        return v

    for key in doc:
        if key not in _TOP_KEYS:
            bad(f"unknown key {key!r} in a machine description (known: "
                f"{', '.join(sorted(_TOP_KEYS))})", key)
    if "name" not in doc:
        raise MachineError("a machine description needs 'name'", file=file, line=1, field="name")
    name = doc["name"]
    if not isinstance(name, str) or not name.strip():
        bad(f"expected a name, got {name!r}", "name")
    kw = {"name": name.strip(), "path": Path(path) if path is not None else None}
    if "title" in doc:
        if not isinstance(doc["title"], str):
            bad(f"expected text, got {doc['title']!r}", "title")
        kw["title"] = doc["title"]
    for key in ("v_ref", "high_gain"):
        if key in doc:
            kw[key] = number(key)
    for key in ("amplifier_inputs",):
        if key in doc:
            kw[key] = number(key, integer=True)
    for key in ("pot_digits", "servo_cups", "resolver_cups"):
        if key in doc:
            kw[key] = number(key, integer=True, positive=False, minimum=0)
    for key in ("gains", "time_scales"):
        if key in doc:
            kw[key] = numbers(key)

    resources = {}
    if "resources" in doc:
        res = mapping_of("resources")
        for rname in res:
            resources[str(rname)] = number(rname, mapping=res, integer=True, positive=False,
                                           minimum=0, fld=f"resources.{rname}")
    kw["resources"] = resources

    type_resources = {}
    if "type_resources" in doc:
        tr = mapping_of("type_resources")
        for tname in tr:
            per = mapping_of(tname, tr)
            type_resources[str(tname)] = {
                str(r): number(r, mapping=per, integer=True, positive=False, minimum=0,
                               fld=f"type_resources.{tname}.{r}") for r in per}
    kw["type_resources"] = type_resources

    for key in ("resource_aliases", "id_prefixes"):
        out = {}
        if key in doc:
            m = mapping_of(key)
            for k, v in m.items():
                if key == "id_prefixes" and isinstance(v, list) and v and all(
                        isinstance(x, str) and x for x in v):
                    out[str(k)] = tuple(v)
                    continue
                if not isinstance(v, str) or not v:
                    what = "text or a list of texts" if key == "id_prefixes" else "text"
                    bad(f"expected {what}, got {v!r}", k, m, f"{key}.{k}")
                out[str(k)] = v
        kw[key] = out

    recorders = dict(_RECORDER_DEFAULTS)
    if "recorders" in doc:
        rec = mapping_of("recorders")
        for k in rec:
            if k not in _RECORDER_KEYS:
                bad(f"unknown recorder {k!r} (known: {', '.join(sorted(_RECORDER_KEYS))})",
                    k, rec, f"recorders.{k}")
            recorders[k] = number(k, mapping=rec, integer=True, positive=False, minimum=0,
                                  fld=f"recorders.{k}")
    kw["recorders"] = recorders
    if "extra" in doc:
        from .fileio import plain
        kw["extra"] = plain(mapping_of("extra"))
    return MachineDescription(**kw)

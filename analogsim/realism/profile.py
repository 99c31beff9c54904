"""Realism profiles: which non-ideal effects of the real machine a run includes, and how large.

A profile is a YAML file (``analogsim/realism/profiles/<name>.yaml`` or any path)::

    realism: 1
    name: pace-231r
    title: EAI PACE 231-R as it really was (estimates)
    seed: 1965                       # seeds every random draw (offsets, noise, error curves)
    effects:
      pot_loading:
        enabled: true
        source: "research notes 3.1 (formula); resistances: estimate"
        resistance_ohm: 30000        # parameters of the effect, flat
        gain1_input_ohm: 1.0e6
      ...

Every effect has ``enabled`` (true/false), ``source`` (where the numbers come from, or
"estimate"), an optional ``note`` and its parameters; effects with a seeded value per component
also take ``values: {COMPONENT: value}`` to pin a component's draw (tests, studies). An effect
missing from the file is off; a parameter missing takes the default of ``EFFECTS`` below. Unknown
effects and parameters are refused with a one-line error.
"""
from __future__ import annotations

import copy
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import AnalogsimError
from ..fileio import line_at, read_yaml_file

PROFILE_DIR = Path(__file__).resolve().parent / "profiles"
FORMAT_VERSION = 1
RESERVED = ("enabled", "source", "note", "values")


class RealismError(AnalogsimError):
    """A realism profile that cannot be read or does not validate."""


@dataclass(frozen=True)
class EffectSpec:
    """What an effect is: its parameters (name -> default) and what it acts on."""

    name: str
    params: dict
    acts_on: tuple  # component type names
    doc: str
    seeded: bool = False  # draws a value per component (takes ``values:`` overrides)


EFFECTS: dict[str, EffectSpec] = {spec.name: spec for spec in (
    EffectSpec("pot_loading",
               {"resistance_ohm": 30000.0, "gain1_input_ohm": 1.0e6, "windings_load": True},
               ("pot",),
               "loaded divider: ratio = a / (1 + a (1 - a) R / R_L), R_L from the wiring"),
    EffectSpec("pot_resolution", {"digits": None}, ("pot",),
               "the dial is read to `digits` decimals (default: the machine's pot_digits)"),
    EffectSpec("pot_set", {}, ("pot",),
               "pot-set mode: each dial set under its load so the loaded ratio is the coefficient"),
    EffectSpec("servo_dynamics",
               {"natural_frequency_hz": 15.0, "damping": 0.7, "max_rate_v_per_s": 1000.0},
               ("servo_multiplier",),
               "servo-multiplier shaft as a 2nd-order position servo with a rate limit"),
    EffectSpec("resolver_dynamics",
               {"natural_frequency_hz": 15.0, "damping": 0.7, "max_rate_v_per_s": 1000.0,
                "radius_normalised": False},
               ("resolver",),
               "resolver shaft as a 2nd-order position servo with a rate limit"),
    EffectSpec("resolver_wiper_noise", {"rms_fraction": 5.0e-4, "sample_interval_s": 0.002},
               ("resolver", "sine_cosine"),
               "band-limited wiper noise on every resolver pot output, seeded", seeded=True),
    EffectSpec("amplifier_offset", {"max_junction_offset_v": 0.005},
               ("summer", "inverter", "highgain"),
               "a fixed summing-junction offset per amplifier, seeded", seeded=True),
    EffectSpec("integrator_drift", {"max_drift_v_per_s": 0.001}, ("integrator",),
               "a constant equivalent input offset per integrator: a drift ramp, seeded",
               seeded=True),
    EffectSpec("multiplier_static_error", {"fraction_fs": 0.001}, ("servo_multiplier",),
               "cup linearity error, a smooth seeded curve of the shaft position", seeded=True),
    EffectSpec("resolver_static_error", {"fraction_fs": 0.002}, ("resolver", "sine_cosine"),
               "sine/cosine pot error, a smooth seeded periodic curve of the angle",
               seeded=True),
    EffectSpec("squarer_segments", {"segments": 10, "fit": "chord"}, ("squarer",),
               "the squarer as a piecewise-linear diode approximation (N segments)"),
    EffectSpec("overload_recovery",
               {"windup_time_s": 0.05, "recovery_time_s": 0.5, "max_windup_v": 5.0},
               ("summer", "inverter", "highgain", "integrator"),
               "after an overload the amplifier stays at the rail, then recovers slowly"),
)}


@dataclass
class Effect:
    """One effect of a profile: on or off, its parameters and where its numbers come from."""

    name: str
    enabled: bool
    params: dict
    source: str = ""
    note: str = ""
    values: dict = field(default_factory=dict)  # component name -> pinned value (seeded effects)

    def __getitem__(self, key):
        return self.params[key]


@dataclass
class Profile:
    """A realism profile (see the module docstring for the file format)."""

    name: str
    title: str = ""
    seed: int = 0
    effects: dict = field(default_factory=dict)  # name -> Effect, every known effect
    file: str | None = None

    def enabled(self, name) -> bool:
        eff = self.effects.get(name)
        return bool(eff and eff.enabled)

    def effect(self, name) -> Effect | None:
        """The effect when enabled, else None."""
        return self.effects[name] if self.enabled(name) else None

    @property
    def active(self) -> list[str]:
        return [n for n in EFFECTS if self.enabled(n)]

    @property
    def is_ideal(self) -> bool:
        return not self.active

    # -- variants (tests and studies) --------------------------------------------------------
    def copy(self) -> "Profile":
        return copy.deepcopy(self)

    def only(self, *names) -> "Profile":
        """A copy with only the named effects enabled (each keeps its parameters)."""
        _check_names(names)
        new = self.copy()
        for n, eff in new.effects.items():
            eff.enabled = n in names
        new.name = f"{self.name}[{','.join(names) or 'none'}]"
        return new

    def without(self, *names) -> "Profile":
        """A copy with the named effects disabled."""
        _check_names(names)
        new = self.copy()
        for n in names:
            new.effects[n].enabled = False
        new.name = f"{self.name}[-{','.join(names)}]"
        return new

    def tuned(self, name, enabled=True, values=None, **params) -> "Profile":
        """A copy with effect ``name`` enabled (by default) and some parameters changed."""
        _check_names([name])
        new = self.copy()
        eff = new.effects[name]
        for k, v in params.items():
            if k not in EFFECTS[name].params:
                raise RealismError(f"effect {name} has no parameter {k!r} (known: "
                                   f"{', '.join(EFFECTS[name].params) or 'none'})")
            eff.params[k] = v
        if values is not None:
            eff.values = dict(values)
        eff.enabled = enabled
        return new

    def describe(self) -> list[str]:
        """One line per effect: on/off, parameters, source."""
        out = [f"realism profile {self.name}: {self.title}".rstrip(": "), f"  seed {self.seed}"]
        for n in EFFECTS:
            eff = self.effects[n]
            params = ", ".join(f"{k}={v}" for k, v in eff.params.items())
            flag = "on " if eff.enabled else "off"
            out.append(f"  [{flag}] {n}" + (f" ({params})" if params else "")
                       + (f"  -- {eff.source}" if eff.source else ""))
        return out


#: Seeds are whole numbers from 0 to this (numpy's generators take any; a bound keeps them
#: printable and the same on the command line and in a profile).
MAX_SEED = 2 ** 64 - 1


def check_seed(value):
    """A seed as an int, or ValueError with the one-line reason: a whole number from 0 to
    ``MAX_SEED``, from a profile (an int) or the command line (its text)."""
    if isinstance(value, str):
        text = value.strip()
        if not text.lstrip("+").isdigit() and not (text.startswith("-") and text[1:].isdigit()):
            raise ValueError(f"seed must be a whole number from 0 to {MAX_SEED}, got {value!r}")
        value = int(text) if len(text) <= 40 else MAX_SEED + 1
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= MAX_SEED:
        shown = value if not isinstance(value, int) or abs(value) < 10 ** 40 else "a huge number"
        raise ValueError(f"seed must be a whole number from 0 to {MAX_SEED}, got {shown!r}")
    return value


def _check_names(names):
    for n in names:
        if n not in EFFECTS:
            raise RealismError(f"unknown realism effect {n!r} (known: {', '.join(EFFECTS)})")


def default_effects() -> dict:
    """Every known effect, disabled, with its default parameters (the ideal machine)."""
    return {n: Effect(n, False, dict(spec.params)) for n, spec in EFFECTS.items()}


def available_profiles() -> list[str]:
    return sorted(p.stem for p in PROFILE_DIR.glob("*.yaml"))


def load_profile(name_or_path) -> Profile:
    """A Profile from a built-in name (``ideal``, ``pace-231r``) or a YAML file path.

    A Profile passed in is returned as is; None means ``ideal``."""
    if isinstance(name_or_path, Profile):
        return name_or_path
    if name_or_path is None:
        name_or_path = "ideal"
    text_name = str(name_or_path)
    path = Path(text_name)
    builtin = PROFILE_DIR / f"{text_name}.yaml"
    if not path.suffix and builtin.is_file():
        path = builtin
    if not path.exists():
        raise RealismError(f"no realism profile {text_name!r} (built in: "
                           f"{', '.join(available_profiles())}; or give a path to a YAML file)")
    doc = read_yaml_file(path, RealismError, "realism profile")
    return profile_from_dict(doc, file=str(path))


def profile_from_dict(doc, file=None) -> Profile:
    """Validate a parsed profile document and build the Profile."""
    def bad(msg, fld=None):
        line = line_at(doc, fld.split(".")) if fld and isinstance(doc, dict) else None
        raise RealismError(msg, file=file, line=line, field=fld)

    if not isinstance(doc, dict):
        bad("a realism profile is a mapping (realism: 1, name:, effects:)")
    known_top = {"realism", "name", "title", "seed", "effects"}
    for key in doc:
        if key not in known_top:
            bad(f"unknown key {key!r} (known: {', '.join(sorted(known_top))})", key)
    if doc.get("realism") != FORMAT_VERSION:
        bad(f"realism: {FORMAT_VERSION} is required (the profile format version)", "realism")
    name = doc.get("name") or (Path(file).stem if file else "profile")
    seed = doc.get("seed", 0)
    try:
        seed = check_seed(seed)
    except ValueError as exc:
        bad(str(exc), "seed")
    effects = default_effects()
    raw = doc.get("effects") or {}
    if not isinstance(raw, dict):
        bad("effects: must map effect names to settings", "effects")
    for ename, entry in raw.items():
        if ename not in EFFECTS:
            bad(f"unknown realism effect {ename!r} (known: {', '.join(EFFECTS)})",
                f"effects.{ename}")
        spec = EFFECTS[ename]
        if entry is None:
            entry = {}
        if not isinstance(entry, dict):
            bad("an effect is a mapping (enabled:, source:, parameters)", f"effects.{ename}")
        eff = effects[ename]
        enabled = entry.get("enabled", False)
        if not isinstance(enabled, bool):
            bad(f"enabled must be true or false, got {enabled!r}", f"effects.{ename}.enabled")
        eff.enabled = enabled
        eff.source = str(entry.get("source", "") or "")
        eff.note = str(entry.get("note", "") or "")
        values = entry.get("values") or {}
        if values and not spec.seeded:
            bad(f"effect {ename} draws no per-component values; 'values' does not apply",
                f"effects.{ename}.values")
        if not isinstance(values, dict) or not all(_is_num(v) for v in values.values()):
            bad("values: maps component names to numbers", f"effects.{ename}.values")
        eff.values = {str(k): float(v) for k, v in values.items()}
        for key, value in entry.items():
            if key in RESERVED:
                continue
            if key not in spec.params:
                bad(f"effect {ename} has no parameter {key!r} (known: "
                    f"{', '.join(spec.params) or 'none'})", f"effects.{ename}.{key}")
            default = spec.params[key]
            if isinstance(value, str) and not isinstance(default, str):
                try:  # YAML 1.1 reads 1.0e6 (no exponent sign) as text
                    value = float(value)
                except ValueError:
                    pass
            if isinstance(default, bool):
                if not isinstance(value, bool):
                    bad(f"expected true or false, got {value!r}", f"effects.{ename}.{key}")
            elif isinstance(default, (int, float)) or default is None:
                if value is not None and not _is_num(value):
                    bad(f"expected a number, got {value!r}", f"effects.{ename}.{key}")
                if value is not None and value < 0:
                    bad(f"expected a non-negative number, got {value!r}",
                        f"effects.{ename}.{key}")
            elif isinstance(default, str) and not isinstance(value, str):
                bad(f"expected text, got {value!r}", f"effects.{ename}.{key}")
            eff.params[key] = value
    _check_params(effects, bad)
    return Profile(name=str(name), title=str(doc.get("title", "") or ""), seed=int(seed),
                   effects=effects, file=file)


def _check_params(effects, bad):
    sq = effects["squarer_segments"].params
    if sq["fit"] not in ("chord", "equal_ripple"):
        bad(f"fit must be chord or equal_ripple, got {sq['fit']!r}",
            "effects.squarer_segments.fit")
    if int(sq["segments"]) != sq["segments"] or sq["segments"] < 1:
        bad(f"segments must be a whole number >= 1, got {sq['segments']!r}",
            "effects.squarer_segments.segments")
    for name in ("servo_dynamics", "resolver_dynamics"):
        p = effects[name].params
        if not p["natural_frequency_hz"] or p["natural_frequency_hz"] <= 0:
            bad("natural_frequency_hz must be positive", f"effects.{name}.natural_frequency_hz")
    if effects["resolver_wiper_noise"].params["sample_interval_s"] <= 0:
        bad("sample_interval_s must be positive", "effects.resolver_wiper_noise.sample_interval_s")
    for name, key in (("overload_recovery", "windup_time_s"),
                      ("overload_recovery", "recovery_time_s"),
                      ("pot_loading", "resistance_ohm"), ("pot_loading", "gain1_input_ohm")):
        if effects[name].params[key] is None or (key.endswith("_s") and
                                                  effects[name].params[key] <= 0):
            bad(f"{key} must be a positive number", f"effects.{name}.{key}")
    if effects["pot_loading"].params["gain1_input_ohm"] <= 0:
        bad("gain1_input_ohm must be positive", "effects.pot_loading.gain1_input_ohm")


def _is_num(v):
    return not isinstance(v, bool) and isinstance(v, (int, float))

"""``apply(patch, profile, seed)``: the same patch on the machine as it really was.

Each component an enabled effect acts on is rebuilt as its realistic subclass (same type name,
same ports and parameters, so the wiring, recorders and drawings are unchanged); every other
component is kept as it is (the same object). With the ``ideal`` profile (no effect enabled)
every component is kept: runs are bit-identical to runs without ``apply``.

The patch passed in is not changed: ``apply`` returns a shallow copy with its own components
mapping, and records what it did in ``copy.realism`` (a ``RealismInfo``).
"""
from __future__ import annotations

import copy
from dataclasses import dataclass, field

from .amplifiers import RealHighGain, RealIntegrator, RealInverter, RealSummer
from .dfg import RealSquarer
from .pots import RealPot
from .profile import Profile, RealismError, check_seed, load_profile
from .servos import RealResolver, RealServoMultiplier, RealSineCosine
from .signals import draw_uniform

#: destination (type name, port test) whose input is a winding, not an amplifier input
_WINDING_INPUTS = {
    "pot": lambda port: port in ("in", "low"),
    "servo_multiplier": lambda port: port != "shaft",
    "resolver": lambda port: port.startswith("c") or port == "r",
}


@dataclass
class RealismInfo:
    """What ``apply`` did: the profile, the seed, and per component the effects applied and the
    values drawn (offsets, drifts, dials)."""

    profile: str
    seed: int
    active: list
    replaced: dict = field(default_factory=dict)  # name -> [effect, ...]
    drawn: dict = field(default_factory=dict)  # "effect.COMPONENT" -> value

    def lines(self):
        out = [f"realism: {self.profile} (seed {self.seed}); effects: "
               + (", ".join(self.active) or "none")]
        for name, effects in self.replaced.items():
            out.append(f"  {name}: {', '.join(effects)}")
        return out


def _params(comp):
    """The component's checked parameters, without unset (None) defaults."""
    return {k: v for k, v in comp.params.items() if v is not None}


def _seeded(profile, effect, name, seed, max_abs):
    eff = profile.effects[effect]
    if name in eff.values:
        return eff.values[name]
    return draw_uniform(seed, effect, name, max_abs)


def _winding_extra(patch, profile):
    """Per source pot: winding inputs it drives, as extra gain-1-input units beyond the compile
    step's count (which counts every input as a gain-1 amplifier input)."""
    eff = profile.effect("pot_loading")
    if eff is None or not eff["windings_load"]:
        return {}
    ratio = float(eff["gain1_input_ohm"]) / float(eff["resistance_ohm"])
    extra = {}
    comps = patch.components
    for w in patch.wires:
        dst = comps.get(w.dst)
        test = _WINDING_INPUTS.get(getattr(dst, "type_name", ""))
        if test is None or not test(w.dst_port):
            continue
        if getattr(comps.get(w.src), "type_name", "") != "pot":
            continue
        extra[w.src] = extra.get(w.src, 0.0) + (ratio - 1.0)
    return extra


def realistic(comp, profile, seed, info, extra_load=0.0):
    """The realistic version of one component, or the component itself when no enabled effect
    acts on it."""
    kind = getattr(comp, "type_name", "")
    p = profile.effect
    name = comp.name
    args = (name, _params(comp), comp.machine)
    kw = {"file": comp.file}
    used = []

    def use(effect):
        eff = p(effect)
        if eff is not None:
            used.append(effect)
        return eff

    new = None
    if kind == "pot":
        loading, res, pset = use("pot_loading"), use("pot_resolution"), use("pot_set")
        if used:
            digits = None
            if res is not None:
                digits = res["digits"] if res["digits"] is not None else comp.machine.pot_digits
            new = RealPot(*args, **kw, loading=dict(loading.params) if loading else None,
                          resolution=digits, pot_set=pset is not None and loading is not None,
                          extra_load=extra_load if loading else 0.0)
    elif kind in ("summer", "inverter", "highgain"):
        off, rec = use("amplifier_offset"), use("overload_recovery")
        if used:
            offset = 0.0
            if off is not None:
                offset = _seeded(profile, "amplifier_offset", name, seed,
                                 off["max_junction_offset_v"])
                info.drawn[f"amplifier_offset.{name}"] = offset
            cls = {"summer": RealSummer, "inverter": RealInverter, "highgain": RealHighGain}[kind]
            new = cls(*args, **kw, offset=offset, recovery=dict(rec.params) if rec else None)
    elif kind == "integrator":
        dr, rec = use("integrator_drift"), use("overload_recovery")
        if used:
            drift = 0.0
            if dr is not None:
                drift = _seeded(profile, "integrator_drift", name, seed, dr["max_drift_v_per_s"])
                info.drawn[f"integrator_drift.{name}"] = drift
            new = RealIntegrator(*args, **kw, drift=drift,
                                 recovery=dict(rec.params) if rec else None)
    elif kind == "servo_multiplier":
        dyn, st = use("servo_dynamics"), use("multiplier_static_error")
        if used:
            new = RealServoMultiplier(*args, **kw, dynamics=dict(dyn.params) if dyn else None,
                                      static_error=dict(st.params) if st else None, seed=seed)
    elif kind == "resolver":
        dyn, st, nz = (use("resolver_dynamics"), use("resolver_static_error"),
                       use("resolver_wiper_noise"))
        if used:
            new = RealResolver(*args, **kw, dynamics=dict(dyn.params) if dyn else None,
                               static_error=dict(st.params) if st else None,
                               noise=dict(nz.params) if nz else None, seed=seed)
    elif kind == "sine_cosine":
        st, nz = use("resolver_static_error"), use("resolver_wiper_noise")
        if used:
            new = RealSineCosine(*args, **kw, static_error=dict(st.params) if st else None,
                                 noise=dict(nz.params) if nz else None, seed=seed)
    elif kind == "squarer":
        sq = use("squarer_segments")
        if used:
            new = RealSquarer(*args, **kw, segments=dict(sq.params))
    if new is None:
        return comp
    info.replaced[name] = used
    return new


def apply(patch, profile="ideal", seed=None):
    """The patch with its components replaced by their realistic versions under ``profile``
    (a Profile, a built-in name or a path). ``seed`` replaces the profile's seed."""
    prof = profile if isinstance(profile, Profile) else load_profile(profile)
    if seed is not None:
        try:
            seed = check_seed(seed)
        except ValueError as exc:
            raise RealismError(str(exc), field="seed") from None
    seed = prof.seed if seed is None else seed
    info = RealismInfo(prof.name, seed, prof.active)
    new = copy.copy(patch)
    if getattr(patch, "run", None) is not None:
        new.run = copy.copy(patch.run)
    extra = _winding_extra(patch, prof)
    comps = {}
    for name, comp in patch.components.items():
        comps[name] = realistic(comp, prof, seed, info, extra_load=extra.get(name, 0.0))
    new.components = comps
    new.realism = info
    return new

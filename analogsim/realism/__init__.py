"""The machine as it really was: realism profiles for the emulated PACE 231-R.

::

    from analogsim.realism import load_profile, apply
    patch = analogsim.load("patches/examples/division.yaml")
    real = apply(patch, load_profile("pace-231r"), seed=7)   # or apply(patch, "pace-231r")
    result = analogsim.run(real)

``realism.run(patch, profile, seed)`` (and ``realism.compile``) apply, compile, settle the
servos in RESET (see ``runtime``) and run.

``load_profile(name_or_path) -> Profile`` reads ``analogsim/realism/profiles/<name>.yaml`` (the
built-ins ``ideal`` and ``pace-231r``) or any YAML file; ``apply(patch, profile, seed=None) ->
Patch`` returns a copy of the patch whose components an enabled effect acts on are replaced by
realistic subclasses (same ports, same wiring). ``ideal`` enables nothing: every component is
kept, and results are bit-identical. Each effect is switched on its own in the profile;
``Profile.only``, ``without`` and ``tuned`` make variants. The effects, their equations and the
source of every number are in ``docs/realism.md``.
"""
from .apply import RealismInfo, apply, realistic
from .profile import (EFFECTS, Effect, EffectSpec, Profile, RealismError, available_profiles,
                      load_profile, profile_from_dict)
from .runtime import compile, fallbacks, run, servo_step, settle  # noqa: A004  (realism.compile, like analogsim's)

__all__ = ["apply", "realistic", "RealismInfo", "load_profile", "profile_from_dict", "Profile",
           "Effect", "EffectSpec", "EFFECTS", "RealismError", "available_profiles", "compile",
           "run", "settle", "fallbacks", "servo_step"]

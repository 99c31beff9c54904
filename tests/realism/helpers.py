"""Small patches for the realism tests, built from YAML text and run on the engine."""
import numpy as np

from analogsim.engine import compile_patch
from analogsim.patch import load_patch_text
from analogsim.realism import apply, load_profile, settle

PACE = load_profile("pace-231r")


def patch(components, wires, duration=1.0, record_interval=0.01, step=None, time_scale=1,
          extra=""):
    """A patch from a components block (YAML lines) and a wire list."""
    lines = ["analogsim: 1", "title: realism test", "machine: pace-231r",
             f"time_scale: {time_scale}", "components:"]
    lines += [f"  {c}" for c in components]
    lines.append("wires:")
    lines += [f"  - {w}" for w in wires]
    run = f"run: {{duration: {duration}, record_interval: {record_interval}"
    if step:
        run += f", step: {step}"
    lines.append(run + "}")
    return load_patch_text("\n".join(lines) + "\n" + extra)


def run(p, profile=None, seed=None, *, effects=None, **tuned):
    """Apply ``profile`` (default: pace-231r with only ``effects`` enabled), settle, run."""
    prof = PACE if profile is None else profile
    if effects is not None:
        prof = prof.only(*effects)
    for name, params in tuned.items():
        prof = prof.tuned(name, **params)
    real = apply(p, prof, seed=seed)
    program = compile_patch(real)
    settle(program)
    return real, program, program.run()


def fit_sine(t, y, omega):
    """Least-squares y = A sin(omega t) + B cos(omega t) + C -> (amplitude, phase lag, C)."""
    m = np.column_stack([np.sin(omega * t), np.cos(omega * t), np.ones_like(t)])
    (a, b, c), *_ = np.linalg.lstsq(m, y, rcond=None)
    return np.hypot(a, b), np.arctan2(-b, a), c

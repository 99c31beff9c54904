#!/usr/bin/env python3
"""Regenerate patches/scaled/*.yaml (and their scaling sheets) from patches/problems/ with
`analogsim scale`: the teaching problems (spring-mass, Van der Pol, Lorenz, lag at two time
scales, division) and the textbook ones (predator-prey, pendulum, drag fall, Mathieu, Duffing).

    python tools/make_scaled_patches.py            # writes patches/scaled/
    python tools/make_scaled_patches.py --check    # exit 1 when a committed patch is stale
"""
from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from analogsim.cli import main as analogsim  # noqa: E402

PROBLEMS = ROOT / "patches" / "problems"
OUT = ROOT / "patches" / "scaled"
#: patch name -> (problem file, extra `analogsim scale` options)
CASES = {
    "spring_mass": ("spring_mass.yaml", []),
    "forced_spring_mass": ("forced_spring_mass.yaml", []),
    "vanderpol": ("vanderpol.yaml", []),
    "lorenz": ("lorenz.yaml", []),
    "lag": ("lag.yaml", []),
    "lag_fast": ("lag.yaml", ["--beta", "0.1"]),
    "division": ("division.yaml", []),
    "predator_prey": ("predator_prey.yaml", []),
    "pendulum": ("pendulum.yaml", []),
    "drag_fall": ("drag_fall.yaml", []),
    "mathieu": ("mathieu.yaml", []),
    "duffing": ("duffing.yaml", []),
}


def generate(name, folder):
    problem, extra = CASES[name]
    out = Path(folder) / f"{name}.yaml"
    rc = analogsim(["scale", str(PROBLEMS / problem), "-o", str(out)] + extra)
    if rc:
        raise SystemExit(rc)
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--check", action="store_true", help="compare with the committed patches")
    args = ap.parse_args(argv)
    if not args.check:
        OUT.mkdir(exist_ok=True)
        for name in CASES:
            generate(name, OUT)
        return 0
    stale = []
    with tempfile.TemporaryDirectory() as tmp:
        for name in CASES:
            fresh = generate(name, tmp).read_text()
            if not (OUT / f"{name}.yaml").is_file() or (OUT / f"{name}.yaml").read_text() != fresh:
                stale.append(name)
    print("stale: " + ", ".join(stale) if stale else "all scaled patches are up to date")
    return 1 if stale else 0


if __name__ == "__main__":
    sys.exit(main())

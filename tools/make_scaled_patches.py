#!/usr/bin/env python3
"""Regenerate the patches `analogsim scale` writes from patches/problems/: the teaching
patches shipped in patches/examples/ (spring-mass, Van der Pol, Lorenz, lag at two time scales,
division), each from its patch sheet patches/problems/examples/NAME.yaml (the problem of
patches/problems/NAME.yaml with the sheet's numbers and dials pinned), and in patches/scaled/
the same problems scaled automatically beside the textbook ones (forced spring-mass,
predator-prey, pendulum, drag fall, Mathieu, Duffing). The scaling sheets go to
patches/scaled/ (the teaching ones to patches/scaled/examples/).

    python tools/make_scaled_patches.py            # writes them
    python tools/make_scaled_patches.py --check    # exit 1 when a committed file is stale
"""
from __future__ import annotations

import argparse
import contextlib
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from analogsim.cli import main as analogsim  # noqa: E402

PROBLEMS = ROOT / "patches" / "problems"
PATCHES = ROOT / "patches"
OUT = PATCHES / "scaled"
#: the teaching patches, shipped in patches/examples/
TEACHING = ("spring_mass", "vanderpol", "lorenz", "lag", "lag_fast", "division")
#: patch (folder/name under patches/) -> (problem file under patches/problems/, extra options)
CASES = {f"examples/{n}": (f"examples/{n}.yaml", []) for n in TEACHING}
CASES.update({
    "scaled/spring_mass": ("spring_mass.yaml", []),
    "scaled/forced_spring_mass": ("forced_spring_mass.yaml", []),
    "scaled/vanderpol": ("vanderpol.yaml", []),
    "scaled/lorenz": ("lorenz.yaml", []),
    "scaled/lag": ("lag.yaml", []),
    "scaled/lag_fast": ("lag.yaml", ["--beta", "0.1"]),
    "scaled/division": ("division.yaml", []),
    "scaled/predator_prey": ("predator_prey.yaml", []),
    "scaled/pendulum": ("pendulum.yaml", []),
    "scaled/drag_fall": ("drag_fall.yaml", []),
    "scaled/mathieu": ("mathieu.yaml", []),
    "scaled/duffing": ("duffing.yaml", []),
})


def patch_path(name, folder=None):
    """Where the patch of case ``name`` is committed (or written under ``folder``)."""
    return Path(folder or PATCHES) / f"{name}.yaml"


def sheet_path(name, folder=None):
    """Its scaling sheet: patches/scaled/NAME.scaling.yaml, patches/scaled/examples/... ."""
    kind, _, stem = name.partition("/")
    sub = Path("scaled") if kind == "scaled" else Path("scaled") / kind
    return Path(folder or PATCHES) / sub / f"{stem}.scaling.yaml"


def generate(name, folder=None):
    """`analogsim scale` of the case ``name``; returns the patch and sheet paths."""
    problem, extra = CASES[name]
    out, sheet = patch_path(name, folder).resolve(), sheet_path(name, folder).resolve()
    out.parent.mkdir(parents=True, exist_ok=True)
    sheet.parent.mkdir(parents=True, exist_ok=True)
    with contextlib.chdir(ROOT):   # the sheet names the problem file from the repository's top
        rc = analogsim(["scale", str((PROBLEMS / problem).relative_to(ROOT)), "-o", str(out),
                        "--sheet", str(sheet)] + extra)
    if rc:
        raise SystemExit(rc)
    return out, sheet


def stale(names=None):
    """The cases whose committed patch or sheet differs from what `analogsim scale` writes."""
    found = []
    with tempfile.TemporaryDirectory() as tmp:
        for name in names or CASES:
            fresh = generate(name, tmp)
            committed = (patch_path(name), sheet_path(name))
            if not all(c.is_file() and c.read_text() == f.read_text()
                       for c, f in zip(committed, fresh)):
                found.append(name)
    return found


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--check", action="store_true", help="compare with the committed files")
    args = ap.parse_args(argv)
    if not args.check:
        for name in CASES:
            generate(name)
        return 0
    found = stale()
    print("stale: " + ", ".join(found) if found else "all generated patches are up to date")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())

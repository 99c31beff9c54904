"""Write the example Phase II patches (the Figure 29 circuit generated from the CaseModel).

    python tools/make_phase2_patches.py [--check]

patches/mooring/dynamic_A_10seg.yaml  Case A (steel, 10 segments), 50 ft / 32 s
patches/mooring/dynamic_C_4seg.yaml   Case C (steel, 4 segments), 15 ft / 8 s

Both start at rest with the start-up ramp (as the report's machine did) and run for a fixed
number of wave periods (``run.duration``); ``analogsim mooring dynamic`` runs the same circuit
period by period until the node loops repeat. ``--check`` fails if a file differs from what
the generator writes now.
"""
from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from analogsim.mooring import phase2 as p2  # noqa: E402

EXAMPLES = {
    "dynamic_A_10seg.yaml": dict(case="A", height=50.0, period=32.0, segments=10, periods=40),
    "dynamic_C_4seg.yaml": dict(case="C", height=15.0, period=8.0, segments=4, periods=30),
}


def texts():
    out = {}
    for name, e in EXAMPLES.items():
        dsg = p2.design(e["case"], e["height"], e["period"], e["segments"], ic="rest")
        out[name] = p2.patch_text(dsg, periods=e["periods"])
    return out


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    check = "--check" in argv
    p2.PATCH_DIR.mkdir(parents=True, exist_ok=True)
    bad = 0
    for name, text in texts().items():
        path = p2.PATCH_DIR / name
        if check:
            if not path.is_file() or path.read_text() != text:
                print(f"{path}: differs from the generator", file=sys.stderr)
                bad += 1
            continue
        path.write_text(text)
        print(f"wrote {path}")
    return 1 if bad else 0


if __name__ == "__main__":
    raise SystemExit(main())

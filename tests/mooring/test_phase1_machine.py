"""Phase I on the machine (TR65-79 Figure 24): the emulated PACE 231-R against the direct solve.

* the machine's equilibrium, read from the typewriter print-out and reduced, agrees with the
  direct solver of the same equations (``statics.solve``) to better than 0.1 % of each
  quantity's full scale, on a few reference pages, 10 and 4 segments;
* the committed example patches fit the pace-231r (the inventory the docs report);
* no overload: the digital estimate of every shared page's transient stays inside the
  reference, and the machine runs here light no lamp;
* the command line: --csv format, one-line errors.

The default run keeps to a representative subset (about a minute); set
``ANALOGSIM_PHASE1_ALL=1`` to run every transcribed page on the machine (several minutes).
"""
from __future__ import annotations

import csv
import io
import math
import os
from contextlib import redirect_stdout
from pathlib import Path

import numpy as np
import pytest

from analogsim.mooring import phase1 as p1
from analogsim.mooring import statics as st

ROOT = Path(__file__).resolve().parents[2]
PATCHES = ROOT / "patches" / "mooring"

#: Stand-in constants when the fitted ones are not there yet: the agreement between the machine
#: and the direct solve does not depend on their values (both solve the same equations).
FALLBACK_CONSTANTS = {
    "water": {"rho_slug_ft3": 1.99},
    "rope_drag": {"cd_normal": 1.8},
    "meter": {"length_in": 50, "diameter_in": 7, "wet_weight_lb": 30, "cd_lateral": 0.8,
              "cos_factor": 0.866},
    "ropes": {"STEEL_0.5": {"diameter_in": 0.5, "strength_lb": 20000, "weight_lb_ft": 0.39},
              "NYLON_0.5": {"diameter_in": 0.5, "strength_lb": 7200, "weight_lb_ft": 0.02},
              "GLASS_0.5": {"diameter_in": 0.5, "strength_lb": 32300, "weight_lb_ft": 0.08},
              "NYLON_2": {"diameter_in": 2.0, "strength_lb": 115200, "weight_lb_ft": 0.15}},
    "currents": {"A": {"depth_ft": [0, 300, 1000, 2000, 3000, 5000, 18000],
                       "speed_kn": [2.5, 2.0, 1.2, 0.6, 0.3, 0.0, 0.0]},
                 "B": {"depth_ft": [0, 500, 500, 18000], "speed_kn": [0.5, 0.5, 0.0, 0.0]}},
    "profiles": {2: {"basic": "B"}, 3: {"basic": "A"}, 4: {"basic": "A"}, 5: {"basic": "A"}},
    "buoy_drag": {"model": {"ratio": {2: 0.012, 3: 0.036, 4: 0.1, 5: 0.3}}},
}

#: (page, pot dial digits): 4 = the machine's four-digit dials; None = ideal dials. Pages whose
#: bottom segment is nearly slack (page 6: 80 deg at the anchor) are ill-conditioned: a 1e-4
#: change of the rope weight moves dy_10 by 1-2 %, so only ideal dials can agree to 0.1 % there
#: (docs/phase1.md, "Agreement"); the well-conditioned pages agree with the real dials.
PAGES_10 = ((6, None), (38, 4), (62, 4))
PAGES_4 = ((38, 4), (67, 4))
TOL = 1.0e-3                # fraction of full scale


@pytest.fixture(scope="module")
def consts():
    if st.CONSTANTS_PATH.is_file():
        return p1.constants()
    return st.constants_from_dict(FALLBACK_CONSTANTS)


def all_pages():
    from analogsim.mooring.rest_state import data_dir
    with open(data_dir() / "static_pages.csv", newline="") as fh:
        return sorted({int(r["page"]) for r in csv.DictReader(fh)})


def direct_readings(dsg):
    """The direct solve's value of every typewriter reading, keyed like the print-out."""
    f = dsg.estimate.forces
    out = {(0, "tsin"): float(f["H0"]), (0, "tcos"): float(f["V0"]),
           ("anchor", "tsin"): float(f["HA"]), ("anchor", "tcos"): float(f["VA"])}
    for n in range(1, dsg.N + 1):
        out[(n, "dy")] = float(f["dy"][n - 1])
        out[(n, "s")] = float(f["s"][n - 1])
        out[(n, "tsin")] = float(f["H"][n - 1])
        out[(n, "tcos")] = float(f["V"][n - 1])
    return out


def check_agreement(run):
    dsg = run.design
    # (1) every reading within 0.1 % of its own full scale (the reference volt's worth)
    direct = direct_readings(dsg)
    fs = {(row, col): abs(p1._factor(scale)) for row, col, _, scale in p1.signals(dsg)}
    bad = []
    for key, value in direct.items():
        got = run.table.readings[key]
        if abs(got - value) > TOL * fs[key]:
            bad.append(f"{key}: machine {got:.6g}, direct {value:.6g}, FS {fs[key]:.6g}")
    assert not bad, "readings off by more than 0.1 % of full scale: " + "; ".join(bad)
    # (2) every column of the reduced table within 0.1 % of its full scale: the column's
    # largest value (y, length, tension) or the quadrant (angles)
    ref = st.reduce_table(dsg.estimate)
    for name in ("y", "length", "tension", "theta_deg"):
        m = np.asarray(getattr(run.table, name), float)
        e = np.asarray(getattr(ref, name), float)
        scale = 90.0 if name == "theta_deg" else float(np.max(np.abs(e)))
        err = float(np.max(np.abs(m - e)))
        assert err <= TOL * scale, f"{name}: off by {err:.4g} (full scale {scale:.4g})"
    assert abs(run.table.t_anchor - ref.t_anchor) <= TOL * float(np.max(ref.tension))
    assert abs(run.table.theta_anchor_deg - ref.theta_anchor_deg) <= TOL * 90.0


def machine_run(page, segments, consts, digits=p1.POT_DIGITS, relax_mode="cascade"):
    pg = p1.load_page(page)
    case = p1.page_case(pg, segments)
    if segments == 10:
        dsg = p1.design(case, consts, pot_digits=digits, relax_mode=relax_mode)
    else:
        sol = p1.design_estimate(p1.page_case(pg, 10), consts)
        coef4, t14 = p1.four_segment_coefficients(case, consts, sol)
        dsg = p1.design(case, consts, segments=4, coef=coef4, t1=t14, pot_digits=digits,
                        relax_mode=relax_mode)
    return p1.run_design(dsg, file=f"page{page}")


@pytest.mark.slow
@pytest.mark.parametrize("page, digits", PAGES_10)
def test_machine_agrees_with_direct_solve_10_segments(page, digits, consts):
    run = machine_run(page, 10, consts, digits)
    assert run.converged, f"not at rest at HOLD: residual {run.residual_volts:.3g} V"
    assert not run.overloads, [o.signal for o in run.overloads]
    check_agreement(run)


@pytest.mark.parametrize("page, digits", PAGES_4)
def test_machine_agrees_with_direct_solve_4_segments(page, digits, consts):
    run = machine_run(page, 4, consts, digits)
    assert run.converged
    assert not run.overloads, [o.signal for o in run.overloads]
    check_agreement(run)
    # all four segments on the four resolvers, no servo-multiplier segment
    assert all(s.kind == "resolver" for s in run.design.segments)


def test_node_relaxation_of_eq_1_reaches_the_same_equilibrium(consts):
    """The report's own relaxation (each node moves under its unbalance, eq 1 with rate
    damping) is kept as --relax node: slower (a few hundred steps), same equilibrium."""
    run = machine_run(38, 4, consts, relax_mode="node")
    assert run.converged and not run.overloads
    assert run.design.relax == "node"
    check_agreement(run)


@pytest.mark.skipif(not os.environ.get("ANALOGSIM_PHASE1_ALL"),
                    reason="set ANALOGSIM_PHASE1_ALL=1 to run every page on the machine")
@pytest.mark.parametrize("page", all_pages() if os.environ.get("ANALOGSIM_PHASE1_ALL") else [])
def test_every_page_on_the_machine(page, consts):
    try:
        run = machine_run(page, 10, consts, digits=None)
    except p1.Phase1Error as exc:
        if "no static equilibrium" in str(exc):
            pytest.skip(str(exc))
        raise
    assert run.converged and not run.overloads
    check_agreement(run)


@pytest.mark.slow
def test_no_overload_expected_on_any_shared_page(consts):
    """The scaling: the digital run of each page's relaxation, with the machine's own masses,
    damping and step, keeps every variable inside the reference and settles."""
    problems = []
    for page in all_pages():
        pg = p1.load_page(page)
        try:
            dsg = p1.design(p1.page_case(pg, 10), consts)
        except p1.Phase1Error as exc:
            if "no static equilibrium" in str(exc):
                continue  # a page the constants cannot hold up (slack beyond the fit)
            problems.append(f"page {page}: {exc}")
            continue
        if dsg.notes:
            problems.append(f"page {page}: {'; '.join(dsg.notes)}")
        for name, pot in dsg.pots.items():
            if not 0.0 <= pot["setting"] <= 1.0 or pot["gain"] not in (1, 10):
                problems.append(f"page {page}: {name} {pot}")
    assert not problems, "\n".join(problems)


def test_typewriter_round_trip(consts):
    run = machine_run(67, 4, consts)
    page = run.printout
    assert "YSUB(N-1)-YSUB(N)" in page and "T COS THETA" in page and "ANCHOR" in page
    again = p1.reduce_printout(page)
    assert np.allclose(again.y, run.table.y) and np.allclose(again.tension, run.table.tension)
    # each reading is the amplifier's output to the voltmeter's four digits
    for row, col, sig, scale in p1.signals(run.design):
        volts = run.result.final(sig)
        got = run.table.readings[(row, col)] * scale
        assert abs(got - volts) <= 0.005 + 1e-9, (row, col, sig, volts, got)


# -- the committed example patches ------------------------------------------------------------

@pytest.mark.parametrize("name, expect", [
    ("static_10seg.yaml", dict(amplifier=108, integrator=26, servo_multiplier=10, resolver=4,
                               pot=173, squarer=6)),
    ("static_4seg.yaml", dict(amplifier=42, integrator=8, servo_multiplier=4, resolver=4,
                              pot=59)),
])
def test_example_patch_fits_the_pace_231r(name, expect):
    from analogsim.checking import check_patch
    from analogsim.patch import load_patch
    path = PATCHES / name
    if not path.is_file():
        pytest.skip(f"{path} not generated yet (tools/make_phase1_patches.py)")
    patch = load_patch(path)
    report = check_patch(patch)
    assert report.fits
    used = {row.resource: row.used for row in report.inventory}
    for res, n in expect.items():
        assert used.get(res) == n, (res, used.get(res), n)
    assert not report.overloaded
    # templates: one node circuit written once, instantiated for every inner node
    text = path.read_text()
    assert "templates:" in text and "  node:" in text and "template: node" in text


def test_analogsim_check_on_the_10_segment_patch(capsys):
    from analogsim.cli import main
    path = PATCHES / "static_10seg.yaml"
    if not path.is_file():
        pytest.skip("static_10seg.yaml not generated yet")
    assert main(["check", str(path)]) == 0
    out = capsys.readouterr().out
    assert "servo_multiplier" in out and "does not fit" not in out


# -- the command line -------------------------------------------------------------------------

def _cli(argv, consts_path):
    from analogsim.cli import main
    return main(["mooring", "static", *argv] + (["--constants", str(consts_path)]
                                                 if consts_path else []))


@pytest.fixture(scope="module")
def consts_path(tmp_path_factory, consts):
    if st.CONSTANTS_PATH.is_file():
        return None
    import yaml
    p = tmp_path_factory.mktemp("constants") / "constants.yaml"
    p.write_text(yaml.safe_dump(FALLBACK_CONSTANTS))
    return p


@pytest.mark.slow
def test_cli_csv(tmp_path, consts_path, capsys):
    out = tmp_path / "shape.csv"
    rc = _cli(["--material", "steel", "--diameter", "0.5", "--profile", "3", "--depth", "1800",
               "--t1", "4858", "--segments", "4", "--shape", "direct", "--csv", str(out),
               "--out", str(tmp_path / "run")], consts_path)
    assert rc == 0
    text = capsys.readouterr().out
    assert "CABLE CONFIGURATIONS AND TENSIONS" in text and "ANCHOR" in text
    rows = list(csv.reader(out.open()))
    assert rows[0] == ["node", "x_ft", "y_ft", "length_ft", "tension_lb", "theta_deg"]
    assert [r[0] for r in rows[1:]] == ["0", "1", "2", "3", "4", "anchor"]
    assert rows[-1][1:4] == ["", "", ""] and float(rows[-1][4]) > 0
    last = rows[-2]
    assert float(last[2]) == 0.0 and float(last[3]) == 0.0
    assert float(rows[1][3]) > 1800.0 and float(rows[-2][1]) == 1800.0  # rope longer than deep
    for name in ("static_4seg.yaml", "printout.txt", "table.csv", "shape.png"):
        assert (tmp_path / "run" / name).stat().st_size > 0
    assert not list((tmp_path / "run").glob(".*tmp"))
    # --csv -: the CSV alone on stdout
    rc = _cli(["--material", "steel", "--diameter", "0.5", "--profile", "3", "--depth", "1800",
               "--t1", "4858", "--segments", "4", "--shape", "direct", "--csv", "-"],
              consts_path)
    assert rc == 0
    cap = capsys.readouterr()
    assert cap.out.splitlines()[0] == "node,x_ft,y_ft,length_ft,tension_lb,theta_deg"
    assert "machine: 4 segments" in cap.err


@pytest.mark.parametrize("argv, words", [
    (["--material", "wood", "--diameter", "0.5", "--profile", "3", "--depth", "6000",
      "--t1", "1000"], "material"),
    (["--material", "steel", "--diameter", "1", "--profile", "3", "--depth", "6000",
      "--t1", "1000"], "diameter"),
    (["--material", "steel", "--diameter", "0.5", "--profile", "7", "--depth", "6000",
      "--t1", "1000"], "profile"),
    (["--material", "steel", "--diameter", "0.5", "--profile", "3", "--depth", "5000",
      "--t1", "1000"], "depth"),
    (["--material", "steel", "--diameter", "0.5", "--profile", "3", "--depth", "6000",
      "--t1", "-5"], "T1"),
    (["--material", "steel", "--diameter", "0.5", "--profile", "3", "--depth", "6000",
      "--t1", "1000", "--segments", "7"], "segments"),
    (["--material", "steel"], "missing"),
    (["--page", "2"], "page 2"),
    (["--page", "6", "--t1", "5"], "--page"),
    (["--material", "steel", "--diameter", "0.5", "--profile", "3", "--depth", "18000",
      "--t1", "100"], "equilibrium"),
])
def test_cli_bad_input_is_one_line(argv, words, consts_path, capsys):
    rc = _cli(argv, consts_path)
    assert rc == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("analogsim: error:"), err
    assert words in err, err

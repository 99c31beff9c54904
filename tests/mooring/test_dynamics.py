"""Physics checks of the Phase II perturbation model and agreement with the report's node motions.

Fast by design (< 60 s): the agreement test runs a subset of the (height, period) combinations
with the harmonic-balance solver; the full tables (every combination, RK4 shooting and harmonic
balance) are run by ``ANALOGSIM_SLOW=1 pytest tests/mooring`` and by
``python tools/phase2_direct.py <case> --compare``.
"""
from __future__ import annotations

import os
from dataclasses import replace

import numpy as np
import pytest

from analogsim.mooring import dynamics as dyn
from analogsim.mooring.rest_state import rest_state

SLOW = bool(os.environ.get("ANALOGSIM_SLOW"))


@pytest.fixture(scope="module")
def cm_a():
    return dyn.build_case_model("A", height=15.0, period=8.0)


@pytest.fixture(scope="module")
def cm_c():
    return dyn.build_case_model("C", height=15.0, period=8.0)


# ------------------------------------------------------------------------------- rest states
def test_rest_states_all_cases():
    for case in "ABCDEFGHIJKL":
        rs = rest_state(case)
        assert rs.segments in (4, 10)
        assert np.all(np.isfinite(rs.T[1:])) and np.all(rs.T[1:] > 0)
        assert np.all(np.diff(rs.x) > 0)
        # chord geometry consistent with the angles
        dx = np.diff(rs.x)
        dy = -np.diff(rs.y)
        assert np.allclose(np.hypot(dx, dy), rs.chord[1:])
        assert np.allclose(np.arctan2(dy, dx), rs.theta[1:])


def test_secant_construction_case_c():
    rs = rest_state("C")
    assert rs.segments == 4
    assert np.allclose(rs.s[1:], rs.source.total_length / 4)       # secant = L/4 (report)
    # rope angles of the report's table (12.9, 18.8, 20.6; node 1 is 1.4 deg off, see docs)
    assert np.allclose(rs.node_rope_angle_deg(), [12.9, 18.8, 20.6], atol=1.6)


def test_rope_angles_match_report_case_a():
    ref = {r["node"]: r["rope_angle_deg"] for r in dyn.load_node_motions("A")}
    ang = rest_state("A").node_rope_angle_deg()
    assert np.allclose(ang, [ref[n] for n in range(1, 10)], atol=0.11)


# --------------------------------------------------------------------------- the equations
def test_zero_excitation_stays_at_rest(cm_a):
    cm0 = cm_a.with_excitation(height=0.0)
    z = np.zeros(cm0.nstate)
    assert np.all(dyn.rhs(1.234, z, cm0) == 0.0)
    assert np.max(np.abs(dyn.rhs_fast(1.234, z, cm0))) < 1e-12        # matrix form: round-off only
    t, ys = dyn.rk4(cm0, 0.0, z[:, None], 0.01, 200, f=dyn.rhs)
    assert np.max(np.abs(ys)) == 0.0


def test_fast_rhs_equals_reference(cm_a, cm_c):
    rng = np.random.default_rng(1)
    for cm in (cm_a, cm_c):
        st = rng.normal(size=(cm.nstate, 3))
        for t in (0.3, 7.0, 40.0):
            assert np.allclose(dyn.rhs(t, st, cm), dyn.rhs_fast(t, st, cm), rtol=1e-10, atol=1e-9)


def test_tension_forces_match_eqs_68_69(cm_a):
    """Eqs. 73-74 (tension coefficients) against the direct form (68)-(69) with (49)-(50)."""
    rng = np.random.default_rng(2)
    N = cm_a.N
    X = rng.normal(size=(N + 1, 2)) * 0.3
    Y = rng.normal(size=(N + 1, 2)) * 0.3
    X[-1] = Y[-1] = 0.0
    for hot in (False, True):
        cm = replace(cm_a, node1_higher_order=hot)
        Tp, thp = dyn.tension_perturbation(cm, X, Y)
        T = cm.rest.T[1:, None]
        th = cm.rest.theta[1:, None]
        gy = T * thp * np.cos(th) + Tp * np.sin(th)          # y force of segment n on node n
        gx = T * thp * np.sin(th) - Tp * np.cos(th)
        Fy = gy[:-1] - gy[1:]
        Fx = gx[:-1] - gx[1:]
        if hot:                                               # retained T'_1 th'_1 cos th_1
            Fy[0] += Tp[0] * thp[0] * np.cos(th[0])
        Fy2, Fx2 = dyn.tension_forces(cm, X, Y)
        assert np.allclose(Fy, Fy2, rtol=1e-9, atol=1e-9)
        assert np.allclose(Fx, Fx2, rtol=1e-9, atol=1e-9)


def test_mass_and_stiffness_symmetric_positive(cm_a, cm_c):
    for cm in (cm_a, cm_c):
        Km, Mm = dyn.stiffness_matrix(cm), dyn.mass_matrix(cm)
        assert np.allclose(Km, Km.T, rtol=1e-10, atol=1e-8 * np.abs(Km).max())
        assert np.all(np.linalg.eigvalsh(Mm) > 0)
        assert np.all(np.linalg.eigvalsh(0.5 * (Km + Km.T)) > 0)
        assert np.all(cm.I * cm.J - cm.K ** 2 > 0)


@pytest.mark.slow
def test_small_amplitude_response_linear_and_symmetric(cm_c):
    """Small buoy motion: response proportional to H and odd in H (mirror ellipse)."""
    runs = {}
    for H in (0.01, 0.02, -0.01):
        runs[H] = dyn.run_periodic(cm_c.with_excitation(height=H, period=8.0), method="hb")
    x1, x2, xm = runs[0.01].x[:, 1:-1, 0], runs[0.02].x[:, 1:-1, 0], runs[-0.01].x[:, 1:-1, 0]
    scale = np.abs(x1).max()
    assert np.abs(x2 - 2 * x1).max() < 0.02 * 2 * scale
    assert np.abs(xm + x1).max() < 0.01 * scale
    # the ellipse of the mirrored run has the same axes
    e1 = dyn.ellipse(runs[0.01].x[:, 1, 0], runs[0.01].y[:, 1, 0])
    em = dyn.ellipse(runs[-0.01].x[:, 1, 0], runs[-0.01].y[:, 1, 0])
    assert e1["major_axis_ft"] == pytest.approx(em["major_axis_ft"], rel=0.01)
    assert e1["angle_deg"] == pytest.approx(em["angle_deg"], abs=0.5)


def test_steel_EA_from_wave_speed():
    cm = dyn.build_case_model("D")
    c = np.sqrt(cm.kappa[1] / cm.mu_rope)
    assert c == pytest.approx(10350.0, rel=1e-9)
    assert cm.kappa[1] == pytest.approx(1.53e6, rel=0.01)        # 0.46 lb/ft * 10,350^2 / g
    # the report's quarter-wave resonance of Case D: (4)(6580)/10,350 = 2.54 s
    assert 4 * 6580 / c == pytest.approx(2.54, abs=0.005)


def test_drag_never_feeds_energy(cm_a):
    """Q'(v).v <= 0 for any velocity: |V|V drag about a steady current is monotone."""
    rng = np.random.default_rng(3)
    M = cm_a.M
    for scale in (0.1, 1.0, 10.0):
        xd = rng.normal(size=(M, 200)) * scale
        yd = rng.normal(size=(M, 200)) * scale
        qx, qy = dyn.drag_perturbation(cm_a, xd, yd)
        assert np.all(qx * xd + qy * yd <= 1e-12)


@pytest.mark.slow
def test_energy_conserved_without_drag_and_decays_with_drag(cm_c):
    M = cm_c.M
    z = np.zeros((cm_c.nstate, 1))
    z[:M, 0] = 0.5                                # displace all nodes 0.5 ft down, release
    z[M:2 * M, 0] = -0.3
    free = replace(cm_c.with_excitation(height=0.0), node1_higher_order=False)
    cons = replace(free, drag=False)
    dt = dyn.stable_step(cons, 0.1)
    _, ys = dyn.rk4(cons, 0.0, z, dt, 4000, record_every=100)
    E = np.array([dyn.energy(cons, y)[0] for y in ys])
    assert np.ptp(E) / E[0] < 1e-4
    dt = dyn.stable_step(free, 0.5)
    _, ys = dyn.rk4(free, 0.0, z, dt, 2000, record_every=20)
    E = np.array([dyn.energy(free, y)[0] for y in ys])
    assert np.all(np.diff(E) <= 1e-9 * E[0])
    assert E[-1] < 0.9 * E[0]


@pytest.mark.slow
def test_hb_matches_rk4_shooting(cm_c):
    cm = cm_c.with_excitation(height=50.0, period=16.0)
    r1 = dyn.run_periodic(cm, method="shooting")
    r2 = dyn.run_periodic(cm, method="hb", steps_per_period=64)
    m1, m2 = dyn.motions_table(r1), dyn.motions_table(r2)
    for a, b in zip(m1, m2):
        assert a["major_axis_ft"] == pytest.approx(b["major_axis_ft"], rel=0.005)
        assert a["minor_axis_ft"] == pytest.approx(b["minor_axis_ft"], rel=0.02, abs=0.02)
    t1, t2 = dyn.tension_table(r1), dyn.tension_table(r2)
    for a, b in zip(t1, t2):
        assert a["amplitude_lb"] == pytest.approx(b["amplitude_lb"], rel=0.01)


def test_ellipse_reduction_conventions():
    t = np.linspace(0, 2 * np.pi, 257)
    th = np.radians(20.0)
    # loop elongated along a rope leaning 20 deg (upper end downstream): up = cos, y = sin
    a, b = 10.0, 2.0
    up = a / 2 * np.cos(t) * np.cos(th) - b / 2 * np.sin(t) * np.sin(th)
    yy = a / 2 * np.cos(t) * np.sin(th) + b / 2 * np.sin(t) * np.cos(th)
    e = dyn.ellipse(-up, yy)                       # x' is downward
    assert e["angle_deg"] == pytest.approx(20.0, abs=1e-6)
    assert e["major_axis_ft"] == pytest.approx(10.0, rel=1e-3)
    assert e["minor_axis_ft"] == pytest.approx(2.0, rel=1e-3)
    assert e["ccw"] is False                       # upper end moves right (downstream): clockwise
    e2 = dyn.ellipse(-up[::-1], yy[::-1])
    assert e2["ccw"] is True


# ---------------------------------------------------------------------- case A, node 1
@pytest.mark.slow
def test_case_a_node1_convention():
    """Node 1 of Case A at 50 ft / 32 s: major axis = wave height, angle 0 (from the vertical)."""
    cm = dyn.build_case_model("A", height=50.0, period=32.0)
    run = dyn.run_periodic(cm, method="hb", steps_per_period=64)
    row = dyn.motions_table(run)[0]
    assert row["major_axis_ft"] == pytest.approx(50.0, rel=0.02)
    assert abs(row["major_axis_angle_deg"]) < 1.5
    assert row["cw"] is False                       # the report: counterclockwise (no X)


# ----------------------------------------------------------- agreement with node_motions.csv
# subset used in the fast test: one or two periods per case (all heights of those periods)
FAST_SUBSET = {"A": [8.0], "C": [8.0, 16.0], "G": [16.0], "I": [16.0]}
# what the full comparison achieves (docs/phase2-model.md); the fast subset must do as well
MAJOR_LIMIT = {"A": 0.10, "C": 0.10, "G": 0.10, "I": 0.10}


@pytest.mark.slow
@pytest.mark.parametrize("case", ["A", "C", "G", "I"])
def test_agreement_with_report_node_motions(case):
    if SLOW:   # every combination, default collocation (docs/phase2-model.md, section 7)
        res = dyn.compare_case(case, method="hb")
    else:      # a subset, 32 collocation points
        res = dyn.compare_case(case, periods=FAST_SUBSET[case], method="hb", steps_per_period=32)
    rows = res["rows"]
    use = [r for r in rows if np.isfinite(r["major_axis_ft"]) and r["major_axis_ft"] > 0
           and "suspect:major" not in r["flag"]]
    rel = np.array([r["sim_major_ft"] / r["major_axis_ft"] - 1 for r in use])
    mins = [r for r in rows if np.isfinite(r["minor_axis_ft"])]
    dmin = np.array([r["sim_minor_ft"] - r["minor_axis_ft"] for r in mins])
    med = float(np.median(np.abs(rel)))
    print(f"\ncase {case}: {len(use)} major axes, median |rel err| {med:.3f} (bias {np.median(rel):+.3f}); "
          f"{len(mins)} minor axes, median |err| {np.median(np.abs(dmin)):.2f} ft "
          f"(bias {np.median(dmin):+.2f} ft)")
    assert med < MAJOR_LIMIT[case]


def test_slack_rope_case_b_at_50ft():
    """Case B (steel, 18,000 ft, 7,634 lb on the nearly slack profile-2 rope: about 1,000 lb
    left at the anchor) at 50 ft / 16 s: the tension perturbation of the lower segments is
    larger than their rest tension, so the total tension goes through zero there - a slack
    rope, outside the perturbation equations. Case A (10,000 lb, profile 3) at the same wave
    stays taut. The flags follow the segments: both end nodes of a slack segment, and the
    bottom tension row."""
    run = dyn.run_periodic(dyn.build_case_model("B", height=50.0, period=16.0))
    slack = dyn.slack_segments(run)
    segs = [s["segment"] for s in slack]
    assert segs and segs == list(range(segs[0], 11)), segs      # the bottom of the rope
    rs = run.cm.rest
    for s in slack:
        n = s["segment"]
        assert s["min_lb"] < 0 < rs.T[n]
        assert -np.min(run.Tp[:, n - 1, 0]) > rs.T[n]              # perturbation beats rest
    motions, tensions = dyn.motions_table(run), dyn.tension_table(run)
    dyn.mark_slack(run, motions, tensions)
    flagged = {r["node"] for r in motions if r["slack"]}
    assert flagged == {n for s in segs for n in (s - 1, s) if 1 <= n <= 9}
    assert [r["slack"] for r in tensions] == [False, 5 in segs, True]
    assert "not valid" in dyn.slack_text(slack)
    taut = dyn.run_periodic(dyn.build_case_model("A", height=50.0, period=16.0))
    assert dyn.slack_segments(taut) == [] and dyn.slack_text([]) == ""

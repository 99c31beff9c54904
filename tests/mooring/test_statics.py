"""Phase I statics of TR65-79: physics checks and agreement with the printed pages.

``pytest tests/mooring/test_statics.py -s`` prints the per-page error table.
"""
import math

import numpy as np
import pytest

from analogsim.mooring import statics as st

# ---------------------------------------------------------------------------------------------
# helpers
# ---------------------------------------------------------------------------------------------


def toy_constants(speed_a=None, weight=0.4):
    """Constants with a simple current (or none) and a fixed buoy drag, independent of the fit."""
    c = st.Constants()
    c.ropes["STEEL_0.5"] = dict(diameter_in=0.5, strength_lb=20000.0, weight_lb_ft=weight)
    c.ropes["NYLON_0.5"] = dict(diameter_in=0.5, strength_lb=7200.0, weight_lb_ft=0.007)
    if speed_a is None:
        c.currents["A"] = st.CurrentProfile((0.0, 18000.0), (0.0, 0.0))
    else:
        c.currents["A"] = st.CurrentProfile(*speed_a)
    c.profiles = {3: dict(basic="A")}
    c.buoy_drag = dict(groups={"3/STEEL_0.5/18000": 0.0, "3/NYLON_0.5/18000": 0.0,
                               "3/STEEL_0.5/6000": 0.0})
    return c


GULF = ((0, 300, 900, 2250, 4500, 18000), (3.0, 3.0, 2.0, 0.8, 0.05, 0.0))


def reference_forces(y, coef, t1):
    """A deliberately plain, loop-by-loop transcription of eqs 3-9, 12-16 (for cross-checks)."""
    N = coef.nseg
    x = coef.x
    th, s = [None] * (N + 1), [0.0] * (N + 2)
    for n in range(1, N + 1):
        dh = x[n] - x[n - 1]
        th[n] = math.atan((y[n - 1] - y[n]) / dh)                        # eq 5
        s[n] = math.hypot(dh, y[n - 1] - y[n])                            # eq 7
    Qy, Qx, W = [0.0] * (N + 1), [0.0] * (N + 1), [0.0] * (N + 1)
    for n in range(0, N + 1):
        if n >= 1:       # lower half of segment n: (1 - a_n) D_n, D_n = D'_n cos th_n
            Dl = coef.L[n - 1] * math.cos(th[n])
            Qy[n] += Dl * math.cos(th[n])
            Qx[n] += Dl * math.sin(th[n])
        if n < N:        # upper half of segment n+1: a_{n+1} D_{n+1}
            Du = coef.U[n] * math.cos(th[n + 1])
            Qy[n] += Du * math.cos(th[n + 1])
            Qx[n] += Du * math.sin(th[n + 1])
        w_lo = coef.w[n - 1] if n >= 1 else 0.0
        w_up = coef.w[n] if n < N else 0.0
        W[n] = 0.5 * (s[n] * w_lo + s[n + 1] * w_up) + coef.w_obj[n]       # eq 6
    V, H = [0.0] * (N + 1), [0.0] * (N + 1)
    V[1] = t1 * math.cos(th[1])
    H[1] = t1 * math.sin(th[1])
    for n in range(1, N):
        V[n + 1] = V[n] - W[n] - Qx[n]                                     # eq 3
        H[n + 1] = V[n + 1] * math.tan(th[n + 1])                          # eq 4
    F = [-H[1] + Qy[0] + coef.d_b] + [H[n] - H[n + 1] + Qy[n] for n in range(1, N)]  # eq 1
    return dict(H=np.array(H[1:]), V=np.array(V[1:]), Qy=np.array(Qy), Qx=np.array(Qx),
                W=np.array(W), residual=np.array(F))


# ---------------------------------------------------------------------------------------------
# physics
# ---------------------------------------------------------------------------------------------


def test_zero_current_hangs_vertical_and_tension_drops_by_weight():
    c = toy_constants()
    case = st.Case("STEEL", 0.5, 3, 18000, 10000)
    coef = st.coefficients(case, c)
    assert np.allclose(coef.U, 0) and np.allclose(coef.L, 0) and coef.d_b == 0
    sol = st.solve(coef, case.t1_lb)
    assert np.allclose(sol.y, 0.0, atol=1e-9)
    tab = st.reduce_table(sol, buoy_row="report")
    dh = np.diff(coef.x)
    # eq 3 with Q_x = 0: T_{n+1} = T_n - W_n, W_n = w (dh_n + dh_{n+1})/2 + 30
    for n in range(1, 10):
        w_n = 0.4 * 0.5 * (dh[n - 1] + dh[n]) + 30.0
        assert tab.tension[n] - tab.tension[n + 1] == pytest.approx(w_n, rel=1e-12)
    assert tab.tension[0] == pytest.approx(10000 + 0.4 * 150, rel=1e-12)     # eq 18
    assert tab.t_anchor == pytest.approx(tab.tension[10] - 0.4 * 150, rel=1e-12)  # eq 20
    assert np.allclose(tab.theta_deg, 0) and tab.theta_anchor_deg == 0
    assert tab.length[0] == pytest.approx(18000.0)


def test_newton_and_march_agree_and_balance_vanishes():
    c = toy_constants(GULF)
    c.buoy_drag["groups"]["3/STEEL_0.5/18000"] = 450.0
    for t1 in (20000.0, 14000.0, 11000.0):
        coef = st.coefficients(st.Case("STEEL", 0.5, 3, 18000, t1), c)
        y_march = st.march(coef, t1)
        sol = st.solve(coef, t1, y0=np.zeros(11))           # Newton from the vertical rope
        assert sol.iterations > 0
        assert np.allclose(sol.y, y_march, rtol=1e-7, atol=1e-6)
        assert sol.residual_norm < 1e-6 * t1
        f = st.forces(sol.y, coef, t1)
        assert np.all(f["V"] > 0) and np.all(np.diff(sol.y) < 0)   # leaning downstream


def test_vectorised_equations_match_plain_transcription():
    c = toy_constants(GULF)
    c.buoy_drag["groups"]["3/STEEL_0.5/18000"] = 400.0
    coef = st.coefficients(st.Case("STEEL", 0.5, 3, 18000, 12000), c)
    rng = np.random.default_rng(1)
    for _ in range(3):
        y = np.concatenate([np.sort(rng.uniform(0, 9000, 10))[::-1], [0.0]])
        ref = reference_forces(y, coef, 12000.0)
        got = st.forces(y, coef, 12000.0)
        for k in ("H", "V", "Qy", "Qx", "W", "residual"):
            assert np.allclose(got[k], ref[k], rtol=1e-12, atol=1e-9), k


def test_tension_at_node_follows_the_chain():
    c = toy_constants(GULF)
    c.buoy_drag["groups"]["3/STEEL_0.5/18000"] = 500.0
    case = st.Case("STEEL", 0.5, 3, 18000, 12000)
    sol = st.solve_case(case, c)
    f = sol.forces
    tab = st.reduce_table(sol, buoy_row="report")
    assert tab.tension[1] == pytest.approx(12000.0, rel=1e-12)          # T1 is the input
    for n in range(1, 10):                                                # eqs 3-4
        v_next = f["V"][n - 1] - f["W"][n] - f["Qx"][n]
        assert f["V"][n] == pytest.approx(v_next, rel=1e-12)
        assert tab.tension[n + 1] == pytest.approx(math.hypot(v_next, v_next *
                                                              f["tan"][n]), rel=1e-10)
    # horizontal balance node by node: H_{n+1} = H_n + Q_yn (eq 1, zero acceleration)
    assert np.allclose(np.diff(f["H"]), f["Qy"][1:-1], rtol=1e-9, atol=1e-6)
    # buoy (eqs 17-18): T0 sin th0 = D_B, T0 cos th0 = B = T1 cos th1 + Q_x0 + W_0
    t0, th0 = tab.tension[0], math.radians(tab.theta_deg[0])
    assert t0 * math.sin(th0) == pytest.approx(500.0, rel=1e-9)
    assert t0 * math.cos(th0) == pytest.approx(f["V"][0] + f["Qx"][0] + f["W"][0], rel=1e-12)
    # anchor (eqs 19-20)
    ha = f["H"][-1] + f["Qy"][-1]
    va = f["V"][-1] - f["W"][-1] - f["Qx"][-1]
    assert tab.t_anchor == pytest.approx(math.hypot(ha, va), rel=1e-12)
    # horizontal anchor force = buoy drag + all current drag (Q_y summed over the nodes)
    assert ha == pytest.approx(500.0 + f["Qy"].sum(), rel=1e-9)


def test_mirror_and_homogeneity():
    # no current: a buoy drag to -y gives the mirror image
    c = toy_constants()
    coef = st.coefficients(st.Case("STEEL", 0.5, 3, 18000, 8000), c, d_b=300.0)
    y_pos = st.solve(coef, 8000.0).y
    y_neg = st.solve(coef.replace(d_b=-300.0), 8000.0, y0=-y_pos).y
    assert np.allclose(y_neg, -y_pos, rtol=1e-9, atol=1e-9)
    assert np.all(np.diff(y_pos) < 0)
    # all forces doubled: the same shape (the equations are homogeneous in force)
    c2 = toy_constants(GULF)
    coef = st.coefficients(st.Case("STEEL", 0.5, 3, 18000, 14000), c2, d_b=300.0)
    dbl = coef.replace(w=2 * coef.w, w_obj=2 * coef.w_obj, U=2 * coef.U, L=2 * coef.L, d_b=600.0)
    assert np.allclose(st.march(dbl, 28000.0), st.march(coef, 14000.0), rtol=1e-10)
    # more buoy drag or more current -> larger offset; more tension -> smaller offset
    y0 = st.march(coef, 14000.0)[0]
    assert st.march(coef.replace(d_b=400.0), 14000.0)[0] > y0
    assert st.march(coef.replace(U=1.2 * coef.U, L=1.2 * coef.L), 14000.0)[0] > y0
    assert st.march(coef, 16000.0)[0] < y0


def test_current_profile_integral_is_exact():
    prof = st.CurrentProfile((0, 500, 500, 2000), (0.5, 0.5, 0.0, 1.0))   # a step at 500 ft
    xs = np.linspace(0, 2500, 250001)
    v = prof.speed(xs) * st.KNOT_FT_S
    num = np.trapezoid(v ** 2, xs) if hasattr(np, "trapezoid") else np.trapz(v ** 2, xs)
    assert prof.integral_v2(0.0, 2500.0) == pytest.approx(num, rel=1e-4)
    assert prof.integral_v2(100.0, 400.0) == pytest.approx(300 * (0.5 * st.KNOT_FT_S) ** 2)
    assert prof.speed(500.0) == 0.0 and prof.speed(499.999) == pytest.approx(0.5)


def test_slack_rope_is_reported():
    c = toy_constants(weight=0.4)
    with pytest.raises(st.StaticsError):
        st.solve_case(st.Case("STEEL", 0.5, 3, 18000, 5000), c)       # weighs ~7,500 lb
    coef = st.coefficients(st.Case("STEEL", 0.5, 3, 18000, 5000), c)
    assert np.all(np.isnan(st.march(coef, 5000.0, slack="nan")[:-1]))


def test_tangency_tension_separates_solvable_from_slack():
    c = toy_constants(GULF)
    c.buoy_drag["groups"]["3/STEEL_0.5/18000"] = 450.0
    coef = st.coefficients(st.Case("STEEL", 0.5, 3, 18000, 20000), c)
    t_min = st.tangency_tension(coef, 20000.0)
    assert 7000 < t_min < 20000
    st.march(coef, t_min * 1.001)
    with pytest.raises(st.StaticsError):
        st.march(coef, t_min * 0.999)
    # just above tangency the bottom segment lies far over
    y = st.march(coef, t_min * 1.0001)
    assert math.degrees(math.atan((y[9] - y[10]) / 300.0)) > 60


def test_four_segment_state_divides_rope_equally():
    c = toy_constants(GULF)
    c.buoy_drag["groups"]["3/STEEL_0.5/18000"] = 450.0
    sol = st.solve_case(st.Case("STEEL", 0.5, 3, 18000, 10000), c)
    fs = st.four_segment_state(sol)
    total = sol.forces["s"].sum()
    assert np.allclose(np.diff(fs["arc_from_buoy"]), total / 4)
    assert fs["x"][0] == 0 and fs["x"][-1] == 18000 and fs["y"][-1] == 0
    assert np.all(fs["secant"] <= total / 4 + 1e-9)


# ---------------------------------------------------------------------------------------------
# agreement with the printed pages (acceptance bars of the issue)
# ---------------------------------------------------------------------------------------------

BAR = {2: 10.0, 3: 2.0, 4: 2.0, 5: 2.0}


@pytest.fixture(scope="module")
def page_results():
    try:
        pages = st.load_pages()
    except FileNotFoundError:
        pytest.skip("static_pages.csv not available")
    consts = st.load_constants()
    out = []
    for k, pg in sorted(pages.items()):
        case = pg.case("printed")
        try:
            sol = st.solve_case(case, consts)
        except st.StaticsError as e:
            out.append(dict(page=k, profile=pg.profile, error=str(e), y_max_pct=math.inf))
            continue
        cmp_ = st.compare(st.reduce_table(sol, buoy_row="printed"), pg)
        out.append(dict(cmp_, profile=pg.profile, rope=pg.rope, depth=pg.depth_ft,
                        t1=case.t1_lb, ymax=pg.max_offset,
                        carry=bool(sol.coef.meta.get("carryover"))))
    print("\npage rope       prof depth     T1   ymax | y max% y rms% | L max% | T max% |"
          " TA err% | thA err | carried-over pot")
    for r in out:
        if "error" in r:
            print(f"{r['page']:4d} no solution: {r['error']}")
            continue
        print(f"{r['page']:4d} {r['rope']:10s} {r['profile']:4d} {r['depth']:5.0f} "
              f"{r['t1']:6.0f} {r['ymax']:6.0f} | {r['y_max_pct']:6.2f} {r['y_rms_pct']:6.2f} |"
              f" {r['length_max_pct']:6.2f} | {r['tension_max_pct']:6.2f} |"
              f" {r['t_anchor_err_pct']:7.2f} | {r['theta_anchor_err_deg']:7.2f} |"
              f" {'yes' if r['carry'] else ''}")
    return out


@pytest.mark.parametrize("profiles", [(2,), (3, 4, 5)])
def test_printed_pages_meet_the_bars(page_results, profiles):
    sel = [r for r in page_results if r["profile"] in profiles]
    ok = [r for r in sel if r["y_max_pct"] <= BAR[r["profile"]]]
    print(f"profiles {profiles}: {len(ok)}/{len(sel)} pages within the bar; failing: "
          f"{[r['page'] for r in sel if r not in ok]}")
    assert len(sel) > 0
    assert len(ok) >= math.ceil(0.9 * len(sel))


def test_printed_pages_tensions(page_results):
    """Tensions are part of the model too: every solvable page within 5 % of T1 (the slack
    nylon page 21, T1 = 459 lb, is the worst: about 20 lb), 90 % of them within 1 %."""
    errs = [r["tension_max_pct"] for r in page_results if "error" not in r]
    assert max(errs) < 5.0
    assert sum(e <= 1.0 for e in errs) >= math.ceil(0.9 * len(errs))

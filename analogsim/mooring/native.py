"""The digital pre-run's RK4 (:func:`analogsim.mooring.dynamics.rk4`) compiled by numba.

The pre-run integrates the perturbation equations of the lumped rope (the Appendix of TR65-79,
eqs. 40, 48-60, 72-74, as :func:`dynamics.rhs` writes them) for whole wave periods, for a
batch of runs at once (the Newton shooting's finite-difference Jacobian is 4M runs per wave
height). With numpy every RK stage is a handful of array calls on 36 x 37 numbers, and the
per-call overhead dominates; here the stages, the steps and the batch columns run in one
compiled loop, the batch innermost in every line (several columns per instruction, each with
the arithmetic of a run alone: a column's numbers do not depend on the batch it is in). Per
moving node n (index i = n - 1) and segment n (index j = n - 1)::

    dy_j = y'_{n-1} - y'_n,   dx_j = x'_n - x'_{n-1}
    gy_j = a_n dy_j + b_n dx_j,   gx_j = -(b_n dy_j + c_n dx_j)              (eqs. 73-74)
    Fy_i = gy_i - gy_{i+1} + Qy'_i,   Fx_i = gx_i - gx_{i+1} + Qx'_i          (eq. 40)
    [y''; x''] = [[J K]; [K I]]^-1 [Fy; Fx]                                   (eq. 61)

with the drag Q' of eqs. 52-60 and the buoy ellipse of ``dynamics.excitation``. numba is the
field's standard JIT for numeric Python; where it is not installed, ``available()`` is False
and ``dynamics.rk4`` keeps its numpy path (``rhs_fast``), the reference these are tested
against (``tests/mooring/test_native.py``).
"""
from __future__ import annotations

import math

import numpy as np

from ..jit import njit  # None where numba is missing (numba's start-up once)


def available() -> bool:
    """True where numba is installed (the compiled pre-run is used)."""
    return njit is not None


def _buoy(t, P, ramp):
    """cos(w t), sin(w t) and the start-up ramp r(t) of the buoy ellipse (dynamics.excitation)."""
    w = 2.0 * math.pi / P
    r = 1.0
    if ramp > 0.0:
        uu = t / (P * ramp)
        if uu < 1.0:
            uu = max(uu, 0.0)
            r = uu * uu * (3.0 - 2.0 * uu)
    return math.cos(w * t), math.sin(w * t), r


def _deriv(cw, sw, r, y, out, H, ratio, sense, a, b, c, m00, m01, m11, sp, cp, kN, kT, Vc,
           qx0, qy0, drag, node1, s1, k1, sn1, cs1, X, Y, G):
    """d/dt of a batch of runs, column q of y (4M, B) the state [x'_1..x'_M, y'_1..y'_M,
    x._1..x._M, y._1..y._M] of a run at height H[q], its buoy at phase (cw, sw)[q] = (cos,
    sin)(w t), ramp r[q]; into out (4M, B). The batch is the innermost loop of every line (no
    branch inside it): the compiler runs it over several columns at once (SIMD), every column
    with the arithmetic of a run alone. X, Y (M+2, B), G (4, B): work space."""
    M = m00.shape[0]
    B = y.shape[1]
    for q in range(B):
        X[0, q] = -0.5 * H[q] * cw[q] * r[q]                  # node 0: the buoy ellipse
        Y[0, q] = sense * 0.5 * H[q] / ratio * sw[q] * r[q]
        X[M + 1, q] = 0.0                                     # node N: the anchor
        Y[M + 1, q] = 0.0
    for i in range(M):
        for q in range(B):
            X[i + 1, q] = y[i, q]
            Y[i + 1, q] = y[M + i, q]
    for q in range(B):                                        # segment 1 (eqs. 73-74)
        dy = Y[0, q] - Y[1, q]
        dx = X[1, q] - X[0, q]
        G[0, q] = a[0] * dy + b[0] * dx
        G[1, q] = -(b[0] * dy + c[0] * dx)
    for j in range(1, M + 1):
        i = j - 1
        fy = out[2 * M + i]                                   # F_y, F_x of node j (eq. 40)
        fx = out[3 * M + i]
        for q in range(B):                                    # G: segment j's, j - 1's on entry
            dy = Y[j, q] - Y[j + 1, q]
            dx = X[j + 1, q] - X[j, q]
            gy = a[j] * dy + b[j] * dx
            gx = -(b[j] * dy + c[j] * dx)
            fy[q] = G[0, q] - gy
            fx[q] = G[1, q] - gx
            G[0, q] = gy
            G[1, q] = gx
        if i == 0 and node1:
            for q in range(B):
                dy0 = Y[0, q] - Y[1, q]
                dx0 = X[1, q] - X[0, q]
                extra = k1 * dy0 * dy0 / (2.0 * s1 * s1)
                Tp1 = k1 * (dy0 * sn1 + dx0 * cs1) / s1 + extra
                thp1 = (dy0 * cs1 - dx0 * sn1) / s1
                fy[q] += extra * sn1 + Tp1 * thp1 * cs1
                fx[q] -= extra * cs1
        if drag:
            for q in range(B):
                xd = y[2 * M + i, q]
                yr = y[3 * M + i, q] - Vc[i]
                VT = yr * sp[i] - xd * cp[i]
                VN = yr * cp[i] + xd * sp[i]
                DN = kN[i] * abs(VN) * VN
                DT = kT[i] * abs(VT) * VT
                fx[q] += -DN * sp[i] + DT * cp[i] - qx0[i]
                fy[q] += -DN * cp[i] - DT * sp[i] - qy0[i]
        for q in range(B):
            Fy = fy[q]
            Fx = fx[q]
            out[2 * M + i, q] = m01[i] * Fy + m11[i] * Fx     # eq. 61
            out[3 * M + i, q] = m00[i] * Fy + m01[i] * Fx
    for i in range(2 * M):
        for q in range(B):
            out[i, q] = y[2 * M + i, q]


def _work(M, B):
    return np.empty((M + 2, B)), np.empty((M + 2, B)), np.empty((4, B))


def _rk4(t0, Y0, dt, nsteps, record_every, P, H, ratio, sense, ramp, a, b, c, m00, m01, m11,
         sp, cp, kN, kT, Vc, qx0, qy0, drag, node1, s1, k1, sn1, cs1):
    """Classical RK4 of every column of Y0 (ns, B), column b at height H[b]; the records
    (nsteps // record_every + 1, ns, B), the first the start. The buoy's phase is taken once
    per stage for the whole batch."""
    ns, B = Y0.shape
    M = m00.shape[0]
    nrec = nsteps // record_every + 1
    rec = np.empty((nrec, ns, B))
    y = Y0.copy()
    yt = np.empty((ns, B))
    ks = np.empty((4, ns, B))
    X, Yn, G = _work(M, B)
    cw = np.empty(B)
    sw = np.empty(B)
    rr = np.empty(B)
    rec[0] = Y0
    t = t0
    r = 1
    for k in range(1, nsteps + 1):
        for st in range(4):
            if st == 0:
                cs = _buoy(t, P, ramp)
                for i in range(ns):
                    for q in range(B):
                        yt[i, q] = y[i, q]
            elif st < 3:
                cs = _buoy(t + dt / 2, P, ramp)
                for i in range(ns):
                    for q in range(B):
                        yt[i, q] = y[i, q] + dt / 2 * ks[st - 1, i, q]
            else:
                cs = _buoy(t + dt, P, ramp)
                for i in range(ns):
                    for q in range(B):
                        yt[i, q] = y[i, q] + dt * ks[2, i, q]
            cw[:] = cs[0]
            sw[:] = cs[1]
            rr[:] = cs[2]
            _deriv(cw, sw, rr, yt, ks[st], H, ratio, sense, a, b, c, m00, m01, m11, sp, cp, kN,
                   kT, Vc, qx0, qy0, drag, node1, s1, k1, sn1, cs1, X, Yn, G)
        for i in range(ns):
            for q in range(B):
                y[i, q] = y[i, q] + dt / 6 * (ks[0, i, q] + 2 * ks[1, i, q] + 2 * ks[2, i, q]
                                              + ks[3, i, q])
        t = t0 + k * dt
        if k % record_every == 0:
            rec[r] = y
            r += 1
    return rec


def _rates(ts, S, P, H, ratio, sense, ramp, a, b, c, m00, m01, m11, sp, cp, kN, kT, Vc, qx0,
           qy0, drag, node1, s1, k1, sn1, cs1):
    """d/dt of one run's state at each of the times ``ts``: rows of S (nt, ns) -> (nt, ns),
    the times as the columns of one batch."""
    nt, ns = S.shape
    M = m00.shape[0]
    out = np.empty((ns, nt))
    X, Yn, G = _work(M, nt)
    cw = np.empty(nt)
    sw = np.empty(nt)
    rr = np.empty(nt)
    for k in range(nt):
        cw[k], sw[k], rr[k] = _buoy(ts[k], P, ramp)
    _deriv(cw, sw, rr, S.T.copy(), out, np.full(nt, H), ratio, sense, a, b, c, m00, m01, m11,
           sp, cp, kN, kT, Vc, qx0, qy0, drag, node1, s1, k1, sn1, cs1, X, Yn, G)
    return out.T.copy()


# The stage functions inlined into the loop and numpy's division semantics (no zero checks:
# every divisor is a period, a ratio or a segment length, never 0): twice as fast, and the
# same arithmetic (no fastmath: every result bit for bit as before; the batch innermost, the
# Newton's 108-column batches twice as fast again, the numbers unchanged).
if njit is not None:
    _buoy = njit(cache=True, nogil=True, error_model="numpy", inline="always")(_buoy)
    _deriv = njit(cache=True, nogil=True, error_model="numpy", inline="always")(_deriv)
    _work = njit(cache=True, nogil=True, inline="always")(_work)
    _rk4 = njit(cache=True, nogil=True, error_model="numpy")(_rk4)
    _rates = njit(cache=True, nogil=True, error_model="numpy")(_rates)


def _model_args(cm):
    """The case model's numbers as ``_rk4`` and ``_rates`` take them (after the heights)."""
    f = cm.fast()
    ex = cm.excitation
    col = lambda v: np.ascontiguousarray(np.asarray(v, float).reshape(-1))  # noqa: E731
    return (float(ex.ratio), float(ex.sense), float(ex.ramp_periods or 0.0),
            col(f["a"]), col(f["b"]), col(f["c"]), col(f["m00"]), col(f["m01"]),
            col(f["m11"]), col(f["sp"]), col(f["cp"]), col(f["kN"]), col(f["kT"]),
            col(f["Vc"]), col(f["qx0"]), col(f["qy0"]), bool(cm.drag),
            bool(cm.node1_higher_order), f["s1"], f["kap1"], f["sin1"], f["cos1"])


def rk4(cm, t0, y0, dt, nsteps, record_every=1):
    """:func:`dynamics.rk4` (same arguments and result) on the compiled loop. The excitation's
    period is one number; its height one number or one per batch column."""
    ex = cm.excitation
    y = np.array(y0, float)
    one = y.ndim == 1
    Y0 = np.ascontiguousarray(y[:, None] if one else y)
    H = np.broadcast_to(np.asarray(ex.height, float), (Y0.shape[1],)).copy()
    rec = _rk4(float(t0), Y0, float(dt), int(nsteps), int(record_every), float(ex.period), H,
               *_model_args(cm))
    ts = float(t0) + dt * np.arange(0, nsteps + 1, record_every)
    return ts, (rec[:, :, 0] if one else rec)


def rates(cm, ts, states):
    """``dynamics.rhs_fast`` of one run (one height) at each time of ``ts``: states (nt, 4M)
    -> (nt, 4M), on the compiled stage function where numba is installed (the same
    equations, equal within rounding), else ``rhs_fast`` time by time."""
    from . import dynamics as dyn
    ts = np.ascontiguousarray(np.asarray(ts, float))
    S = np.ascontiguousarray(np.asarray(states, float))
    ex = cm.excitation
    if not available() or np.ndim(ex.period) or np.size(ex.height) != 1:
        return np.array([dyn.rhs_fast(t, s, cm) for t, s in zip(ts, S)])
    return _rates(ts, S, float(ex.period), float(np.asarray(ex.height, float).reshape(-1)[0]),
                  *_model_args(cm))

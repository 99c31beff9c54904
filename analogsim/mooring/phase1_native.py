"""The design's digital relaxation (:func:`phase1_relax.relax_many`) compiled by numba.

The digital run of the Figure 24 circuit's relaxation is RK4 on the rope's node velocities
``u`` and segment projections ``dy`` (and the lagged lengths ``s`` of the square-root
integrators), with the forces of :func:`statics.forces` at every stage. With numpy every
stage is some sixty array calls on a few rows of 10 numbers and the per-call cost is all of
it; here each run steps alone in one compiled loop, element by element the arithmetic of the
numpy path (``phase1_relax._relax_rows``, the reference these are tested against,
``tests/mooring/test_phase1_native.py``), so the two give the same designs. Per run, segment
k = 0..N-1 (segment k+1 of the report) and node k = 0..N::

    y_k = sum_(j >= k) dy_j,  y_N = 0;   c = dh / s,  sn = dy / s,  s = sqrt(dh^2 + dy^2)
    Qy_k = L_(k-1) c_(k-1)^2 + U_k c_k^2,   Qx_k = +-L_(k-1) sn c + U_k sn_k c_k
    W_k = (w s_(k-1) + w s_k) / 2 + W_obj,k,   V_0 = T1 c_0,  V_k = V_0 - sum (W + Qx)_(1..k)
    H_k = V_k dy_k / dh_k;   F_0 = -H_0 + Qy_0 + D_B,  F_k = H_(k-1) - H_k + Qy_k
    m u' = F - gamma m u,   dy' = P u,   s' = q (dh^2 + dy^2 - s^2)  (lagged segments)

numba is the field's standard JIT for numeric Python; where it is not installed,
``available()`` is False and ``relax_many`` keeps its numpy path.
"""
from __future__ import annotations

import math

import numpy as np

from ..jit import njit  # None where numba is missing (numba's start-up once)


def available() -> bool:
    """True where numba is installed (the compiled relaxation is used)."""
    return njit is not None


def _nanmax(a, b):
    """np.maximum: NaN wins."""
    if a != a or b != b:
        return math.nan
    return a if a >= b else b


def _forces(b, n, D, ss, dh, w, w_obj, U, L, d_b, sign, t1, lagged, y, fy, s, c, sn,
            Qy, Qx, W, V, H, T, F):
    """statics.forces (with the lagged lengths, phase1_relax.forces_lagged_s) of run b at
    projections D into the work arrays; -> (H0, V0, HA, VA)."""
    y[n] = 0.0
    acc = D[n - 1]
    y[n - 1] = acc
    for k in range(n - 2, -1, -1):
        acc = acc + D[k]
        y[k] = acc
    for k in range(n):
        fy[k] = y[k] - y[k + 1]
        sg = math.sqrt(dh[b, k] * dh[b, k] + fy[k] * fy[k])
        c[k] = dh[b, k] / sg
        sn[k] = fy[k] / sg
        s[k] = ss[k] if lagged[b, k] else sg
    for k in range(n + 1):
        c2u = U[b, k] * (c[k] * c[k]) if k < n else 0.0
        c2l = L[b, k - 1] * (c[k - 1] * c[k - 1]) if k > 0 else 0.0
        xu = U[b, k] * sn[k] * c[k] if k < n else 0.0
        xl = sign[b] * L[b, k - 1] * sn[k - 1] * c[k - 1] if k > 0 else 0.0
        Qy[k] = c2l + c2u
        Qx[k] = xl + xu
        wu = w[b, k] * s[k] if k < n else 0.0
        wl = w[b, k - 1] * s[k - 1] if k > 0 else 0.0
        W[k] = 0.5 * (wl + wu) + w_obj[b, k]
    V[0] = t1[b] * c[0]
    acc = 0.0
    for k in range(1, n):
        acc = (W[k] + Qx[k]) if k == 1 else acc + (W[k] + Qx[k])
        V[k] = V[0] - acc
    for k in range(n):
        H[k] = V[k] * (fy[k] / dh[b, k])
        T[k] = math.hypot(H[k], V[k])
    F[0] = -H[0] + Qy[0] + d_b[b]
    for k in range(1, n):
        F[k] = H[k - 1] - H[k] + Qy[k]
    return (H[0] - Qy[0], V[0] + Qx[0] + W[0], H[n - 1] + Qy[n], V[n - 1] - W[n] - Qx[n])


def _peaks(b, n, pk, first, fy, s, T, V, H, c, sn, W, Qx, four, uu):
    """The largest |value| of every quantity (phase1_relax._PEAK_KEYS, side by side)."""
    o = 0
    for arr in (fy, s, T, V, H):
        for k in range(n):
            pk[b, o + k] = abs(arr[k]) if first else _nanmax(pk[b, o + k], abs(arr[k]))
        o += n
    for k in range(n):
        a = abs(c[k] * c[k])
        pk[b, o + k] = a if first else _nanmax(pk[b, o + k], a)
        a = abs(sn[k] * c[k])
        pk[b, o + n + k] = a if first else _nanmax(pk[b, o + n + k], a)
    o += 2 * n
    for k in range(n + 1):
        a = abs(W[k] + Qx[k])
        pk[b, o + k] = a if first else _nanmax(pk[b, o + k], a)
    o += n + 1
    for k in range(4):
        pk[b, o + k] = abs(four[k]) if first else _nanmax(pk[b, o + k], abs(four[k]))
    o += 4
    for k in range(n):
        pk[b, o + k] = abs(uu[k]) if first else _nanmax(pk[b, o + k], abs(uu[k]))


def _relax(node, dh, w, w_obj, U, L, d_b, sign, t1, m, gamma, h, t_max, record, q, dref,
           s_ref, stop_rel, use_stop, use_settle, ady, av, as_, tol, pk, out_t, settle, steps,
           flags, y_out):
    """Every run b to its end (phase1_relax._relax_rows, run by run): t, settle, steps,
    flags (diverged, slack), y and the peaks pk written per run."""
    B, n = dh.shape
    lagged = q > 0.0
    wk = np.empty((12, n + 1))  # the forces' work arrays
    y, fy, s, c, sn, V, H, T, F, Qy, Qx, W = (wk[0], wk[1], wk[2], wk[3], wk[4], wk[5], wk[6],
                                              wk[7], wk[8], wk[9], wk[10], wk[11])
    X = np.empty((18, n))  # dy, u, sl; 4 stages of (dy', u', s'); the stage's point
    for b in range(B):
        dy, u, sl = X[0], X[1], X[2]
        for k in range(n):
            dy[k] = 0.0
            u[k] = 0.0
            sl[k] = dh[b, k]
        four = _forces(b, n, dy, sl, dh, w, w_obj, U, L, d_b, sign, t1, lagged, y, fy,
                       s, c, sn, Qy, Qx, W, V, H, T, F)
        _peaks(b, n, pk, True, fy, s, T, V, H, c, sn, W, Qx, four, u)
        t, nst, st, div, slk = 0.0, 0, math.nan, False, False
        hb = h[b]
        dref_max = 0.0
        for k in range(n):
            dref_max = _nanmax(dref_max, abs(dref[b, k])) if k else abs(dref[b, k])
        while t < t_max[b] - 1e-12:
            for i in range(4):  # RK4 stages: the point, then its rates into X[3 + 3i ...]
                pd, pu, ps = X[15], X[16], X[17]
                fr = 0.0 if i == 0 else (hb if i == 3 else hb / 2)
                for k in range(n):
                    pd[k] = dy[k] if i == 0 else dy[k] + fr * X[3 * i, k]
                    pu[k] = u[k] if i == 0 else u[k] + fr * X[3 * i + 1, k]
                    ps[k] = sl[k] if i == 0 else sl[k] + fr * X[3 * i + 2, k]
                four = _forces(b, n, pd, ps, dh, w, w_obj, U, L, d_b, sign, t1, lagged,
                               y, fy, s, c, sn, Qy, Qx, W, V, H, T, F)
                ok = True
                for k in range(n):
                    if not math.isfinite(F[k]):
                        ok = False
                if record[b] and ok:
                    _peaks(b, n, pk, False, fy, s, T, V, H, c, sn, W, Qx, four, pu)
                rd, ru, rs = X[3 + 3 * i], X[4 + 3 * i], X[5 + 3 * i]
                for k in range(n):
                    rd[k] = (pu[k] - pu[k + 1] if k < n - 1 else pu[k]) if node else pu[k]
                    ru[k] = F[k] / m[b, k] - gamma[b, k] * pu[k]
                    rs[k] = (q[b, k] * (dh[b, k] * dh[b, k] + pd[k] * pd[k] - ps[k] * ps[k])
                             if lagged[b, k] else 0.0)
            sx = hb / 6
            fin = True
            for j in range(3):
                for k in range(n):
                    X[j, k] = X[j, k] + sx * (X[3 + j, k] + 2 * X[6 + j, k] + 2 * X[9 + j, k]
                                              + X[12 + j, k])
                    if not math.isfinite(X[j, k]):
                        fin = False
            t = t + hb
            nst += 1
            if not fin:
                div, st = True, math.nan
                break
            four = _forces(b, n, dy, sl, dh, w, w_obj, U, L, d_b, sign, t1, lagged, y,
                           fy, s, c, sn, Qy, Qx, W, V, H, T, F)
            gone = False
            for k in range(n):
                if not (V[k] > 0.0 and math.isfinite(V[k])):
                    gone = True
            if gone:
                div, slk, st = True, True, math.nan
                break
            if record[b]:
                _peaks(b, n, pk, False, fy, s, T, V, H, c, sn, W, Qx, four, u)
            emax = 0.0
            for k in range(n):
                e = abs(dy[k] - dref[b, k])
                emax = e if k == 0 else _nanmax(emax, e)
            if use_stop[b] and emax < stop_rel[b] * dref_max:
                break
            if use_settle[b]:
                w1, w2, w3 = 0.0, 0.0, 0.0
                for k in range(n):
                    a1 = abs(dy[k] - dref[b, k]) * ady[b, k]
                    a2 = abs(u[k]) * av[b, k]
                    a3 = abs(sl[k] - s_ref[b, k]) * as_[b, k] if lagged[b, k] else 0.0
                    w1 = a1 if k == 0 else _nanmax(w1, a1)
                    w2 = a2 if k == 0 else _nanmax(w2, a2)
                    w3 = a3 if k == 0 else _nanmax(w3, a3)
                worst = _nanmax(_nanmax(w1, w2), w3)
                inside = worst < tol[b]
                if inside and st != st:
                    st = t
                if not inside:
                    st = math.nan
                if inside and (not record[b] or t > 1.3 * st + 10 * hb):
                    break
        out_t[b], settle[b], steps[b] = t, st, nst
        flags[b, 0], flags[b, 1] = div, slk
        acc = dy[n - 1]
        y_out[b, n - 1] = acc
        for k in range(n - 2, -1, -1):
            acc = acc + dy[k]
            y_out[b, k] = acc


if njit is not None:
    _nanmax = njit(cache=True, nogil=True, error_model="numpy", inline="always")(_nanmax)
    _forces = njit(cache=True, nogil=True, error_model="numpy")(_forces)
    _peaks = njit(cache=True, nogil=True, error_model="numpy")(_peaks)
    _relax = njit(cache=True, nogil=True, error_model="numpy")(_relax)


#: the arrays of ``_relax`` after the coupling flag, in its order
_ARGS = ("dh", "w", "w_obj", "U", "L", "d_b", "sign", "t1", "m", "gamma", "h", "t_max", "record",
         "q", "dref", "s_ref", "stop_rel", "use_stop", "use_settle", "ady", "av", "as_", "tol")


def relax_rows(rows):
    """The compiled relaxation of ``phase1_relax._relax_rows``: ``rows`` the arrays it builds
    (dict, one row a run), -> (t, settle, steps, diverged, slack, y, peaks (B, 9N + 5))."""
    B, n = rows["dh"].shape
    pk = np.zeros((B, 9 * n + 5))
    t, settle, steps = np.zeros(B), np.zeros(B), np.zeros(B, dtype=np.int64)
    flags, y = np.zeros((B, 2), dtype=np.bool_), np.zeros((B, n))
    f64 = {k: np.ascontiguousarray(v, dtype=float) for k, v in rows.items() if k != "node"}
    _relax(bool(rows["node"]), *(f64[k] for k in _ARGS), pk, t, settle, steps, flags, y)
    return t, settle, steps, flags[:, 0], flags[:, 1], y, pk


"""Rest states (Phase I static solutions) for the dynamic cases A-L of TR65-79.

The Phase II perturbation study (report Appendix, "Perturbation analysis of the motion of a buoy
mooring rope") linearises about the static rope shape of a reference page of Phase I ("Cable
configurations and tensions"). Table 9 names, per dynamic case, the page, the material and the
number of segments used on the analog computer:

    case page material depth segments tension profile
    A    6    STEEL    18000  10      10000   3
    ...  (``dynamic_cases.csv``)

This module turns a page of ``static_pages.csv`` into arrays for the dynamic model:

* **10-segment cases** use the printed nodes directly: node depths ``x`` (fixed depth grid),
  offsets ``y``, and per segment the tension ``T`` and the chord angle ``theta``.  The printed
  ``theta_deg`` is the chord angle of the segment just above the node (checked on page 6 to
  0.1 deg), so the angle is recomputed from the positions (it is also defined where the print is
  illegible); the printed angle is kept in ``theta_printed`` because the report's "rope angle"
  column of the node-motion tables is the mean of the *printed* static angles above and below.
* **4-segment cases** use the report's secant construction (report Sect. II, "Differences between
  ten-segment and four-segment rope shapes"): "corresponding 10-segment rope shapes were plotted on
  a large scale and divided into four equal lengths. Secants were then drawn between the five
  resultant nodal positions ... The length of the secant was taken to be equal to one-fourth of
  the total rope length."  Here the plotted curve is a shape-preserving (PCHIP) interpolation of
  the 10 printed nodes in arc length; the four nodes are placed at equal arc lengths; the
  segment length used by the dynamics is L/4 (``s``), the straight-line distance is ``chord``.
  The segment tension is the 10-segment tension interpolated at the secant's mid-length.

Indexing follows the report: nodes n = 0 (buoy) .. N (anchor depth); "segment n" (s_n) joins
node n-1 and node n, and T_n, theta_n are "the tension / angle of the rope just above node n".
Arrays of per-segment quantities therefore have length N+1 with element 0 holding the buoy-row
value of the print-out (T_0, theta_0) and ``s[0] = 0``.

Coordinates (report Fig. 26/27): x vertical, positive downward (depth); y horizontal, the offset
from the point above the anchor (positive downstream, toward the buoy).  With these,
``x_n - x_{n-1} = s_n cos(theta_n)`` and ``y_{n-1} - y_n = s_n sin(theta_n)``.
"""
from __future__ import annotations

import csv
import os
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np

__all__ = ["RestState", "DynamicCase", "load_dynamic_cases", "load_page", "rest_state",
           "secant_rest_state", "data_dir"]


def data_dir() -> Path:
    """Directory holding ``static_pages.csv``, ``dynamic_cases.csv``, ``node_motions.csv``.

    Search order: ``$ANALOGSIM_MOORING_DATA``; ``analogsim/mooring/data`` (if the transcriptions
    were copied into the package); ``/work/shared/data`` (the shared read-only transcriptions).
    """
    cands = []
    env = os.environ.get("ANALOGSIM_MOORING_DATA")
    if env:
        cands.append(Path(env))
    cands.append(Path(__file__).resolve().parent / "data")
    cands.append(Path("/work/shared/data"))
    for c in cands:
        if (c / "static_pages.csv").is_file():
            return c
    raise FileNotFoundError("static_pages.csv not found; set ANALOGSIM_MOORING_DATA")


def _f(v: str) -> float:
    try:
        return float(v)
    except (TypeError, ValueError):
        return float("nan")


@dataclass(frozen=True)
class DynamicCase:
    """One row of Table 9 (``dynamic_cases.csv``)."""
    case: str
    page: int
    material: str
    depth_ft: float
    segments: int
    tension_lb: float
    profile: int


def load_dynamic_cases(path: Path | None = None) -> dict[str, DynamicCase]:
    path = Path(path) if path else data_dir() / "dynamic_cases.csv"
    out = {}
    with open(path, newline="") as fh:
        for r in csv.DictReader(fh):
            out[r["case"]] = DynamicCase(r["case"], int(r["page"]), r["material"].upper(),
                                         float(r["depth_ft"]), int(r["segments"]),
                                         float(r["tension_lb"]), int(r["profile"]))
    return out


@dataclass(frozen=True)
class RestState:
    """A rest state: arrays indexed by node n = 0..N (see module docstring).

    x, y           node depth and horizontal offset (ft), node 0 = buoy, node N at the anchor depth
    length         rope length measured from the anchor (ft) at each node
    T              T[n] tension of segment n (lb), n = 1..N; T[0] = buoy-row tension (lb)
    theta          theta[n] angle of segment n from the vertical (rad, chord angle), theta[0] = theta[1]
    theta_printed  printed angle (rad), NaN where illegible (10-segment pages only)
    s              s[n] segment length used in the dynamics (ft), s[0] = 0
    chord          straight-line node distance (ft) (equals s for 10 segments)
    """
    page: int
    material: str
    diameter_in: float
    profile: int
    depth_ft: float
    t1_lb: float
    segments: int
    x: np.ndarray
    y: np.ndarray
    length: np.ndarray
    T: np.ndarray
    theta: np.ndarray
    theta_printed: np.ndarray
    s: np.ndarray
    chord: np.ndarray
    T_anchor: float = float("nan")
    theta_anchor: float = float("nan")
    case: str | None = None
    source: "RestState | None" = field(default=None, repr=False, compare=False)
    notes: tuple = ()

    @property
    def N(self) -> int:
        return self.segments

    @property
    def total_length(self) -> float:
        return float(np.sum(self.s[1:]))

    def node_rope_angle_deg(self) -> np.ndarray:
        """The report's "rope angle" of nodes 1..N-1: mean of static angles above and below (deg).

        Uses the printed angles where legible (10 segments), the chord angles otherwise."""
        th = np.where(np.isfinite(self.theta_printed), self.theta_printed, self.theta)
        return np.degrees(0.5 * (th[1:-1] + th[2:]))


@lru_cache(maxsize=8)
def _all_rows(path: str):
    with open(path, newline="") as fh:
        return tuple(csv.DictReader(fh))


def _page_rows(page: int, path: Path | None = None):
    path = Path(path) if path else data_dir() / "static_pages.csv"
    rows = [dict(r) for r in _all_rows(str(path)) if int(r["page"]) == int(page)]
    if not rows:
        raise KeyError(f"page {page} not in {path}")
    return rows


def load_page(page: int, path: Path | None = None) -> RestState:
    """A printed 10-segment static solution as a RestState."""
    rows = _page_rows(page, path)
    nodes = [r for r in rows if r["node"] != "anchor"]
    anchor = [r for r in rows if r["node"] == "anchor"]
    nodes.sort(key=lambda r: int(r["node"]))
    r0 = nodes[0]
    x = np.array([_f(r["x_ft"]) for r in nodes])
    y = np.array([_f(r["y_ft"]) for r in nodes])
    L = np.array([_f(r["length_ft"]) for r in nodes])
    T = np.array([_f(r["tension_lb"]) for r in nodes])
    thp = np.radians(np.array([_f(r["theta_deg"]) for r in nodes]))
    notes = []
    N = len(nodes) - 1
    # illegible offsets: interpolate in depth (none of the Table 9 pages needs this)
    if np.any(~np.isfinite(y)):
        ok = np.isfinite(y)
        y = np.interp(x, x[ok], y[ok])
        notes.append("y interpolated where illegible")
    dx = np.diff(x)
    dy = -np.diff(y)
    chord = np.concatenate([[0.0], np.hypot(dx, dy)])
    theta = np.concatenate([[np.nan], np.arctan2(dy, dx)])
    theta[0] = theta[1]
    # rope length from the anchor: recompute from chords where illegible
    cum = np.zeros(N + 1)
    for n in range(N - 1, -1, -1):
        cum[n] = cum[n + 1] + chord[n + 1]
    L = np.where(np.isfinite(L), L, cum)
    # illegible tensions: interpolate in rope length (segment tension varies smoothly)
    if np.any(~np.isfinite(T[1:])):
        ok = np.isfinite(T)
        ok[0] = False
        idx = np.arange(N + 1)
        T[1:] = np.interp(idx[1:], idx[ok], T[ok])
        notes.append("tension interpolated where illegible")
    if not np.isfinite(T[0]):
        T[0] = T[1]
        notes.append("T0 illegible, set to T1")
    Ta = _f(anchor[0]["tension_lb"]) if anchor else float("nan")
    tha = np.radians(_f(anchor[0]["theta_deg"])) if anchor else float("nan")
    return RestState(page=int(page), material=r0["material"].upper(), diameter_in=_f(r0["diameter_in"]),
                     profile=int(r0["profile"]), depth_ft=_f(r0["depth_ft"]), t1_lb=_f(r0["t1_lb"]),
                     segments=N, x=x, y=y, length=L, T=T, theta=theta, theta_printed=thp,
                     s=chord.copy(), chord=chord, T_anchor=Ta, theta_anchor=tha, notes=tuple(notes))


def secant_rest_state(rs10: RestState, nseg: int = 4, method: str = "pchip") -> RestState:
    """The report's secant construction: divide the rope into ``nseg`` equal lengths.

    ``method='pchip'`` places the nodes on a smooth (shape-preserving) curve through the printed
    nodes, as on the report's large-scale plot; ``'polyline'`` on the straight 10-segment polygon.
    The dynamic segment length is L/nseg (the report's choice); ``chord`` holds the secant."""
    from scipy.interpolate import PchipInterpolator

    # arc length from the buoy along the 10-segment polygon
    sarc = np.concatenate([[0.0], np.cumsum(rs10.chord[1:])])
    Ltot = sarc[-1]
    snew = np.linspace(0.0, Ltot, nseg + 1)
    if method == "pchip":
        xn = PchipInterpolator(sarc, rs10.x)(snew)
        yn = PchipInterpolator(sarc, rs10.y)(snew)
    elif method == "polyline":
        xn = np.interp(snew, sarc, rs10.x)
        yn = np.interp(snew, sarc, rs10.y)
    else:
        raise ValueError(method)
    xn[0], yn[0] = rs10.x[0], rs10.y[0]
    xn[-1], yn[-1] = rs10.x[-1], rs10.y[-1]
    dx = np.diff(xn)
    dy = -np.diff(yn)
    chord = np.concatenate([[0.0], np.hypot(dx, dy)])
    theta = np.concatenate([[0.0], np.arctan2(dy, dx)])
    theta[0] = theta[1]
    # segment tensions of the 10-segment solution, located at their segment mid-lengths
    smid10 = 0.5 * (sarc[:-1] + sarc[1:])
    T10 = rs10.T[1:]
    smid = 0.5 * (snew[:-1] + snew[1:])
    T = np.concatenate([[rs10.T[0]], np.interp(smid, smid10, T10)])
    s = np.concatenate([[0.0], np.full(nseg, Ltot / nseg)])
    length = Ltot - snew
    return RestState(page=rs10.page, material=rs10.material, diameter_in=rs10.diameter_in,
                     profile=rs10.profile, depth_ft=rs10.depth_ft, t1_lb=rs10.t1_lb, segments=nseg,
                     x=xn, y=yn, length=length, T=T, theta=theta,
                     theta_printed=np.full(nseg + 1, np.nan), s=s, chord=chord,
                     T_anchor=rs10.T_anchor, theta_anchor=rs10.theta_anchor, source=rs10,
                     notes=rs10.notes + (f"{nseg}-segment secant construction ({method})",))


def rest_state(case: str | int, segments: int | None = None, method: str = "pchip") -> RestState:
    """Rest state of a Table 9 case ('A'..'L') or of a page number.

    ``segments`` overrides Table 9 (e.g. Case D with 10 segments, which the report also ran)."""
    if isinstance(case, str) and not case.isdigit():
        dc = load_dynamic_cases()[case.upper()]
        page, nseg, name = dc.page, dc.segments, dc.case
    else:
        page, nseg, name = int(case), 10, None
    if segments is not None:
        nseg = int(segments)
    rs10 = load_page(page)
    if nseg == rs10.segments:
        rs = rs10
    else:
        rs = secant_rest_state(rs10, nseg, method=method)
    return RestState(**{**{f: getattr(rs, f) for f in rs.__dataclass_fields__}, "case": name})

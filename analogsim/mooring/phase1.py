"""Phase I on the machine: the static mooring circuit of TR65-79 (Figure 24), generated from data.

What this module does, in the order an analog programmer of 1965 would:

1. **Problem**: a static case (rope, current profile, depth, T1; :class:`statics.Case`) and its
   pot-level coefficients (:func:`statics.coefficients`: depth grid, rope weight, drag halves
   ``U_n = a_n D'_n`` and ``L_n = (1 - a_n) D'_n`` with the current meters, buoy drag). The
   4-segment circuit uses the report's construction (:func:`four_segment_coefficients`).
2. **Estimates and scaling** (:func:`design`): magnitudes of every machine variable are taken
   from a digital estimate (the direct solver of the same equations plus a digital run of the
   relaxation transient), and every variable gets a volts-per-unit scale from a 1-2-5 series;
   every pot lands in [0, 1] behind an input of gain 1 or 10. The time scale (node masses
   ``m_n`` = the force scale of eq 1, rate damping ``K_R``) is chosen so that the machine relaxes
   to equilibrium in a few hundred RK4 steps, without overload.
3. **Patch** (:func:`patch_text`): the circuit as a patch file of format 1, the node circuit
   written once as a template (``node``) and the segment circuits as two templates
   (``segment_resolver`` for the upper segments, ``segment_servo`` for the lower ones), plus the
   special top (buoy, node 0, segment 1) and bottom (anchor) blocks.
4. **Run** (:func:`run_design`): IC, OPERATE until the node velocities are zero, HOLD, then the
   typewriter print-out of the digital voltmeter (:func:`typewriter_page`), in the report's
   columns ``N, YSUB(N-1)-YSUB(N), XSUB(N), S SUB(N), T SIN THETA, T COS THETA``.
5. **Reduction** (:func:`reduce_printout`, the IBM 7040 step): the print-out page, parsed back
   from its ``0.2765/2E3`` readings, becomes the report's "Cable configurations and tensions"
   table (node, x, y, length from the anchor, tension and angle just above the node, anchor row).

The circuit (per node n: integrator pair; per segment n: geometry and tension; see
``docs/phase1.md`` for the component-by-component account and the departures from the report):

* node n (0..N-1): velocity integrator ``I(n+1)`` (``-v_n``), inverter ``A(10n)`` (``+v_n``);
  ``m_n v_n' = F_n - K_R,n v_n`` with ``F_n = H_n - H_(n+1) + L_n c_n + U_(n+1) c_(n+1)``
  (+ ``D_B`` at node 0, where ``H_0`` is replaced by the buoy drag), ``c = cos^2 theta``;
* segment n (1..N): integrator ``I(10+n)`` holds ``D_n = kt_n tan theta_n = (kt_n/dh_n) dy_n``,
  integrating ``v_(n-1) - v_n`` (the position integrators integrate the segment projections
  dy_n rather than the node offsets y_n: the same dynamics, each dy_n on its own scale);
* resolver segments (1..4 of 10, all 4 of 4): servo resolver ``SR(n)`` inverse on
  ``(y, x) = (D_n, kt_n)`` gives theta_n and ``r = s_n``; spare cup 1 carries the tension (the
  chosen T1 for segment 1, else high-gain amplifier ``A(10n+3)`` forcing ``T_n cos theta_n = V_n``)
  and gives ``H_n = T_n sin theta_n``; spare cup 2 carries the reference and feeds a servo
  multiplier ``SM(n)`` on ``100 cos theta``: ``100 cos^2 theta``, ``100 sin theta cos theta``;
* servo segments (5..10 of 10): servo multiplier ``SM(n)`` on ``D_n`` (tan theta): cup 1
  ``V_n -> H_n = V_n tan theta_n`` (eq 4), cup 2 ``t^2``, cups 3-4 with high-gain ``A(10n+3)``:
  ``c + c t^2 = 1`` (c = cos^2), cup 3 also ``c t = sin cos``; high-gain ``A(10n+7)`` with diode
  squarer ``SQ(n)`` in its feedback: ``s_n = dh_n sqrt(1 + t^2)``;
* tension chain (eqs 3, 6, 9): node n's load summer ``A(10n+9)``: ``G_n = W_n + Q_xn``
  (``W_n = (w s_n + w s_(n+1))/2 + W_meter``), stage ``A(10n+1)``: ``V_(n+1) = V_n - G_n``,
  inverter ``A(10n+2)``;
* buoy (eqs 16-18): ``A008 = T0 sin theta0 = H_1 - U_1 c_1``, ``A007 = -T0 cos theta0 =
  -(V_1 + U_1 p_1 + w s_1/2)``; anchor (eqs 19-20): ``A(10N+8) = -(H_N + L_N c_N)``,
  ``A(10N+1) = V_N - G_N``.

The work is split along its concerns: ``phase1_relax`` (the model, the design and its
relaxation, whose RK4 ``phase1_native`` compiles), ``phase1_circuit`` (the patch), ``phase1_printout`` (the run, the typewriter and
its reduction, the reference pages) and ``phase1_plots`` (the records). This module re-exports
their names (the public API: ``phase1.design``, ``phase1.patch_text``, ``phase1.run_case``, ...)
and holds the whole static study.
"""
from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from .phase1_relax import *  # noqa: F401,F403  (the public API of Phase I)
from .phase1_relax import _aid, _pid  # noqa: F401
from .phase1_circuit import *  # noqa: F401,F403
from .phase1_printout import *  # noqa: F401,F403
from .phase1_printout import _factor  # noqa: F401
from .phase1_plots import *  # noqa: F401,F403
from .phase1_relax import DEFAULT_RELAX
from .phase1_printout import load_page, page_case, run_case, run_design
from .phase1_relax import constants, design_many
from .phase1_plots import write_outputs


def transcribed_pages(path=None):
    """The reference pages of ``static_pages.csv`` (the report's pages 3-67 we have)."""
    from .rest_state import data_dir
    p = Path(path) if path else data_dir() / "static_pages.csv"
    with open(p, newline="") as fh:
        return sorted({int(r["page"]) for r in csv.DictReader(fh)})


class StaticStudyCase:
    """``sweep.run_cases`` case function: one reference page on the machine; writes its
    patch, print-out, table and shape into ``OUT/page_<N>/`` and returns the summary
    columns (the machine's buoy offset beside the printed one, the largest difference of y in
    percent of the page's largest offset)."""

    fieldnames = ("relax", "converged", "seconds", "overloads", "y0_machine_ft",
                  "y0_printed_ft", "y_max_err_pct", "anchor_tension_lb", "anchor_theta_deg")

    def __init__(self, out_dir, relax_mode=DEFAULT_RELAX):
        self.out_dir = str(out_dir)
        self.relax_mode = relax_mode

    def __call__(self, p):
        pg = load_page(int(p["page"]))
        return self._row(run_case(page_case(pg, int(p["segments"])), relax_mode=self.relax_mode),
                         pg)

    def batch(self, params_list):
        """The rows of a chunk of pages (``sweep`` calls it with several cases): the designs
        of the 10-segment pages together (``design_many``: their digital runs as one array),
        then each page's machine run, one structure compiled once (the pot settings and gains
        are parameters); a 4-segment page runs as :meth:`__call__`. -> row or exception."""
        out = [None] * len(params_list)
        ten = []
        for i, p in enumerate(params_list):
            try:
                pg = load_page(int(p["page"]))
                if int(p["segments"]) == 10:
                    ten.append((i, pg, page_case(pg, 10)))
                else:
                    out[i] = self(p)
            except Exception as exc:  # noqa: BLE001 - reported in the page's row
                out[i] = exc
        dsgs = design_many([c for _, _, c in ten], constants(), relax_mode=self.relax_mode)
        for (i, pg, _), dsg in zip(ten, dsgs):
            try:
                if isinstance(dsg, BaseException):
                    raise dsg
                run = run_design(dsg)
                run.shape_run = None
                out[i] = self._row(run, pg)
            except Exception as exc:  # noqa: BLE001
                out[i] = exc
        return out

    def _row(self, run, pg):
        write_outputs(run, Path(self.out_dir) / f"page_{int(pg['page'])}", page=pg)
        t = run.table
        printed = np.array([r["y"] for r in pg["rows"]], float)
        ymax = np.nanmax(np.abs(printed)) if np.any(np.isfinite(printed)) else float("nan")
        got = np.interp([r["x"] for r in pg["rows"]], t.x, t.y)
        err = np.nanmax(np.abs(got - printed)) / ymax * 100.0 if ymax else float("nan")
        return {"relax": run.design.relax, "converged": run.converged,
                "seconds": round(run.seconds, 2), "overloads": len(run.overloads),
                "y0_machine_ft": round(float(t.y[0]), 1), "y0_printed_ft": printed[0],
                "y_max_err_pct": round(float(err), 3),
                "anchor_tension_lb": round(float(t.t_anchor), 1),
                "anchor_theta_deg": round(float(t.theta_anchor_deg), 2)}


def run_static_study(out_dir, jobs=1, segments=10, relax_mode=DEFAULT_RELAX, progress=True,
                     pages=None):
    """Every transcribed page on the machine: ``OUT/results.csv`` (resumable) and a folder per
    page. The pages go in chunks (four a process), each designed together
    (:meth:`StaticStudyCase.batch`)."""
    from ..sweep import run_cases
    cases = [{"page": pg, "segments": segments} for pg in (pages or transcribed_pages())]
    return run_cases(cases, StaticStudyCase(out_dir, relax_mode), out_dir, jobs=jobs,
                     progress=progress, label="mooring study --phase static",
                     fingerprint=f"phase1 segments={segments} relax={relax_mode}",
                     chunk_size=max(1, math.ceil(len(cases) / (4 * max(1, int(jobs))))))

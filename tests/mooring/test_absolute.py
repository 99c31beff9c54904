"""Phase II in absolute coordinates (analogsim.mooring.absolute): why the report needed two phases.

* with ideal components the absolute patch reproduces the direct (perturbation) model;
* with no wave the nodes stay at the rest state (the rest state is an equilibrium of the circuit);
* on the pace-231r profile its motions and tensions are worse than the perturbation patch's.

Case C (steel, 4 segments), 8-s waves; each run starts on the pre-run's orbit.  About 40 s (26 s of CPU),
most of it the realistic run of the absolute patch.
"""
from __future__ import annotations

import numpy as np
import pytest

from analogsim.machine import load_machine
from analogsim.mooring import absolute as ab
from analogsim.mooring import dynamics as dyn


def _errors(cmp, which):
    ref = dyn.motions_table(cmp.reference)
    got = dyn.motions_table(getattr(cmp, which))
    major = np.array([g["major_axis_ft"] / r["major_axis_ft"] - 1 for g, r in zip(got, ref)])
    minor = np.array([g["minor_axis_ft"] / r["minor_axis_ft"] - 1 for g, r in zip(got, ref)])
    tamp = ab.tension_amplitudes(getattr(cmp, which)) / ab.tension_amplitudes(cmp.reference) - 1
    tread = ab.read_amplitudes(getattr(cmp, which)) / ab.read_amplitudes(cmp.reference) - 1
    return major, minor, tamp, tread


@pytest.mark.slow
def test_patch_needs_the_large_machine():
    """4 segment resolvers and the buoy drive: 5 resolvers, the 231-R of TR65-79 had 4."""
    d = ab.design("C", 15, 8, 4)
    patch = ab.load_patch(d)
    assert not load_machine("pace-231r").fits(patch)
    assert load_machine("pace-231r-large").fits(patch)
    rows = {r.resource: r for r in load_machine("pace-231r").inventory(patch)}
    assert rows["resolver"].used == 5


@pytest.mark.slow
def test_ideal_absolute_reproduces_the_direct_model():
    """Ideal components, a 5-ft wave: the nonlinear absolute circuit against the linearised
    model.  The difference is the rope's geometric nonlinearity (strain and rotation to second
    order, the node-1 terms the phase2 model drops) and the 4-digit dials of the generated patch:
    at 5 ft the major axes and tension amplitudes agree within 0.3 %, the small minor axes within
    3 %; the mean tensions within 0.2 % (the dials of the unstretched lengths)."""
    cmp = ab.compare("C", 5, 8, 4, profile=None, periods=6)
    assert not cmp.overloads["absolute"]
    major, minor, tamp, _ = _errors(cmp, "absolute")
    print(f"\nideal absolute vs direct, 5 ft / 8 s: major {100 * np.abs(major).max():.3f} %, minor "
          f"{100 * np.abs(minor).max():.2f} %, tension amplitude {100 * np.abs(tamp).max():.3f} %")
    assert np.abs(major).max() < 0.003
    assert np.abs(tamp).max() < 0.003
    assert np.abs(minor).max() < 0.03
    mean = ab.tension_means(cmp.absolute) / ab.tension_means(cmp.reference) - 1
    assert np.abs(mean).max() < 0.002
    # the perturbation patch, for scale: its dials are on the perturbations themselves
    pmajor, _, ptamp, _ = _errors(cmp, "perturbation")
    assert np.abs(pmajor).max() < 0.002 and np.abs(ptamp).max() < 0.002


@pytest.mark.slow
def test_rest_state_is_an_equilibrium():
    """No wave, ideal components: in 3 wave periods the nodes stay at the rest state within the
    dial error of the generated patch (a few hundredths of a foot: 1-2 mV at 0.01-0.02 V/ft)."""
    r = ab.rest_check("C", 8, 4, periods=3)
    print(f"\nrest check (ideal): |dx| <= {r['max_dx_ft']:.3f} ft, |dy| <= {r['max_dy_ft']:.3f} ft, "
          f"|dT| <= {r['max_dT_lb']:.1f} lb")
    assert not r["overloads"]
    assert r["max_dx_ft"] < 0.2 and r["max_dy_ft"] < 0.2
    assert r["max_dT_lb"] < 100.0      # of 7,700-9,600 lb


@pytest.mark.slow
def test_pace_231r_absolute_is_worse_than_perturbation():
    """The report's reason for two phases, on the machine as it really was (seeded): the
    absolute patch's motions and tensions are further from the direct model than the
    perturbation patch's.  In absolute coordinates the tension is kappa (L - s0)/s with
    L - s0 0.5-0.6 % of L: the resolver's r reaches T with a gain of ~100, and its wiper
    noise and static error with it."""
    cmp = ab.compare("C", 15, 8, 4, profile="pace-231r", seed=1965, periods=3)
    a_major, _, a_tamp, a_read = _errors(cmp, "perturbation")
    b_major, _, b_tamp, b_read = _errors(cmp, "absolute")
    print(f"\npace-231r, 15 ft / 8 s: major axes (a) {100 * np.abs(a_major).max():.2f} % "
          f"(b) {100 * np.abs(b_major).max():.2f} %; tension amplitudes (a) "
          f"{100 * np.abs(a_tamp).max():.1f} % (b) {100 * np.abs(b_tamp).max():.1f} %; read (a) "
          f"{100 * np.abs(a_read).max():.1f} % (b) {100 * np.abs(b_read).max():.1f} %")
    assert np.abs(b_major).max() > 2 * np.abs(a_major).max()
    assert np.abs(b_tamp).max() > 5 * np.abs(a_tamp).max()
    assert np.abs(b_read).max() > np.abs(a_read).max()


@pytest.mark.slow
def test_realism_draws_are_seeded():
    """Repeatable: the same seed draws the same offsets, drifts and noise; another seed not."""
    from analogsim import realism
    d = ab.design("C", 15, 8, 4)
    patch = ab.load_patch(d)
    one = realism.apply(patch, "pace-231r", seed=1965).realism.drawn
    two = realism.apply(patch, "pace-231r", seed=1965).realism.drawn
    other = realism.apply(patch, "pace-231r", seed=7).realism.drawn
    assert one and one == two and one != other


@pytest.mark.slow
@pytest.mark.parametrize("H", [15.0])
def test_scales_put_motions_at_millivolts(H):
    d = ab.design("C", H, 8, 4)
    sc = d.scales
    # the rest state fills the reference; a foot of motion is 10-20 mV
    assert 0.3 * ab.V_REF < sc.s_X * d.X.max() < ab.V_REF
    assert sc.s_X <= 0.02 and sc.s_Y <= 0.05
    assert 0.3 * ab.V_REF < sc.s_T * d.cm.rest.T[1] < ab.V_REF


@pytest.mark.slow
def test_trim_balances_the_circuit_at_rest():
    """The no-wave balance an operator makes before a run: on pace-231r the perturbation
    patch's acceleration summers read volts at rest (the squarers' chords, the ungrounded
    constant pots); trimming the rest-drag pots nulls them."""
    from analogsim.mooring import phase2 as p2
    z2 = p2.design("C", 0.0, 8, 4, design_height=15, ic="rest")
    settings, before, after = ab.trim_constants(
        p2.load_design_patch(z2, p2.patch_text(z2, periods=1)), ab.trims_perturbation(z2),
        profile="pace-231r", seed=1965, samples=50, span=1.0)
    assert max(abs(v) for v in before.values()) > 1.0
    assert max(abs(v) for v in after.values()) < 0.3
    assert all(0.0 <= v <= 1.0 for v in settings.values())

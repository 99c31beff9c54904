# Fitted / reconstructed constants of the Phase II dynamic model (TR65-79 Appendix, eqs. 21-74).
# Read by analogsim.mooring.dynamics.load_fitted(); every number states where it comes from.
# The fixed (stated) constants live in analogsim.mooring.dynamics.CONSTANTS with their sources.
version: 1

fit:
  # Dynamic spring constant of 1/2-in nylon rope (report eq. 45, Figure 7 lost):
  #   mu(T, e) = k_ref * (T / T_ref)**p * (e / e_ref)**(-q)      [lb per unit strain]
  # T = mean tension at the top of the rope (the report: "using the mean tension at the top"),
  # e = cyclic strain variation = 7.5 ft / rope length (report lines 1181-1185).
  nylon:
    k_ref_lb: 115600.0   # fitted: Cases G and I (node_motions.csv), joint objective, see below
    T_ref_lb: 3600.0     # the mean tension of Cases G and I (half the breaking strength)
    e_ref: 1.0e-3        # reference strain (Case I: 7.5/7575 = 0.99e-3)
    p: 1.0               # ASSUMED, not fitted: small-amplitude stiffness proportional to mean tension
                         # (G and I have the same T; the data cannot test p).  Cases H, J, K, L
                         # (460, 720, 3600, 1440 lb) therefore rest on this assumption.
    q: 0.3               # fitted within a physical bound (see notes.nylon_q)

notes:
  nylon_q: >
    Per-case best single spring constants (golden search on the mean |log(sim/report)| of all
    legible major axes >= 0.5 ft; tools/phase2_direct.py <case> --fit-kappa):
    G (e = 3.21e-4): 171,000 lb (objective 0.113, median |rel err| 0.061);
    I (e = 9.90e-4): 89,000-94,000 lb (objective 0.159, median 0.080-0.084; flat from 70k to 130k).
    Joint fit mu_G / mu_I = (e_G/e_I)**-q: total objective 0.2851 at q = 0 (one constant,
    155,300 lb), 0.2779 at q = 0.2, 0.2753 at q = 0.3, minimum 0.2726 at q = 0.57.  The
    unconstrained optimum is implausibly steep: in the tension variation dT = mu e it means
    mu ~ dT**-1.33, a 16-fold fall over the report's Fig. 6 test range (+/-140 to +/-1120 lb),
    which a straight line on the report's semi-log plot cannot do while staying positive, and
    mu(+/-400 lb) = 12,700 lb, about the static secant (3600 lb / 0.42 = 8,600 lb) although
    the report says the dynamic constants are "much greater (stiffer spring) than those for
    slow unidirectional pulling".  q is therefore bounded at 0.3 (a 2.4-fold fall over the
    Fig. 6 range; mu(+/-400 lb, 3600 lb) = 68,000 lb); the objective there is within 1 % of the
    unconstrained optimum.  k_ref is the joint optimum at q = 0.3: mu_G = 162,700 lb,
    mu_I = 116,000 lb (E A / breaking strength = 22.6 and 16.1).
  meter_mass: >
    The current-meter mass (OCR '1iG5') is taken as 105 lb; see docs/phase2-model.md for the
    check with 165 lb on the steel cases.
  current: >
    The current V_c at each node is not printed in the report; it is recovered from the rest
    state's horizontal force balance (eq. 39) through the same drag law (eqs. 52-54), made
    non-increasing with depth (analogsim.mooring.dynamics.current_profile).

# Agreement with node_motions.csv (tools/phase2_direct.py <case> --compare --method hb; harmonic balance,
# default collocation; all legible rows, major axes of 0 and the 'suspect' row excluded)
agreement:
  A: {rows: 88, major_median_abs_rel_err: 0.048, major_median_bias: -0.011, minor_median_abs_err_ft: 0.29, minor_mean_report_ft: 2.20, minor_mean_model_ft: 1.76, sense_agreement: 0.98}
  C: {rows: 27, major_median_abs_rel_err: 0.013, major_median_bias: -0.011, minor_median_abs_err_ft: 0.28, minor_mean_report_ft: 3.97, minor_mean_model_ft: 3.15, sense_agreement: 1.00}
  G: {rows: 78, major_median_abs_rel_err: 0.056, major_median_bias: -0.025, minor_median_abs_err_ft: 0.17, minor_mean_report_ft: 0.44, minor_mean_model_ft: 0.19, sense_agreement: 0.86}
  I: {rows: 79, major_median_abs_rel_err: 0.088, major_median_bias: -0.083, minor_median_abs_err_ft: 0.14, minor_mean_report_ft: 0.55, minor_mean_model_ft: 0.36, sense_agreement: 0.83}

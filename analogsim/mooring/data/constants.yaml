# Phase I constants of TR65-79, reconstructed by tools/fit_constants.py
# Fitted 2026-12-18 on 30 printed pages of static_pages.csv: 3, 4, 5, 6, 7, 9, 11, 15, 18, 21, 22, 23, 25, 27, 28, 33, 36, 38, 41, 45, 47, 49, 52, 54, 55, 58, 62, 64, 65, 67
# Options: buoy_drag=strength t1=printed buoy_row=printed carry=['weight@depth_ft=1800,material=STEEL:3.33333', 'weight@depth_ft=6000,material=NYLON,profile=2:3.0'] fix_b=None knots_b=[np.float64(0.0), np.float64(500.0), np.float64(500.0), np.float64(6000.0), np.float64(18000.0)] b_top=0.0 glass_buoy=steel prior_weight=1.0; weighted cost 722.4
# Per-page residuals (direct solver; y as % of the page's max offset):
#   page   3 (profile 2): y max 3.67 %, rms 2.62 %; tension max 0.50 % of T1; anchor angle +0.43 deg
#   page   4 (profile 2): y max 9.57 %, rms 7.47 %; tension max 1.11 % of T1; anchor angle +19.88 deg
#   page   5 (profile 3): y max 0.88 %, rms 0.59 %; tension max 0.52 % of T1; anchor angle +0.01 deg
#   page   6 (profile 3): y max 0.89 %, rms 0.39 %; tension max 0.27 % of T1; anchor angle -0.97 deg
#   page   7 (profile 3): y max 0.78 %, rms 0.49 %; tension max 0.26 % of T1; anchor angle +0.15 deg
#   page   9 (profile 3): y max 0.32 %, rms 0.16 %; tension max 0.32 % of T1; anchor angle +0.03 deg
#   page  11 (profile 4): y max 0.99 %, rms 0.68 %; tension max 0.21 % of T1; anchor angle +0.13 deg
#   page  15 (profile 5): y max 0.38 %, rms 0.26 %; tension max 0.59 % of T1; anchor angle +0.12 deg
#   page  18 (profile 2): y max 4.67 %, rms 3.37 %; tension max 0.12 % of T1; anchor angle +0.21 deg
#   page  21 (profile 2): y max 5.70 %, rms 3.72 %; tension max 4.76 % of T1; anchor angle +0.87 deg
#   page  22 (profile 3): y max 0.57 %, rms 0.35 %; tension max 0.23 % of T1; anchor angle +0.06 deg
#   page  23 (profile 3): y max 1.23 %, rms 0.81 %; tension max 0.64 % of T1; anchor angle -0.14 deg
#   page  25 (profile 4): y max 0.40 %, rms 0.31 %; tension max 0.40 % of T1; anchor angle -0.18 deg
#   page  27 (profile 5): y max 0.41 %, rms 0.31 %; tension max 0.69 % of T1; anchor angle -0.39 deg
#   page  28 (profile 3): y max 1.12 %, rms 0.54 %; tension max 0.10 % of T1; anchor angle +0.04 deg
#   page  33 (profile 2): y max 3.25 %, rms 1.98 %; tension max 0.14 % of T1; anchor angle +0.01 deg
#   page  36 (profile 2): y max 7.92 %, rms 3.78 %; tension max 0.31 % of T1; anchor angle +9.98 deg
#   page  38 (profile 3): y max 0.35 %, rms 0.19 %; tension max 0.09 % of T1; anchor angle +0.19 deg
#   page  41 (profile 4): y max 0.61 %, rms 0.34 %; tension max 0.22 % of T1; anchor angle +0.06 deg
#   page  45 (profile 3): y max 0.98 %, rms 0.70 %; tension max 0.17 % of T1; anchor angle +0.16 deg
#   page  47 (profile 3): y max 0.68 %, rms 0.39 %; tension max 0.33 % of T1; anchor angle -1.79 deg
#   page  49 (profile 4): y max 0.31 %, rms 0.15 %; tension max 0.22 % of T1; anchor angle +0.05 deg
#   page  52 (profile 2): y max 3.76 %, rms 1.87 %; tension max 0.21 % of T1; anchor angle -0.49 deg
#   page  54 (profile 2): y max 6.46 %, rms 4.67 %; tension max 0.78 % of T1; anchor angle +nan deg
#   page  55 (profile 3): y max 1.12 %, rms 0.70 %; tension max 0.57 % of T1; anchor angle +0.06 deg
#   page  58 (profile 4): y max 0.91 %, rms 0.54 %; tension max 0.49 % of T1; anchor angle -0.19 deg
#   page  62 (profile 3): y max 0.69 %, rms 0.45 %; tension max 0.59 % of T1; anchor angle -0.19 deg
#   page  64 (profile 3): y max 1.28 %, rms 0.84 %; tension max 2.55 % of T1; anchor angle -0.22 deg
#   page  65 (profile 3): y max 1.37 %, rms 0.90 %; tension max 0.20 % of T1; anchor angle +nan deg
#   page  67 (profile 3): y max 1.07 %, rms 0.80 %; tension max 0.58 % of T1; anchor angle -0.55 deg
# Equations and findings: docs/phase1-constants.md
units: {length: ft, force: lb, speed: kn}
water: {rho_slug_ft3: 1.99}   # stated ~64 lb/ft^3 sea water
rope_drag: {cd_normal: 1.8, tangential_ratio: 0.02}   # tangential drag not used in statics
meter:   # Geodyne/Woods Hole current meter at nodes 1..9 (stated)
  length_in: 50.0
  diameter_in: 7.0
  wet_weight_lb: 30.0
  cd_lateral: 0.8
  cd_longitudinal: 1.0   # not used in statics (normal drag only)
  cos_factor: 0.866      # cos^2 th ~ 0.866 cos th, constant 30-deg tilt (eq 15)
ropes:   # weight_lb_ft fitted (Table 5 lost); strength_lb stated (2-in nylon: d^2 scaled)
  STEEL_0.5: {diameter_in: 0.5, strength_lb: 20000, weight_lb_ft: 0.39765}
  NYLON_0.5: {diameter_in: 0.5, strength_lb: 7200, weight_lb_ft: 0.00635}
  GLASS_0.5: {diameter_in: 0.5, strength_lb: 32300, weight_lb_ft: 0.06477}
  NYLON_2: {diameter_in: 2, strength_lb: 115200, weight_lb_ft: 0.11743}
currents:   # basic profiles, piecewise linear speed (kn) against depth (ft), fitted
  A:
    depth_ft: [0, 50, 150, 300, 600, 900, 1500, 2250, 3000, 4500, 6000, 9000, 18000]
    speed_kn: [3.3459, 3.0321, 3.0241, 2.7576, 2.8032, 2.3713, 1.6302, 1.0429, 0.3430, 0.0008, 0.0000, 0.0327, 0.1898]
  B:
    depth_ft: [0, 500, 500, 6000, 18000]
    speed_kn: [0.0000, 0.0000, 0.0688, 0.0000, 0.2789]
profiles:   # Table 1; profiles 3-5 share basic A and differ only in buoy drag
  2: {basic: B, skin_kn: 0.5, wind_kn: 20}
  3: {basic: A, skin_kn: 3.0, wind_kn: 20}
  4: {basic: A, skin_kn: 6.0, wind_kn: 50}
  5: {basic: A, skin_kn: 10.0, wind_kn: 100}
buoy_drag:   # D_B (lb), horizontal at node 0; see buoy_drag() in statics.py
  model:   # D_B = ratio[profile] * strength_lb[rope]
    ratio: {2: 0.01150, 3: 0.02174, 4: 0.11042, 5: 0.43184}
    strength_lb: {STEEL_0.5: 20000, NYLON_0.5: 7200, GLASS_0.5: 20000, NYLON_2: 108240}
carryover:   # pot settings left from another depth's set-up
  entries:
    - {quantity: weight, applies: {depth_ft: 1800, material: STEEL}, factor: 3.3333}
    - {quantity: weight, applies: {depth_ft: 6000, material: NYLON, profile: 2}, factor: 3.0000}
print_length_factors: {}
grids:
  18000: [0, 300, 1500, 3000, 6000, 9000, 12000, 15000, 16500, 17700, 18000]
  6000: [0, 100, 500, 1000, 2000, 3000, 4000, 5000, 5500, 5900, 6000]
  1800: [0, 30, 150, 300, 600, 900, 1200, 1500, 1650, 1770, 1800]

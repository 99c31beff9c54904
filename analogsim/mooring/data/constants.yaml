# Phase I constants of TR65-79, reconstructed by tools/fit_constants.py
# Fitted 2026-12-13 on 30 printed pages of static_pages.csv: 3, 4, 5, 6, 7, 9, 11, 15, 18, 21, 22, 23, 25, 27, 28, 33, 36, 38, 41, 45, 47, 49, 52, 54, 55, 58, 62, 64, 65, 67
# Options: buoy_drag=strength t1=printed buoy_row=printed carry=['weight@depth_ft=1800,material=STEEL:3.33333', 'weight@depth_ft=6000,material=NYLON,profile=2:3.0'] fix_b=None; weighted cost 1795
# Per-page residuals (direct solver; y as % of the page's max offset):
#   page   3 (profile 2): y max 3.08 %, rms 2.08 %; tension max 0.61 % of T1; anchor angle +0.43 deg
#   page   4 (profile 2): y max 5.15 %, rms 3.63 %; tension max 0.91 % of T1; anchor angle +11.22 deg
#   page   5 (profile 3): y max 1.10 %, rms 0.77 %; tension max 0.52 % of T1; anchor angle +0.10 deg
#   page   6 (profile 3): y max 0.68 %, rms 0.27 %; tension max 0.36 % of T1; anchor angle -0.73 deg
#   page   7 (profile 3): y max 0.74 %, rms 0.46 %; tension max 0.26 % of T1; anchor angle +0.20 deg
#   page   9 (profile 3): y max 0.32 %, rms 0.18 %; tension max 0.35 % of T1; anchor angle +0.17 deg
#   page  11 (profile 4): y max 0.67 %, rms 0.44 %; tension max 0.21 % of T1; anchor angle +0.12 deg
#   page  15 (profile 5): y max 0.54 %, rms 0.37 %; tension max 0.59 % of T1; anchor angle -0.12 deg
#   page  18 (profile 2): y max 7.07 %, rms 5.34 %; tension max 0.14 % of T1; anchor angle +0.23 deg
#   page  21 (profile 2): y max 5.29 %, rms 3.13 %; tension max 4.31 % of T1; anchor angle -0.01 deg
#   page  22 (profile 3): y max 0.45 %, rms 0.29 %; tension max 0.24 % of T1; anchor angle +0.14 deg
#   page  23 (profile 3): y max 1.38 %, rms 0.91 %; tension max 0.69 % of T1; anchor angle -0.01 deg
#   page  25 (profile 4): y max 0.33 %, rms 0.20 %; tension max 0.40 % of T1; anchor angle -0.04 deg
#   page  27 (profile 5): y max 0.65 %, rms 0.42 %; tension max 0.70 % of T1; anchor angle -0.02 deg
#   page  28 (profile 3): y max 1.09 %, rms 0.51 %; tension max 0.10 % of T1; anchor angle +0.09 deg
#   page  33 (profile 2): y max 4.07 %, rms 2.52 %; tension max 0.18 % of T1; anchor angle +0.03 deg
#   page  36 (profile 2): y max 8.91 %, rms 4.13 %; tension max 0.19 % of T1; anchor angle +8.07 deg
#   page  38 (profile 3): y max 0.42 %, rms 0.20 %; tension max 0.11 % of T1; anchor angle +0.22 deg
#   page  41 (profile 4): y max 0.29 %, rms 0.16 %; tension max 0.24 % of T1; anchor angle +0.15 deg
#   page  45 (profile 3): y max 0.89 %, rms 0.63 %; tension max 0.17 % of T1; anchor angle +0.13 deg
#   page  47 (profile 3): y max 0.56 %, rms 0.29 %; tension max 0.32 % of T1; anchor angle -1.86 deg
#   page  49 (profile 4): y max 0.39 %, rms 0.23 %; tension max 0.22 % of T1; anchor angle -0.06 deg
#   page  52 (profile 2): y max 6.31 %, rms 3.61 %; tension max 0.26 % of T1; anchor angle -0.42 deg
#   page  54 (profile 2): y max 4.03 %, rms 2.81 %; tension max 0.61 % of T1; anchor angle +nan deg
#   page  55 (profile 3): y max 1.28 %, rms 0.82 %; tension max 0.58 % of T1; anchor angle -0.03 deg
#   page  58 (profile 4): y max 0.71 %, rms 0.42 %; tension max 0.48 % of T1; anchor angle -0.17 deg
#   page  62 (profile 3): y max 0.66 %, rms 0.38 %; tension max 0.58 % of T1; anchor angle -0.21 deg
#   page  64 (profile 3): y max 1.14 %, rms 0.69 %; tension max 2.52 % of T1; anchor angle -0.25 deg
#   page  65 (profile 3): y max 1.02 %, rms 0.64 %; tension max 0.23 % of T1; anchor angle +nan deg
#   page  67 (profile 3): y max 0.49 %, rms 0.25 %; tension max 0.49 % of T1; anchor angle -0.26 deg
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
  STEEL_0.5: {diameter_in: 0.5, strength_lb: 20000, weight_lb_ft: 0.39704}
  NYLON_0.5: {diameter_in: 0.5, strength_lb: 7200, weight_lb_ft: 0.00626}
  GLASS_0.5: {diameter_in: 0.5, strength_lb: 32300, weight_lb_ft: 0.06475}
  NYLON_2: {diameter_in: 2, strength_lb: 115200, weight_lb_ft: 0.11789}
currents:   # basic profiles, piecewise linear speed (kn) against depth (ft), fitted
  A:
    depth_ft: [0, 50, 150, 300, 600, 900, 1500, 2250, 3000, 4500, 6000, 9000, 18000]
    speed_kn: [3.2148, 2.9387, 3.0342, 2.7530, 2.8348, 2.3645, 1.6320, 1.0342, 0.3180, 0.0000, 0.0000, 0.0259, 0.2495]
  B:
    depth_ft: [0, 250, 500, 500, 1500, 6000, 18000]
    speed_kn: [0.0001, 0.0001, 0.0002, 0.0002, 0.1208, 0.0011, 0.2736]
profiles:   # Table 1; profiles 3-5 share basic A and differ only in buoy drag
  2: {basic: B, skin_kn: 0.5, wind_kn: 20}
  3: {basic: A, skin_kn: 3.0, wind_kn: 20}
  4: {basic: A, skin_kn: 6.0, wind_kn: 50}
  5: {basic: A, skin_kn: 10.0, wind_kn: 100}
buoy_drag:   # D_B (lb), horizontal at node 0; see buoy_drag() in statics.py
  model:   # D_B = ratio[profile] * strength_lb[rope]
    ratio: {2: 0.01147, 3: 0.02257, 4: 0.11237, 5: 0.43811}
    strength_lb: {STEEL_0.5: 20000, NYLON_0.5: 7200, GLASS_0.5: 19586, NYLON_2: 105398}
carryover:   # pot settings left from another depth's set-up
  entries:
    - {quantity: weight, applies: {depth_ft: 1800, material: STEEL}, factor: 3.3333}
    - {quantity: weight, applies: {depth_ft: 6000, material: NYLON, profile: 2}, factor: 3.0000}
print_length_factors: {}
grids:
  18000: [0, 300, 1500, 3000, 6000, 9000, 12000, 15000, 16500, 17700, 18000]
  6000: [0, 100, 500, 1000, 2000, 3000, 4000, 5000, 5500, 5900, 6000]
  1800: [0, 30, 150, 300, 600, 900, 1200, 1500, 1650, 1770, 1800]

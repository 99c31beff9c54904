# Phase I constants of TR65-79, reconstructed by tools/fit_constants.py
# Fitted 2026-12-13 on 30 printed pages of static_pages.csv: 3, 4, 5, 6, 7, 9, 11, 15, 18, 21, 22, 23, 25, 27, 28, 33, 36, 38, 41, 45, 47, 49, 52, 54, 55, 58, 62, 64, 65, 67
# Options: buoy_drag=group t1=printed buoy_row=printed carry=['weight@depth_ft=1800,material=STEEL:3.33333', 'weight@depth_ft=6000,material=NYLON,profile=2:3.0'] fix_b=None; weighted cost 2028
# Per-page residuals (direct solver; y as % of the page's max offset):
#   page   3 (profile 2): y max 4.95 %, rms 3.72 %; tension max 0.15 % of T1; anchor angle +0.99 deg
#   page   4: no solution
#   page   5 (profile 3): y max 0.38 %, rms 0.25 %; tension max 0.53 % of T1; anchor angle -0.16 deg
#   page   6 (profile 3): y max 0.21 %, rms 0.14 %; tension max 0.35 % of T1; anchor angle +0.10 deg
#   page   7 (profile 3): y max 0.61 %, rms 0.40 %; tension max 0.24 % of T1; anchor angle +0.09 deg
#   page   9 (profile 3): y max 0.34 %, rms 0.22 %; tension max 0.44 % of T1; anchor angle -0.09 deg
#   page  11 (profile 4): y max 0.20 %, rms 0.09 %; tension max 0.19 % of T1; anchor angle -0.07 deg
#   page  15 (profile 5): y max 0.02 %, rms 0.02 %; tension max 0.60 % of T1; anchor angle -0.02 deg
#   page  18 (profile 2): y max 6.69 %, rms 4.08 %; tension max 0.34 % of T1; anchor angle +0.73 deg
#   page  21 (profile 2): y max 7.76 %, rms 4.56 %; tension max 3.24 % of T1; anchor angle +1.97 deg
#   page  22 (profile 3): y max 0.90 %, rms 0.63 %; tension max 0.32 % of T1; anchor angle +0.05 deg
#   page  23 (profile 3): y max 1.02 %, rms 0.61 %; tension max 0.71 % of T1; anchor angle -0.24 deg
#   page  25 (profile 4): y max 0.37 %, rms 0.17 %; tension max 0.48 % of T1; anchor angle -0.20 deg
#   page  27 (profile 5): y max 0.20 %, rms 0.11 %; tension max 0.75 % of T1; anchor angle -0.36 deg
#   page  28 (profile 3): y max 1.14 %, rms 0.54 %; tension max 0.11 % of T1; anchor angle -0.01 deg
#   page  33 (profile 2): y max 2.91 %, rms 1.68 %; tension max 0.04 % of T1; anchor angle -0.06 deg
#   page  36: no solution
#   page  38 (profile 3): y max 0.33 %, rms 0.15 %; tension max 0.13 % of T1; anchor angle +0.20 deg
#   page  41 (profile 4): y max 0.15 %, rms 0.08 %; tension max 0.17 % of T1; anchor angle +0.12 deg
#   page  45 (profile 3): y max 0.66 %, rms 0.40 %; tension max 0.18 % of T1; anchor angle +0.07 deg
#   page  47 (profile 3): y max 0.46 %, rms 0.29 %; tension max 0.32 % of T1; anchor angle -2.02 deg
#   page  49 (profile 4): y max 0.22 %, rms 0.08 %; tension max 0.22 % of T1; anchor angle -0.00 deg
#   page  52 (profile 2): y max 5.29 %, rms 2.91 %; tension max 0.47 % of T1; anchor angle -0.43 deg
#   page  54 (profile 2): y max 5.70 %, rms 4.01 %; tension max 1.40 % of T1; anchor angle +nan deg
#   page  55 (profile 3): y max 0.33 %, rms 0.21 %; tension max 0.49 % of T1; anchor angle +0.25 deg
#   page  58 (profile 4): y max 0.14 %, rms 0.08 %; tension max 0.37 % of T1; anchor angle -0.04 deg
#   page  62 (profile 3): y max 0.51 %, rms 0.29 %; tension max 0.57 % of T1; anchor angle -0.61 deg
#   page  64 (profile 3): y max 1.34 %, rms 0.54 %; tension max 2.34 % of T1; anchor angle -0.63 deg
#   page  65 (profile 3): y max 1.29 %, rms 0.85 %; tension max 0.10 % of T1; anchor angle +nan deg
#   page  67 (profile 3): y max 0.38 %, rms 0.28 %; tension max 0.80 % of T1; anchor angle +0.05 deg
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
  STEEL_0.5: {diameter_in: 0.5, strength_lb: 20000, weight_lb_ft: 0.39965}
  NYLON_0.5: {diameter_in: 0.5, strength_lb: 7200, weight_lb_ft: 0.00583}
  GLASS_0.5: {diameter_in: 0.5, strength_lb: 32300, weight_lb_ft: 0.06491}
  NYLON_2: {diameter_in: 2, strength_lb: 115200, weight_lb_ft: 0.11768}
currents:   # basic profiles, piecewise linear speed (kn) against depth (ft), fitted
  A:
    depth_ft: [0, 50, 150, 300, 600, 900, 1500, 2250, 3000, 4500, 6000, 9000, 18000]
    speed_kn: [2.3429, 2.7001, 3.0082, 2.7156, 2.8765, 2.3664, 1.5438, 0.9662, 0.3956, 0.0954, 0.0754, 0.1071, 0.0863]
  B:
    depth_ft: [0, 500, 1000, 3000, 9000, 18000]
    speed_kn: [0.0000, 0.0000, 0.0979, 0.0831, 0.0000, 0.3878]
profiles:   # Table 1; profiles 3-5 share basic A and differ only in buoy drag
  2: {basic: B, skin_kn: 0.5, wind_kn: 20}
  3: {basic: A, skin_kn: 3.0, wind_kn: 20}
  4: {basic: A, skin_kn: 6.0, wind_kn: 50}
  5: {basic: A, skin_kn: 10.0, wind_kn: 100}
buoy_drag:   # D_B (lb), horizontal at node 0; see buoy_drag() in statics.py
  groups:
    2/NYLON_0.5/18000: {d_b_lb: 77.3}
    2/NYLON_0.5/6000: {d_b_lb: 81.9}
    2/STEEL_0.5/18000: {d_b_lb: 216.0}
    2/STEEL_0.5/6000: {d_b_lb: 217.0}
    3/GLASS_0.5/18000: {d_b_lb: 525.7}
    3/GLASS_0.5/6000: {d_b_lb: 522.7}
    3/NYLON_0.5/1800: {d_b_lb: 233.9}
    3/NYLON_0.5/18000: {d_b_lb: 265.4}
    3/NYLON_0.5/6000: {d_b_lb: 278.1}
    3/NYLON_2/18000: {d_b_lb: 2722.7}
    3/STEEL_0.5/1800: {d_b_lb: 515.5}
    3/STEEL_0.5/18000: {d_b_lb: 494.6}
    3/STEEL_0.5/6000: {d_b_lb: 534.2}
    4/GLASS_0.5/18000: {d_b_lb: 2258.6}
    4/GLASS_0.5/6000: {d_b_lb: 2298.1}
    4/NYLON_0.5/18000: {d_b_lb: 902.2}
    4/NYLON_0.5/6000: {d_b_lb: 910.2}
    4/STEEL_0.5/6000: {d_b_lb: 2326.3}
    5/GLASS_0.5/18000: {d_b_lb: 8678.2}
    5/NYLON_0.5/18000: {d_b_lb: 3206.3}
carryover:   # pot settings left from another depth's set-up
  entries:
    - {quantity: weight, applies: {depth_ft: 1800, material: STEEL}, factor: 3.3333}
    - {quantity: weight, applies: {depth_ft: 6000, material: NYLON, profile: 2}, factor: 3.0000}
print_length_factors: {}
grids:
  18000: [0, 300, 1500, 3000, 6000, 9000, 12000, 15000, 16500, 17700, 18000]
  6000: [0, 100, 500, 1000, 2000, 3000, 4000, 5000, 5500, 5900, 6000]
  1800: [0, 30, 150, 300, 600, 900, 1200, 1500, 1650, 1770, 1800]

# Phase I constants of TR65-79, reconstructed by tools/fit_constants.py
# Fitted 2026-12-13 on 30 printed pages of static_pages.csv: 3, 4, 5, 6, 7, 9, 11, 15, 18, 21, 22, 23, 25, 27, 28, 33, 36, 38, 41, 45, 47, 49, 52, 54, 55, 58, 62, 64, 65, 67
# Options: buoy_drag=strength t1=printed buoy_row=printed carry=['weight@depth_ft=1800,material=STEEL:3.33333', 'weight@depth_ft=6000,material=NYLON,profile=2:3.0'] fix_b=None; weighted cost 722.5
# Per-page residuals (direct solver; y as % of the page's max offset):
#   page   3 (profile 2): y max 3.65 %, rms 2.61 %; tension max 0.50 % of T1; anchor angle +0.43 deg
#   page   4 (profile 2): y max 9.58 %, rms 7.48 %; tension max 1.11 % of T1; anchor angle +19.88 deg
#   page   5 (profile 3): y max 0.99 %, rms 0.67 %; tension max 0.52 % of T1; anchor angle -0.00 deg
#   page   6 (profile 3): y max 0.64 %, rms 0.28 %; tension max 0.28 % of T1; anchor angle -0.64 deg
#   page   7 (profile 3): y max 0.65 %, rms 0.41 %; tension max 0.24 % of T1; anchor angle +0.11 deg
#   page   9 (profile 3): y max 0.40 %, rms 0.24 %; tension max 0.38 % of T1; anchor angle -0.07 deg
#   page  11 (profile 4): y max 0.66 %, rms 0.42 %; tension max 0.19 % of T1; anchor angle +0.04 deg
#   page  15 (profile 5): y max 0.49 %, rms 0.33 %; tension max 0.60 % of T1; anchor angle -0.16 deg
#   page  18 (profile 2): y max 4.76 %, rms 3.49 %; tension max 0.12 % of T1; anchor angle +0.21 deg
#   page  21 (profile 2): y max 5.66 %, rms 3.68 %; tension max 4.73 % of T1; anchor angle +0.82 deg
#   page  22 (profile 3): y max 0.51 %, rms 0.30 %; tension max 0.24 % of T1; anchor angle -0.01 deg
#   page  23 (profile 3): y max 1.30 %, rms 0.86 %; tension max 0.64 % of T1; anchor angle -0.25 deg
#   page  25 (profile 4): y max 0.39 %, rms 0.22 %; tension max 0.40 % of T1; anchor angle -0.19 deg
#   page  27 (profile 5): y max 0.58 %, rms 0.37 %; tension max 0.70 % of T1; anchor angle -0.16 deg
#   page  28 (profile 3): y max 1.15 %, rms 0.55 %; tension max 0.10 % of T1; anchor angle +0.01 deg
#   page  33 (profile 2): y max 3.14 %, rms 1.92 %; tension max 0.14 % of T1; anchor angle +0.01 deg
#   page  36 (profile 2): y max 7.89 %, rms 3.76 %; tension max 0.31 % of T1; anchor angle +10.02 deg
#   page  38 (profile 3): y max 0.44 %, rms 0.20 %; tension max 0.10 % of T1; anchor angle +0.23 deg
#   page  41 (profile 4): y max 0.28 %, rms 0.13 %; tension max 0.22 % of T1; anchor angle +0.14 deg
#   page  45 (profile 3): y max 0.84 %, rms 0.61 %; tension max 0.18 % of T1; anchor angle +0.14 deg
#   page  47 (profile 3): y max 0.62 %, rms 0.32 %; tension max 0.31 % of T1; anchor angle -1.82 deg
#   page  49 (profile 4): y max 0.39 %, rms 0.23 %; tension max 0.21 % of T1; anchor angle -0.04 deg
#   page  52 (profile 2): y max 3.67 %, rms 1.80 %; tension max 0.22 % of T1; anchor angle -0.49 deg
#   page  54 (profile 2): y max 6.52 %, rms 4.67 %; tension max 0.76 % of T1; anchor angle +nan deg
#   page  55 (profile 3): y max 1.17 %, rms 0.73 %; tension max 0.56 % of T1; anchor angle +0.06 deg
#   page  58 (profile 4): y max 0.62 %, rms 0.36 %; tension max 0.47 % of T1; anchor angle -0.10 deg
#   page  62 (profile 3): y max 0.63 %, rms 0.39 %; tension max 0.59 % of T1; anchor angle -0.24 deg
#   page  64 (profile 3): y max 1.13 %, rms 0.71 %; tension max 2.55 % of T1; anchor angle -0.26 deg
#   page  65 (profile 3): y max 1.23 %, rms 0.79 %; tension max 0.20 % of T1; anchor angle +nan deg
#   page  67 (profile 3): y max 0.67 %, rms 0.47 %; tension max 0.57 % of T1; anchor angle -0.36 deg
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
  NYLON_0.5: {diameter_in: 0.5, strength_lb: 7200, weight_lb_ft: 0.00634}
  GLASS_0.5: {diameter_in: 0.5, strength_lb: 32300, weight_lb_ft: 0.06496}
  NYLON_2: {diameter_in: 2, strength_lb: 115200, weight_lb_ft: 0.11811}
currents:   # basic profiles, piecewise linear speed (kn) against depth (ft), fitted
  A:
    depth_ft: [0, 50, 150, 300, 600, 900, 1500, 2250, 3000, 4500, 6000, 9000, 18000]
    speed_kn: [3.3485, 3.0314, 3.0128, 2.7478, 2.8003, 2.3787, 1.6213, 1.0451, 0.3581, 0.0097, 0.0000, 0.0326, 0.1578]
  B:
    depth_ft: [0, 250, 500, 500, 1500, 6000, 18000]
    speed_kn: [0.0005, 0.0008, 0.0000, 0.0001, 0.0747, 0.0000, 0.2788]
profiles:   # Table 1; profiles 3-5 share basic A and differ only in buoy drag
  2: {basic: B, skin_kn: 0.5, wind_kn: 20}
  3: {basic: A, skin_kn: 3.0, wind_kn: 20}
  4: {basic: A, skin_kn: 6.0, wind_kn: 50}
  5: {basic: A, skin_kn: 10.0, wind_kn: 100}
buoy_drag:   # D_B (lb), horizontal at node 0; see buoy_drag() in statics.py
  model:   # D_B = ratio[profile] * strength_lb[rope]
    ratio: {2: 0.01148, 3: 0.02214, 4: 0.11186, 5: 0.43718}
    strength_lb: {STEEL_0.5: 20000, NYLON_0.5: 7200, GLASS_0.5: 19625, NYLON_2: 106783}
carryover:   # pot settings left from another depth's set-up
  entries:
    - {quantity: weight, applies: {depth_ft: 1800, material: STEEL}, factor: 3.3333}
    - {quantity: weight, applies: {depth_ft: 6000, material: NYLON, profile: 2}, factor: 3.0000}
print_length_factors: {}
grids:
  18000: [0, 300, 1500, 3000, 6000, 9000, 12000, 15000, 16500, 17700, 18000]
  6000: [0, 100, 500, 1000, 2000, 3000, 4000, 5000, 5500, 5900, 6000]
  1800: [0, 30, 150, 300, 600, 900, 1200, 1500, 1650, 1770, 1800]

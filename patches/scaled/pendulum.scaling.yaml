scaling_sheet: 1
problem: patches/problems/pendulum.yaml
method: bounds
beta: 1.0
time_scale: 1
time_unit: s
time_recovery: t = machine time / 1
t_signal_scale: null
variables:
  th: {kind: state, unit: rad, scale_v_per_unit: 15.9154943092, max_used: 2.5, amplifier: I01, expected_peak_v: 39.788735773,
    recovery: th = I01 / 15.9155}
  w: {kind: state, unit: rad/s, scale_v_per_unit: 20.0, max_used: 4.0, amplifier: I02, expected_peak_v: 75.9187586826591,
    recovery: w = I02 / 20}
coefficients:
- {term: 'th'': +1*w', into: I01.in1, from: A01, weight: 0.79577471546, gain: 1, pot: P01, setting: 0.7958,
  relative_error: 3.17734900453e-05}
- {term: th(0), into: I01.ic, from: -REF, weight: 0.39788735773, gain: 1, pot: P02, setting: 0.3979, relative_error: 3.17734900453e-05}
- {term: 'angle th: +1*th', into: A02.in1, from: A03, weight: 2.0, gain: 10, pot: P03, setting: 0.2, relative_error: 6.57585097486e-13}
- {term: 'w'': -4*sin(th)', into: I02.in1, from: SR1.sin, weight: 0.8, gain: 1, pot: P04, setting: 0.8,
  relative_error: 0.0}
expected_peaks_v: {A01: 75.9187586827, A02: 79.5774715459, A03: 39.788735773, I01: 39.788735773, I02: 75.9187586827,
  SR1: 99.9999807039}
problem_document:
  problem: 1
  title: Large-angle pendulum  theta'' = -(g/L) sin(theta), released at 2.5 rad (143 degrees)
  parameters: {g: 9.81, L: 2.4525, th0: 2.5}
  variables:
    th: {initial: =th0, max: 2.5, unit: rad}
    w: {initial: 0, max: 4.0, unit: rad/s}
  equations: [th' = w, w' = -(g/L)*sin(th)]
  time: {end: 10, unit: s}

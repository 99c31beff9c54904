scaling_sheet: 1
problem: patches/problems/spring_mass.yaml
method: bounds
beta: 1.0
time_scale: 1
time_unit: s
time_recovery: t = machine time / 1
t_signal_scale: null
variables:
  x: {kind: state, unit: m, scale_v_per_unit: 100.0, max_used: 1.0, amplifier: I01, expected_peak_v: 50.0,
    recovery: x = I01 / 100}
  v: {kind: state, unit: m/s, scale_v_per_unit: 100.0, max_used: 1.0, amplifier: I02, expected_peak_v: 75.61322160672889,
    recovery: v = I02 / 100}
coefficients:
- {term: 'x'': +1*v', into: I01.in1, from: A01, weight: 1.0, gain: 1, pot: null, setting: null, relative_error: 0.0}
- {term: x(0), into: I01.ic, from: -REF, weight: 0.5, gain: 1, pot: P01, setting: 0.5, relative_error: 0.0}
- {term: 'v'': -0.8*v', into: I02.in1, from: I02, weight: 0.8, gain: 1, pot: P02, setting: 0.8, relative_error: 0.0}
- {term: 'v'': -4*x', into: I02.in2, from: I01, weight: 4.0, gain: 10, pot: P03, setting: 0.4, relative_error: 0.0}
expected_peaks_v: {A01: 75.6132216067, I01: 50.0, I02: 75.6132216067}
problem_document:
  problem: 1
  title: Damped spring-mass system  m x'' + c x' + k x = 0
  parameters: {c: 0.8, k: 4.0, x0: 0.5}
  variables:
    x: {initial: =x0, max: 1.0, unit: m}
    v: {initial: 0, max: 1.0, unit: m/s}
  equations: [x' = v, v' = -c*v - k*x]
  time: {end: 15, unit: s}

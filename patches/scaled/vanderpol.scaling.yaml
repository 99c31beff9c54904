scaling_sheet: 1
problem: patches/problems/vanderpol.yaml
method: bounds
beta: 5.0
time_scale: 1
time_unit: s
time_recovery: t = machine time / 5
t_signal_scale: null
variables:
  x: {kind: state, unit: '', scale_v_per_unit: 20.0, max_used: 2.5, amplifier: I01, expected_peak_v: 40.172397213081126,
    recovery: x = I01 / 20}
  v: {kind: state, unit: 1/s, scale_v_per_unit: 20.0, max_used: 4.0, amplifier: I02, expected_peak_v: 53.56876096119069,
    recovery: v = I02 / 20}
coefficients:
- {term: 'x'': +1*v', into: I01.in1, from: A01, weight: 0.2, gain: 1, pot: P01, setting: 0.2, relative_error: 0.0}
- {term: x(0), into: I01.ic, from: -REF, weight: 0.1, gain: 1, pot: P02, setting: 0.1, relative_error: 0.0}
- {term: 'v'': -1*v*x**2', into: I02.in1, from: SM1.out1, weight: 5.0, gain: 10, pot: P03, setting: 0.5,
  relative_error: 0.0}
- {term: 'v'': +1*v', into: I02.in2, from: A01, weight: 0.2, gain: 1, pot: P04, setting: 0.2, relative_error: 0.0}
- {term: 'v'': -1*x', into: I02.in3, from: I01, weight: 0.2, gain: 1, pot: P05, setting: 0.2, relative_error: 0.0}
expected_peaks_v: {A01: 53.5687609612, I01: 40.1723972131, I02: 53.5687609612, Q01: 16.1382149785}
problem_document:
  problem: 1
  title: Van der Pol oscillator  x'' - mu (1 - x^2) x' + x = 0
  parameters: {mu: 1.0, x0: 0.5}
  variables:
    x: {initial: =x0, max: 2.5}
    v: {initial: 0, max: 4.0, unit: 1/s}
  equations: [x' = v, v' = mu*(1 - x**2)*v - x]
  time: {end: 40, unit: s}

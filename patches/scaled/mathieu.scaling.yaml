scaling_sheet: 1
problem: patches/problems/mathieu.yaml
method: bounds
beta: 1.0
time_scale: 1
time_unit: s
time_recovery: t = machine time / 1
t_signal_scale: 2.0
variables:
  x: {kind: state, unit: '', scale_v_per_unit: 5.0, max_used: 15.0, amplifier: I01, expected_peak_v: 63.87086261914228,
    recovery: x = I01 / 5}
  v: {kind: state, unit: 1/s, scale_v_per_unit: 5.0, max_used: 15.0, amplifier: I02, expected_peak_v: 58.89614776836399,
    recovery: v = I02 / 5}
coefficients:
- {term: 'x'': +1*v', into: I01.in1, from: A01, weight: 1.0, gain: 1, pot: null, setting: null, relative_error: 0.0}
- {term: x(0), into: I01.ic, from: -REF, weight: 0.05, gain: 1, pot: P01, setting: 0.05, relative_error: 0.0}
- {term: 'v'': +0.4*cos(2*t)*x', into: I02.in1, from: A02, weight: 0.4, gain: 1, pot: P02, setting: 0.4,
  relative_error: 0.0}
- {term: 'v'': -1*x', into: I02.in2, from: I01, weight: 1.0, gain: 1, pot: null, setting: null, relative_error: 0.0}
expected_peaks_v: {A01: 58.8961477684, A02: 51.7075131412, I01: 63.8708626191, I02: 58.8961477684}
problem_document:
  problem: 1
  title: Mathieu equation  x'' + (a - 2 q cos 2t) x = 0  (a = 1, q = 0.2, stable)
  parameters: {a: 1.0, q: 0.2}
  variables:
    x: {initial: 1.0, max: 15.0}
    v: {initial: 0, max: 15.0, unit: 1/s}
  equations: [x' = v, v' = -(a - 2*q*cos(2*t))*x]
  time: {end: 30, unit: s}

scaling_sheet: 1
problem: patches/problems/drag_fall.yaml
method: bounds
beta: 1.0
time_scale: 1
time_unit: s
time_recovery: t = machine time / 1
t_signal_scale: null
variables:
  v: {kind: state, unit: m/s, scale_v_per_unit: 1.0, max_used: 55.0, amplifier: I01, expected_peak_v: 49.96096202035169,
    recovery: v = I01 / 1}
  y: {kind: state, unit: m, scale_v_per_unit: 0.1, max_used: 1000.0, amplifier: I02, expected_peak_v: 82.345649221574,
    recovery: y = I02 / 0.1}
coefficients:
- {term: 'v'': -0.003924*abs(v)*v', into: I01.in1, from: Q01, weight: 0.3924, gain: 1, pot: P01, setting: 0.3924,
  relative_error: 0.0}
- {term: 'v'': +9.81*1', into: I01.in2, from: -REF, weight: 0.0981, gain: 1, pot: P02, setting: 0.0981,
  relative_error: 0.0}
- {term: 'y'': +1*v', into: I02.in1, from: A01, weight: 0.1, gain: 1, pot: P03, setting: 0.1, relative_error: 0.0}
expected_peaks_v: {A01: 49.9609620204, I01: 49.9609620204, I02: 82.3456492216, Q01: 24.96097726}
problem_document:
  problem: 1
  title: Fall with quadratic drag  v' = g - k v |v|, y' = v (terminal speed sqrt(g/k) = 50 m/s)
  parameters: {g: 9.81, k: =9.81/2500}
  variables:
    v: {initial: 0, max: 55, unit: m/s}
    y: {initial: 0, max: 1000, unit: m}
  equations: [v' = g - k*v*abs(v), y' = v]
  time: {end: 20, unit: s}

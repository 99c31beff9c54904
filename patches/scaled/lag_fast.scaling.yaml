scaling_sheet: 1
problem: patches/problems/lag.yaml
method: bounds
beta: 0.1
time_scale: 1
time_unit: s
time_recovery: t = machine time / 0.1
t_signal_scale: null
variables:
  y: {kind: state, unit: '', scale_v_per_unit: 100.0, max_used: 1.0, amplifier: I01, expected_peak_v: 99.32620530006339,
    recovery: y = I01 / 100}
coefficients:
- {term: 'y'': -0.5*y', into: I01.in1, from: I01, weight: 5.0, gain: 10, pot: P01, setting: 0.5, relative_error: 0.0}
- {term: 'y'': +0.5*1', into: I01.in2, from: -REF, weight: 5.0, gain: 10, pot: P02, setting: 0.5, relative_error: 0.0}
expected_peaks_v: {I01: 99.3262053001}
problem_document:
  problem: 1
  title: First-order lag  tau y' + y = u, unit step
  parameters: {tau: 2.0, u: 1.0}
  variables:
    y: {initial: 0, max: 1.0}
  equations: [y' = (u - y)/tau]
  time: {end: 10, unit: s}

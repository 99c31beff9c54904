scaling_sheet: 1
problem: patches/problems/division.yaml
method: bounds
beta: 1.0
time_scale: 1
time_unit: s
time_recovery: t = machine time / 1
t_signal_scale: 5.0
variables:
  x: {kind: algebraic, unit: '', scale_v_per_unit: 200.0, max_used: 0.4, amplifier: A01, expected_peak_v: 80.0,
    recovery: x = A01 / 200}
  y: {kind: algebraic, unit: '', scale_v_per_unit: 100.0, max_used: 0.9, amplifier: A02, expected_peak_v: 89.99999999999999,
    recovery: y = A02 / 100}
  z: {kind: algebraic, unit: '', scale_v_per_unit: 50.0, max_used: 1.3334, amplifier: A03, expected_peak_v: 38.49001091326355,
    recovery: z = A03 / 50}
coefficients:
- {term: 'x: +0.4*sin(0.628319*t)', into: A01.in1, from: A04, weight: 0.8, gain: 1, pot: P01, setting: 0.8,
  relative_error: 0.0}
- {term: 'y: -0.3*cos(0.628319*t)', into: A02.in1, from: SC1.cos, weight: 0.3, gain: 1, pot: P02, setting: 0.3,
  relative_error: 0.0}
- {term: 'y: +0.6*1', into: A02.in2, from: -REF, weight: 0.6, gain: 1, pot: P03, setting: 0.6, relative_error: 0.0}
- {term: 'z: numerator / denominator', into: A03.in2, from: A05, weight: 0.25, gain: 1, pot: P04, setting: 0.25,
  relative_error: 0.0}
expected_peaks_v: {A01: 80.0, A02: 90.0, A03: 38.4900109133, A04: 100.0, A05: 80.0}
problem_document:
  problem: 1
  title: Division z = x / y through an implicit loop
  parameters: {f: 0.1}
  variables:
    x: {max: 0.4}
    y: {max: 0.9}
    z: {max: 1.3334}
  equations: [x = 0.4*sin(2*pi*f*t), y = 0.6 - 0.3*cos(2*pi*f*t), z = x/y]
  time: {end: 10, unit: s}

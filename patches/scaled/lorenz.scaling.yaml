scaling_sheet: 1
problem: patches/problems/lorenz.yaml
method: bounds
beta: 20.0
time_scale: 1
time_unit: s
time_recovery: t = machine time / 20
t_signal_scale: null
variables:
  x: {kind: state, unit: '', scale_v_per_unit: 5.0, max_used: 20.0, amplifier: I01, expected_peak_v: 97.81446831631925,
    recovery: x = I01 / 5}
  y: {kind: state, unit: '', scale_v_per_unit: 2.0, max_used: 27.0, amplifier: I02, expected_peak_v: 54.36698469980795,
    recovery: y = I02 / 2}
  z: {kind: state, unit: '', scale_v_per_unit: 2.0, max_used: 48.0, amplifier: I03, expected_peak_v: 95.67278657959902,
    recovery: z = I03 / 2}
coefficients:
- {term: 'x'': -10*x', into: I01.in1, from: I01, weight: 0.5, gain: 1, pot: P01, setting: 0.5, relative_error: 0.0}
- {term: 'x'': +10*y', into: I01.in2, from: A01, weight: 1.25, gain: 10, pot: P02, setting: 0.125, relative_error: 0.0}
- {term: x(0), into: I01.ic, from: -REF, weight: 0.05, gain: 1, pot: P03, setting: 0.05, relative_error: 0.0}
- {term: 'y'': -1*x*z', into: I02.in1, from: SM1.out1, weight: 1.0, gain: 1, pot: null, setting: null,
  relative_error: 0.0}
- {term: 'y'': +28*x', into: I02.in2, from: A02, weight: 0.56, gain: 1, pot: P04, setting: 0.56, relative_error: 0.0}
- {term: 'y'': -1*y', into: I02.in3, from: I02, weight: 0.05, gain: 1, pot: P05, setting: 0.05, relative_error: 0.0}
- {term: y(0), into: I02.ic, from: -REF, weight: 0.02, gain: 1, pot: P06, setting: 0.02, relative_error: 0.0}
- {term: 'z'': +1*x*y', into: I03.in1, from: A03, weight: 1.0, gain: 1, pot: null, setting: null, relative_error: 0.0}
- {term: 'z'': -2.66667*z', into: I03.in2, from: I03, weight: 0.133333333333, gain: 1, pot: P07, setting: 0.1333,
  relative_error: 0.00025}
- {term: z(0), into: I03.ic, from: -REF, weight: 0.02, gain: 1, pot: P08, setting: 0.02, relative_error: 0.0}
expected_peaks_v: {A01: 54.3669846998, A02: 97.8144683163, A03: 47.9532242799, I01: 97.8144683163, I02: 54.3669846998,
  I03: 95.6727865796}
problem_document:
  problem: 1
  title: Lorenz system  x' = s (y - x), y' = x (r - z) - y, z' = x y - b z
  parameters: {s: 10.0, r: 28.0, b: =8/3}
  variables:
    x: {initial: 1, max: 20}
    y: {initial: 1, max: 27}
    z: {initial: 1, max: 48}
  equations: [x' = s*(y - x), y' = x*(r - z) - y, z' = x*y - b*z]
  time: {end: 30, unit: s}

scaling_sheet: 1
problem: patches/problems/examples/lorenz.yaml
method: bounds
beta: 10.0
time_scale: 1
time_unit: s
time_recovery: t = machine time / 10
t_signal_scale: null
variables:
  x: {kind: state, unit: '', scale_v_per_unit: 3.0, max_used: 20.0, amplifier: I01, expected_peak_v: 58.68868098979155,
    recovery: x = I01 / 3}
  y: {kind: state, unit: '', scale_v_per_unit: 3.0, max_used: 27.0, amplifier: I02, expected_peak_v: 81.55047704971193,
    recovery: y = I02 / 3}
  z: {kind: state, unit: '', scale_v_per_unit: 1.5, max_used: 48.0, amplifier: I03, expected_peak_v: 71.75458993469927,
    recovery: z = I03 / 1.5}
coefficients:
- {term: 'x'': -10*x', into: I01.in1, from: I01, weight: 1.0, gain: 1, pot: null, setting: null, relative_error: 0.0}
- {term: 'x'': +10*y', into: I01.in2, from: A02, weight: 1.0, gain: 1, pot: null, setting: null, relative_error: 0.0}
- {term: x(0), into: I01.ic, from: -REF, weight: 0.03, gain: 1, pot: P06, setting: 0.03, relative_error: 0.0}
- {term: 'y'': -1*x*z', into: I02.in1, from: SM1.out1, weight: 6.66666666667, gain: 10, pot: P02, setting: 0.6667,
  relative_error: 4.99999999998e-05}
- {term: 'y'': +28*x', into: I02.in2, from: A01, weight: 2.8, gain: 10, pot: P01, setting: 0.28, relative_error: 0.0}
- {term: 'y'': -1*y', into: I02.in3, from: I02, weight: 0.1, gain: 1, pot: P03, setting: 0.1, relative_error: 1.38777878078e-16}
- {term: y(0), into: I02.ic, from: -REF, weight: 0.03, gain: 1, pot: P07, setting: 0.03, relative_error: 0.0}
- {term: 'z'': +1*x*y', into: I03.in1, from: A03, weight: 1.66666666667, gain: 10, pot: P04, setting: 0.1667,
  relative_error: 0.0002}
- {term: 'z'': -2.66667*z', into: I03.in2, from: I03, weight: 0.266666666667, gain: 1, pot: P05, setting: 0.2667,
  relative_error: 0.000125}
- {term: z(0), into: I03.ic, from: -REF, weight: 0.015, gain: 1, pot: P08, setting: 0.015, relative_error: 0.0}
expected_peaks_v: {A02: 81.5504770497, A01: 58.6886809898, A03: 43.1579018519, I01: 58.6886809898, I02: 81.5504770497,
  I03: 71.7545899347}
problem_document:
  problem: 1
  title: Lorenz system  x' = s (y - x), y' = x (r - z) - y, z' = x y - b z
  parameters: {s: 10.0, r: 28.0, b: =8/3}
  variables:
    x: {initial: 1, max: 20, scale: 3}
    y: {initial: 1, max: 27, scale: 3}
    z: {initial: 1, max: 48, scale: 1.5}
  equations: [x' = s*(y - x), y' = x*(r - z) - y, z' = x*y - b*z]
  time: {end: 30, unit: s}
  sheet:
    title: Lorenz system scaled to machine units
    notes: ['x'' = s (y - x), y'' = x (r - z) - y, z'' = x y - b z; s = 10, r = 28, b = 8/3.', 'Estimates
        on the attractor: |x| <= 20, |y| <= 27, 0 <= z <= 48 -> X = 3x, Y = 3y, Z = 1.5 z.', 'Time scale:
        machine time = 10 x problem time (beta = 10) so the servo multiplier keeps up.', 'Scaled (d/d
        tau):  X'' = Y - X', '                   Y'' = 0.1 (28 X - X Z/1.5 - Y) = 2.8 X - 6.667 M1 - 0.1
        Y,  M1 = X Z/100', '                   Z'' = 0.1 (X Y/6 - 8/3 Z)     = 1.667 M2 - 0.2667 Z,      M2
        = X Y/100']
    beta: 10
    numbers: {A01: A02, A02: A01, P01: P06, P03: P01, P04: P03, P05: P07, P06: P04, P07: P05}
    recorders:
      stripchart:
        channels:
        - {signal: I01, label: x, scale: 0.3333, unit: '1'}
        - {signal: I02, label: y, scale: 0.3333, unit: '1'}
        - {signal: I03, label: z, scale: 0.6667, unit: '1'}
      xy:
      - {x: I01, y: I03, label: butterfly, x_scale: 0.3333, y_scale: 0.6667}
    run: {record_interval: 0.05}

scaling_sheet: 1
problem: patches/problems/examples/vanderpol.yaml
method: bounds
beta: 1.0
time_scale: 1
time_unit: s
time_recovery: t = machine time / 1
t_signal_scale: null
variables:
  x: {kind: state, unit: '', scale_v_per_unit: 40.0, max_used: 2.5, amplifier: I02, expected_peak_v: 80.34479442616225,
    recovery: x = I02 / 40}
  v: {kind: state, unit: 1/s, scale_v_per_unit: 25.0, max_used: 4.0, amplifier: I01, expected_peak_v: 66.96095120148836,
    recovery: v = I01 / 25}
coefficients:
- {term: 'x'': +1*v', into: I02.in1, from: A01, weight: 1.6, gain: 10, pot: P04, setting: 0.16, relative_error: 0.0}
- {term: x(0), into: I02.ic, from: -REF, weight: 0.2, gain: 1, pot: P05, setting: 0.2, relative_error: 0.0}
- {term: 'v'': -1*v*x**2', into: I01.in1, from: SM1.out1, weight: 6.25, gain: 10, pot: P02, setting: 0.625,
  relative_error: 0.0}
- {term: 'v'': +1*v', into: I01.in2, from: A01, weight: 1.0, gain: 1, pot: P01, setting: 1.0, relative_error: 0.0}
- {term: 'v'': -1*x', into: I01.in3, from: I02, weight: 0.625, gain: 1, pot: P03, setting: 0.625, relative_error: 0.0}
expected_peaks_v: {A01: 66.9609512015, I02: 80.3447944262, I01: 66.9609512015, Q01: 64.5528599138}
problem_document:
  problem: 1
  title: Van der Pol oscillator  x'' - mu (1 - x^2) x' + x = 0
  parameters: {mu: 1.0, x0: 0.5}
  variables:
    x: {initial: =x0, max: 2.5, scale: 40, amplifier: I02}
    v: {initial: 0, max: 4.0, unit: 1/s, scale: 25, amplifier: I01}
  equations: [x' = v, v' = mu*(1 - x**2)*v - x]
  time: {end: 40, unit: s}
  sheet:
    notes: ['Estimates: the limit cycle has |x| ~ 2, |x''| ~ 2.7 (mu = 1). Scale X = 40 x, V = 25 x''.',
      'Scaled:  dX/dt = 1.6 V', '         dV/dt = mu V - mu (X/40)^2 V - (25/40) X = mu V - 6.25 mu M
        - 0.625 X', with the squarer Q = X^2/100 and the servo multiplier M = Q V / 100;, 0 < mu <= 1.6
        (pot 0.625 mu on a gain-10 input).]
    beta: 1
    parameters: [mu, x0]
    numbers: {P01: P04, P02: P05, P03: P02, P04: P01, P05: P03}
    settings: {P01: =mu, P02: =0.625*mu, P03: 0.625, P04: 0.16, P05: =0.4*x0}
    recorders:
      stripchart:
        channels:
        - {signal: I02, label: x, scale: 0.025, unit: '1'}
        - {signal: I01, label: x', scale: 0.04, unit: 1/s}
      xy:
      - {x: I02, y: I01, label: limit cycle, x_scale: 0.025, y_scale: 0.04}
    run: {record_interval: 0.02}

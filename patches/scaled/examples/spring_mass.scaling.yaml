scaling_sheet: 1
problem: patches/problems/examples/spring_mass.yaml
method: bounds
beta: 1.0
time_scale: 1
time_unit: s
time_recovery: t = machine time / 1
t_signal_scale: null
variables:
  x: {kind: state, unit: m, scale_v_per_unit: 100.0, max_used: 1.0, amplifier: I02, expected_peak_v: 50.0,
    recovery: x = I02 / 100}
  v: {kind: state, unit: m/s, scale_v_per_unit: 100.0, max_used: 1.0, amplifier: I01, expected_peak_v: 75.61322160672889,
    recovery: v = I01 / 100}
coefficients:
- {term: 'x'': +1*v', into: I02.in1, from: A01, weight: 1.0, gain: 1, pot: null, setting: null, relative_error: 0.0}
- {term: x(0), into: I02.ic, from: -REF, weight: 0.5, gain: 1, pot: P03, setting: 0.5, relative_error: 0.0}
- {term: 'v'': -0.8*v', into: I01.in1, from: I01, weight: 0.8, gain: 1, pot: P01, setting: 0.8, relative_error: 0.0}
- {term: 'v'': -4*x', into: I01.in2, from: I02, weight: 4.0, gain: 10, pot: P02, setting: 0.4, relative_error: 0.0}
expected_peaks_v: {A01: 75.6132216067, I02: 50.0, I01: 75.6132216067}
problem_document:
  problem: 1
  title: Damped spring-mass system  m x'' + c x' + k x = 0
  parameters: {c: 0.8, k: 4.0, x0: 0.5}
  variables:
    x: {initial: =x0, max: 1.0, unit: m, scale: 100, amplifier: I02}
    v: {initial: 0, max: 1.0, unit: m/s, scale: 100, amplifier: I01}
  equations: [x' = v, v' = -c*v - k*x]
  time: {end: 15, unit: s}
  sheet:
    notes: ['Problem (m = 1 kg): x'''' = -c x'' - k x, x(0) = x0, x''(0) = 0.', 'Estimates: |x| <= 1 m,
        |x''| <= sqrt(k) x0 < 1 m/s -> X = 100 x, V = 100 x'' (volts).', 'Scaled: dV/dt = -c V - k X,  dX/dt
        = V.', 'Pots: c on V (gain 1), k/10 on X (gain 10); 0 <= c <= 1, 0 <= k <= 10.']
    parameters: [c, k, x0]
    numbers: {P01: P03, P02: P01, P03: P02}
    settings: {P01: =c, P02: =k/10, P03: =x0}
    recorders:
      stripchart:
        channels:
        - {signal: I02, label: x, scale: 0.01, unit: m}
        - {signal: I01, label: v, scale: 0.01, unit: m/s}
      printout:
        signals: [I01, I02]
        at: [0, 1, 2, 5, end]
    run: {duration: 15.0, record_interval: 0.01}

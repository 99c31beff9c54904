scaling_sheet: 1
problem: patches/problems/duffing.yaml
method: prerun
beta: 1.0
time_scale: 1
time_unit: s
time_recovery: t = machine time / 1
t_signal_scale: 2.0
variables:
  x: {kind: state, unit: m, scale_v_per_unit: 50.0, max_used: 1.1653301455380973, amplifier: I01, expected_peak_v: 58.26650727690487,
    recovery: x = I01 / 50}
  v: {kind: state, unit: m/s, scale_v_per_unit: 50.0, max_used: 1.5162002898829594, amplifier: I02, expected_peak_v: 75.81001449414796,
    recovery: v = I02 / 50}
coefficients:
- {term: 'x'': +1*v', into: I01.in1, from: A01, weight: 1.0, gain: 1, pot: null, setting: null, relative_error: 0.0}
- {term: x(0), into: I01.ic, from: -REF, weight: 0.25, gain: 1, pot: P01, setting: 0.25, relative_error: 0.0}
- {term: 'v'': +0.5*cos(1.4*t)', into: I02.in1, from: A02, weight: 0.25, gain: 1, pot: P02, setting: 0.25,
  relative_error: 0.0}
- {term: 'v'': -0.3*v', into: I02.in2, from: I02, weight: 0.3, gain: 1, pot: P03, setting: 0.3, relative_error: 0.0}
- {term: 'v'': -1*x**3', into: I02.in3, from: SM1.out1, weight: 4.0, gain: 10, pot: P04, setting: 0.4,
  relative_error: 0.0}
- {term: 'v'': -1*x', into: I02.in4, from: I01, weight: 1.0, gain: 1, pot: null, setting: null, relative_error: 0.0}
expected_peaks_v: {A01: 75.8100144941, A02: 100.0, I01: 58.2665072769, I02: 75.8100144941, Q01: 33.9498587025}
problem_document:
  problem: 1
  title: Driven Duffing oscillator  x'' + delta x' + alpha x + beta x^3 = gamma cos(omega t)
  parameters: {delta: 0.3, alpha: 1.0, beta: 1.0, gamma: 0.5, omega: 1.4}
  variables:
    x: {initial: 0.5, unit: m}
    v: {initial: 0, unit: m/s}
  equations: [x' = v, v' = -delta*v - alpha*x - beta*x**3 + gamma*cos(omega*t)]
  time: {end: 40, unit: s}

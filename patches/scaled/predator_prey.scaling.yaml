scaling_sheet: 1
problem: patches/problems/predator_prey.yaml
method: prerun
beta: 1.0
time_scale: 1
time_unit: s
time_recovery: t = machine time / 1
t_signal_scale: null
variables:
  x: {kind: state, unit: prey, scale_v_per_unit: 10.0, max_used: 6.135345521572832, amplifier: I01, expected_peak_v: 61.35345521572832,
    recovery: x = I01 / 10}
  y: {kind: state, unit: predators, scale_v_per_unit: 20.0, max_used: 3.7536608009377317, amplifier: I02,
    expected_peak_v: 75.07321601875464, recovery: y = I02 / 20}
coefficients:
- {term: 'x'': -0.5*x*y', into: I01.in1, from: SM1.out1, weight: 2.5, gain: 10, pot: P01, setting: 0.25,
  relative_error: 0.0}
- {term: 'x'': +1*x', into: I01.in2, from: A01, weight: 1.0, gain: 1, pot: null, setting: null, relative_error: 0.0}
- {term: x(0), into: I01.ic, from: -REF, weight: 0.2, gain: 1, pot: P02, setting: 0.2, relative_error: 0.0}
- {term: 'y'': +0.25*x*y', into: I02.in1, from: A02, weight: 2.5, gain: 10, pot: P03, setting: 0.25, relative_error: 0.0}
- {term: 'y'': -0.75*y', into: I02.in2, from: I02, weight: 0.75, gain: 1, pot: P04, setting: 0.75, relative_error: 0.0}
- {term: y(0), into: I02.ic, from: -REF, weight: 0.2, gain: 1, pot: P05, setting: 0.2, relative_error: 0.0}
expected_peaks_v: {A01: 61.3534552157, A02: 32.1247876795, I01: 61.3534552157, I02: 75.0732160188}
problem_document:
  problem: 1
  title: Lotka-Volterra predator-prey  x' = a x - b x y, y' = -c y + d x y
  parameters: {a: 1.0, b: 0.5, c: 0.75, d: 0.25}
  variables:
    x: {initial: 2.0, unit: prey}
    y: {initial: 1.0, unit: predators}
  equations: [x' = a*x - b*x*y, y' = -c*y + d*x*y]
  time: {end: 20, unit: s}

scaling_sheet: 1
problem: patches/problems/examples/lag.yaml
method: bounds
beta: 1.0
time_scale: 1
time_unit: s
time_recovery: t = machine time / 1
t_signal_scale: null
variables:
  y: {kind: state, unit: '', scale_v_per_unit: 100.0, max_used: 1.0, amplifier: I01, expected_peak_v: 99.32620530006339,
    recovery: y = I01 / 100}
coefficients:
- {term: 'y'': -0.5*y', into: I01.in1, from: I01, weight: 0.5, gain: 1, pot: P01, setting: 0.5, relative_error: 0.0}
- {term: 'y'': +0.5*1', into: I01.in2, from: -REF, weight: 0.5, gain: 1, pot: P02, setting: 0.5, relative_error: 0.0}
expected_peaks_v: {I01: 99.3262053001}
problem_document:
  problem: 1
  title: First-order lag  tau y' + y = u, unit step
  parameters: {tau: 2.0, u: 1.0}
  variables:
    y: {initial: 0, max: 1.0, scale: 100}
  equations: [y' = (u - y)/tau]
  time: {end: 10, unit: s}
  sheet:
    notes: ['Y = 100 y, U = 100 u.  dY/dt = (U - Y)/tau  ->  integrator inputs (Y - U)/tau.', lag.yaml
        runs it on the slow time scale (one machine second per problem second);, 'lag_fast.yaml is the
        same circuit with the time-scale switch at x10 and beta 0.1: the', integrators run ten times faster
        and the answer in problem time is the same., 'tau >= 1 (pot 1/tau), |u| <= 1.']
    beta: 1
    time_scale: 1
    parameters: [tau, u]
    settings: {P01: =1/tau, P02: =u/tau}
    recorders:
      stripchart:
        channels:
        - {signal: I01, label: y, scale: 0.01, unit: '1'}
    run: {record_interval: 0.01}

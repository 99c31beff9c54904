analogsim: 1
title: Damped spring-mass system  m x'' + c x' + k x = 0
# Problem (m = 1 kg): x'' = -c x' - k x, x(0) = x0, x'(0) = 0.
# Estimates: |x| <= 1 m, |x'| <= sqrt(k) x0 < 1 m/s -> X = 100 x, V = 100 x' (volts).
# Scaled: dV/dt = -c V - k X,  dX/dt = V.
# Pots: c on V (gain 1), k/10 on X (gain 10).
machine: pace-231r
time_scale: 1
problem_time: {beta: 1.0, unit: s}
parameters:
  c: 0.8      # N s/m  (0 <= c <= 1)
  k: 4.0      # N/m    (0 <= k <= 10)
  x0: 0.5     # m
components:
  I01: {type: integrator, gains: {in1: 1, in2: 10}, ic: 0}   # out = V
  I02: {type: integrator}                                     # out = X, IC from P03
  A01: {type: inverter}                                       # out = -V
  P01: {type: pot, setting: "=c"}                             # c V      -> I01.in1
  P02: {type: pot, setting: "=k/10"}                          # k/10 X   -> I01.in2 (x10)
  P03: {type: pot, setting: "=x0"}                            # IC: X(0) = 100 x0
wires:
  - I01 -> P01, A01
  - I02 -> P02
  - P01 -> I01.in1
  - P02 -> I01.in2
  - A01 -> I02.in1
  - -REF -> P03
  - P03 -> I02.ic
recorders:
  stripchart:
    channels:
      - {signal: I02, label: x, scale: 0.01, unit: m}
      - {signal: I01, label: v, scale: 0.01, unit: m/s}
  printout: {signals: [I01, I02], at: [0, 1, 2, 5, end]}
run: {duration: 15.0, record_interval: 0.01}

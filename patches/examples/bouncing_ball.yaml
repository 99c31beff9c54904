analogsim: 1
title: Bouncing ball on a floor spring and dashpot switched in by a comparator
# Problem (per kg): y'' = -g in flight; on the floor (y < 0) y'' = -g - k y - c y'.
# Ball dropped from y0 = 1 m at rest; g = 9.81 m/s^2, k = 400 1/s^2, c = 4 1/s.
# Estimates: |y'| <= sqrt(2 g y0) = 4.43 m/s, floor compression <= 0.22 m.
# Scaled: Y = 100 y, V = 20 y' (volts); the machine runs 10 times slower than the problem
# (beta = 10), so dV/dt = -2 g - 0.02 k Y - 0.1 c V, dY/dt = 0.5 V (machine seconds).
# I01 holds -V, I02 holds Y. C01 reads Y: at or above the floor its contact passes ground,
# below it the floor force -(0.8 Y + 0.04 V) of A02, which enters I01 on a gain-10 input.
machine: pace-231r
time_scale: 1
problem_time: {beta: 10.0, unit: s}
parameters:
  g: 9.81     # m/s^2
  k: 400.0    # 1/s^2: floor stiffness per kg
  c: 4.0      # 1/s: floor damping per kg
  y0: 1.0     # m: drop height
components:
  I01: {type: integrator, gains: {in1: 1, in2: 10}, ic: 0}   # out = -V
  I02: {type: integrator}                                     # out = Y, IC from P05
  A01: {type: inverter}                                       # out = V
  A02: {type: summer}                                         # out = -(0.8 Y + 0.04 V)
  C01: {type: comparator}                                     # floor contact
  P01: {type: pot, setting: "=2*g/100"}                       # 2 g on -REF -> I01.in1
  P02: {type: pot, setting: "=0.02*k/10"}                     # 0.8 Y
  P03: {type: pot, setting: "=0.1*c/10"}                      # 0.04 V
  P04: {type: pot, setting: 0.5}                              # 0.5 (-V) -> I02
  P05: {type: pot, setting: "=y0"}                            # IC: Y(0) = 100 y0
wires:
  - -REF -> P01
  - P01 -> I01.in1
  - C01 -> I01.in2
  - I01 -> A01, P04
  - P04 -> I02.in1
  - I02 -> P02, C01.in1
  - A01 -> P03
  - P02 -> A02.in1
  - P03 -> A02.in2
  - A02 -> C01.b
  - -REF -> P05
  - P05 -> I02.ic
recorders:
  stripchart:
    channels:
      - {signal: I02, label: y, scale: 0.01, unit: m}
      - {signal: A01, label: v, scale: 0.05, unit: m/s}
run: {duration: 30.0, record_interval: 0.05}

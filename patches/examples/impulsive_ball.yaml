analogsim: 1
title: Impulsive bouncing ball, and a sample-and-hold reading the apex of every bounce
# Problem: y'' = -g in flight; at contact (y falls through 0) the velocity is re-set to -e y'.
# Ball dropped from y0 = 1 m at rest; g = 9.81 m/s^2, restitution e = 0.8.
# Scaled: Y = 100 y, V = 20 y' (volts, |y'| <= sqrt(2 g y0) = 4.43 m/s); the machine runs
# 10 times slower than the problem (beta = 10): dV/dt = -2 g, dY/dt = 0.5 V.
# Electronic mode control: C01 reads Y; its relay drops (low) at contact and I01, the
# velocity integrator, is RESET from its IC network P06 = e on V: out = -e V at that instant,
# then it operates again as soon as the ball leaves the floor (C01 high).
# C02 reads V; at every apex (V falls through 0) its relay drops and I03 is RESET from the
# height (-Y from A02 on its IC), then holds that apex height while the ball falls and rises.
machine: pace-231r
time_scale: 1
problem_time: {beta: 10.0, unit: s}
parameters:
  g: 9.81     # m/s^2
  e: 0.8      # coefficient of restitution
  y0: 1.0     # m: drop height
components:
  I01: {type: integrator, mode_control: {high: OPERATE, low: RESET}}   # out = V
  I02: {type: integrator}                                               # out = Y
  I03: {type: integrator, mode_control: {high: HOLD, low: RESET}}      # out = apex Y
  A01: {type: inverter}                                                 # out = -V
  A02: {type: inverter}                                                 # out = -Y
  C01: {type: comparator}                                               # floor contact
  C02: {type: comparator}                                               # apex
  P01: {type: pot, setting: "=2*g/100"}                                 # 2 g on +REF
  P04: {type: pot, setting: 0.5}                                        # 0.5 (-V) -> I02
  P05: {type: pot, setting: "=y0"}                                      # IC: Y(0) = 100 y0
  P06: {type: pot, setting: "=e"}                                       # IC of I01: e V
wires:
  - +REF -> P01
  - P01 -> I01.in1
  - I01 -> A01, P06, C02.in1
  - P06 -> I01.ic
  - A01 -> P04
  - P04 -> I02.in1
  - -REF -> P05
  - P05 -> I02.ic
  - I02 -> C01.in1, A02
  - A02 -> I03.ic
  - C01.state -> I01.mc
  - C02.state -> I03.mc
recorders:
  stripchart:
    channels:
      - {signal: I02, label: y, scale: 0.01, unit: m}
      - {signal: I01, label: v, scale: 0.05, unit: m/s}
      - {signal: I03, label: apex, scale: 0.01, unit: m}
run: {duration: 30.0, record_interval: 0.05}

analogsim: 1
title: A deliberately mis-scaled oscillator (velocity overloads)
# x'' = -9 x, x(0) = 0.8 m. Position scaled well (X = 100 x) but the velocity was scaled as if
# omega were 1 (V = 100 x'), so V would need 100 * 3 * 0.8 = 240 V: the velocity integrator
# I01 overloads at t = asin(100/240)/3 = 0.1433 s, and its lamp says so.
machine: pace-231r
time_scale: 1
problem_time: {beta: 1.0, unit: s}
parameters:
  omega: 3.0
components:
  I01: {type: integrator, gains: {in1: 10}, ic: 0}   # V = 100 x'   (mis-scaled)
  I02: {type: integrator}                             # X = 100 x
  A01: {type: inverter}
  P01: {type: pot, setting: "=omega**2/10"}           # 9 X  -> I01 (x10)
  P02: {type: pot, setting: 0.8}                      # IC
wires:
  - I02 -> P01
  - P01 -> I01.in1
  - I01 -> A01
  - A01 -> I02.in1
  - -REF -> P02
  - P02 -> I02.ic
recorders:
  stripchart:
    channels:
      - {signal: I02, label: x, scale: 0.01, unit: m}
      - {signal: I01, label: v, scale: 0.01, unit: m/s}
run: {duration: 4.0, record_interval: 0.005}

analogsim: 1
title: Harmonic oscillator  x'' = -omega^2 x
# Problem: x'' + omega^2 x = 0, x(0) = x0, x'(0) = 0; |x| <= 1 m, |x'| <= omega m/s.
# Amplitude scaling: X = 100 x (volts per metre), V = 100 x'/omega.
# Scaled equations:  dX/dt = omega V,  dV/dt = -omega X   (time scale 1: machine s = problem s).
machine: pace-231r
time_scale: 1
problem_time: {beta: 1.0, unit: s}
parameters:
  omega: 1.0      # rad/s, 0 < omega <= 10 (pot omega/10 on a gain-10 input)
  x0: 0.8         # m, |x0| <= 1
components:
  I01: {type: integrator, gains: {in1: 10}, ic: 0}   # out = V  (velocity), starts at rest
  I02: {type: integrator, gains: {in1: 10}}          # out = X  (position)
  A01: {type: inverter}                               # out = -V
  P01: {type: pot, setting: "=omega/10"}              # omega/10 * X   -> I01 (x10)
  P02: {type: pot, setting: "=omega/10"}              # omega/10 * -V  -> I02 (x10)
  P03: {type: pot, setting: "=x0"}                    # IC of I02 from -REF: X(0) = 100 x0
wires:
  - I02 -> P01
  - P01 -> I01.in1
  - I01 -> A01
  - A01 -> P02
  - P02 -> I02.in1
  - -REF -> P03
  - P03 -> I02.ic
recorders:
  stripchart:
    title: Harmonic oscillator
    channels:
      - {signal: I02, label: x, scale: 0.01, unit: m}
      - {signal: I01, label: v, scale: 0.01, unit: m/s}
  xy:
    - {x: I02, y: I01, label: phase plane}
  printout: {signals: [I01, I02], at: [end]}
run:
  duration: 62.832       # ten cycles at omega = 1
  modes: [IC, OPERATE, HOLD]
  record_interval: 0.02

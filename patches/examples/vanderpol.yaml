analogsim: 1
title: Van der Pol oscillator  x'' - mu (1 - x^2) x' + x = 0
# Estimates: the limit cycle has |x| ~ 2, |x'| ~ 2.7 (mu = 1). Scale X = 40 x, V = 25 x'.
# Scaled:  dX/dt = 1.6 V
#          dV/dt = mu V - mu (X/40)^2 V - (25/40) X = mu V - 6.25 mu M - 0.625 X
# with the squarer Q = X^2/100 and the servo multiplier M = Q V / 100.
machine: pace-231r
time_scale: 1
problem_time: {beta: 1.0, unit: s}
parameters:
  mu: 1.0     # 0 < mu <= 1.6 (pot 0.625 mu on a gain-10 input)
  x0: 0.5
components:
  I01: {type: integrator, gains: {in1: 1, in2: 10, in3: 1}, ic: 0}  # out = V
  I02: {type: integrator, gains: {in1: 10}}                            # out = X
  A01: {type: inverter}                                                # -V
  Q01: {type: squarer, function: square}                               # Q = X^2/100
  SM1: {type: servo_multiplier}                                        # M = Q V / 100
  P01: {type: pot, setting: "=mu"}                                     # mu (-V)
  P02: {type: pot, setting: "=0.625*mu"}                               # 6.25 mu M  (x10)
  P03: {type: pot, setting: 0.625}                                     # 0.625 X
  P04: {type: pot, setting: 0.16}                                      # 1.6 (-V)  (x10)
  P05: {type: pot, setting: "=0.4*x0"}                                 # IC: X(0) = 40 x0
wires:
  - I01 -> A01, SM1.in1
  - I02 -> Q01, P03
  - Q01 -> SM1.shaft
  - A01 -> P01, P04
  - P01 -> I01.in1
  - SM1.out1 -> P02
  - P02 -> I01.in2
  - P03 -> I01.in3
  - P04 -> I02.in1
  - -REF -> P05
  - P05 -> I02.ic
recorders:
  stripchart:
    channels:
      - {signal: I02, label: x, scale: 0.025, unit: "1"}
      - {signal: I01, label: "x'", scale: 0.04, unit: 1/s}
  xy:
    - {x: I02, y: I01, label: limit cycle, x_scale: 0.025, y_scale: 0.04}
run: {duration: 40.0, record_interval: 0.02}

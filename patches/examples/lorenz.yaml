analogsim: 1
title: Lorenz system scaled to machine units
# x' = s (y - x), y' = x (r - z) - y, z' = x y - b z; s = 10, r = 28, b = 8/3.
# Estimates on the attractor: |x| <= 20, |y| <= 27, 0 <= z <= 48 -> X = 3x, Y = 3y, Z = 1.5 z.
# Time scale: machine time = 10 x problem time (beta = 10) so the servo multiplier keeps up.
# Scaled (d/d tau):  X' = Y - X
#                    Y' = 0.1 (28 X - X Z/1.5 - Y) = 2.8 X - 6.667 M1 - 0.1 Y,  M1 = X Z/100
#                    Z' = 0.1 (X Y/6 - 8/3 Z)     = 1.667 M2 - 0.2667 Z,      M2 = X Y/100
machine: pace-231r
time_scale: 1
problem_time: {beta: 10.0, unit: s}
parameters: {}
components:
  I01: {type: integrator, ic: -3.0}                                   # X (x0 = 1)
  I02: {type: integrator, gains: {in1: 10, in2: 10, in3: 1}, ic: -3.0} # Y (y0 = 1)
  I03: {type: integrator, gains: {in1: 10, in2: 1}, ic: -1.5}         # Z (z0 = 1)
  A01: {type: inverter}                                               # -X
  A02: {type: inverter}                                               # -Y
  A03: {type: inverter}                                               # -M2
  SM1: {type: servo_multiplier}                                       # shaft X: out1 = XZ/100, out2 = XY/100
  P01: {type: pot, setting: 0.28}                                     # 2.8 (-X)
  P02: {type: pot, setting: 0.6667}                                   # 6.667 M1
  P03: {type: pot, setting: 0.1}                                      # 0.1 Y
  P04: {type: pot, setting: 0.1667}                                   # 1.667 (-M2)
  P05: {type: pot, setting: 0.2667}                                   # 0.2667 Z
wires:
  - I01 -> I01.in1, A01, SM1.shaft
  - A02 -> I01.in2
  - I02 -> A02, SM1.in2, P03
  - I03 -> SM1.in1, P05
  - A01 -> P01
  - P01 -> I02.in1
  - SM1.out1 -> P02
  - P02 -> I02.in2
  - P03 -> I02.in3
  - SM1.out2 -> A03
  - A03 -> P04
  - P04 -> I03.in1
  - P05 -> I03.in2
recorders:
  stripchart:
    channels:
      - {signal: I01, label: x, scale: 0.3333, unit: "1"}
      - {signal: I02, label: y, scale: 0.3333, unit: "1"}
      - {signal: I03, label: z, scale: 0.6667, unit: "1"}
  xy:
    - {x: I01, y: I03, label: butterfly, x_scale: 0.3333, y_scale: 0.6667}
run: {duration: 300.0, record_interval: 0.05}

problem: 1
base: ../lorenz.yaml
# The patch sheet of patches/examples/lorenz.yaml (python tools/make_scaled_patches.py
# writes it): the problem of ../lorenz.yaml with its numbers and dials pinned.
variables:
  x: {scale: 3}
  y: {scale: 3}
  z: {scale: 1.5}
sheet:
  title: Lorenz system scaled to machine units
  notes:
    - "x' = s (y - x), y' = x (r - z) - y, z' = x y - b z; s = 10, r = 28, b = 8/3."
    - "Estimates on the attractor: |x| <= 20, |y| <= 27, 0 <= z <= 48 -> X = 3x, Y = 3y, Z = 1.5 z."
    - "Time scale: machine time = 10 x problem time (beta = 10) so the servo multiplier keeps up."
    - "Scaled (d/d tau):  X' = Y - X"
    - "                   Y' = 0.1 (28 X - X Z/1.5 - Y) = 2.8 X - 6.667 M1 - 0.1 Y,  M1 = X Z/100"
    - "                   Z' = 0.1 (X Y/6 - 8/3 Z)     = 1.667 M2 - 0.2667 Z,      M2 = X Y/100"
  beta: 10
  numbers: {A01: A02, A02: A01, P01: P06, P03: P01, P04: P03, P05: P07, P06: P04, P07: P05}
  recorders:
    stripchart:
      channels:
        - {signal: I01, label: x, scale: 0.3333, unit: "1"}
        - {signal: I02, label: y, scale: 0.3333, unit: "1"}
        - {signal: I03, label: z, scale: 0.6667, unit: "1"}
    xy:
      - {x: I01, y: I03, label: butterfly, x_scale: 0.3333, y_scale: 0.6667}
  run: {record_interval: 0.05}

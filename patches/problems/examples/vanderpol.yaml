problem: 1
base: ../vanderpol.yaml
# The patch sheet of patches/examples/vanderpol.yaml (python tools/make_scaled_patches.py
# writes it): the problem of ../vanderpol.yaml with its numbers and dials pinned.
variables:
  x: {scale: 40, amplifier: I02}
  v: {scale: 25, amplifier: I01}
sheet:
  notes:
    - "Estimates: the limit cycle has |x| ~ 2, |x'| ~ 2.7 (mu = 1). Scale X = 40 x, V = 25 x'."
    - "Scaled:  dX/dt = 1.6 V"
    - "         dV/dt = mu V - mu (X/40)^2 V - (25/40) X = mu V - 6.25 mu M - 0.625 X"
    - "with the squarer Q = X^2/100 and the servo multiplier M = Q V / 100;"
    - "0 < mu <= 1.6 (pot 0.625 mu on a gain-10 input)."
  beta: 1
  parameters: [mu, x0]
  numbers: {P01: P04, P02: P05, P03: P02, P04: P01, P05: P03}
  settings:
    P01: "=mu"           # mu (-V)
    P02: "=0.625*mu"     # 6.25 mu M  (x10)
    P03: 0.625           # 0.625 X
    P04: 0.16            # 1.6 (-V)  (x10)
    P05: "=0.4*x0"       # IC: X(0) = 40 x0
  recorders:
    stripchart:
      channels:
        - {signal: I02, label: x, scale: 0.025, unit: "1"}
        - {signal: I01, label: "x'", scale: 0.04, unit: 1/s}
    xy:
      - {x: I02, y: I01, label: limit cycle, x_scale: 0.025, y_scale: 0.04}
  run: {record_interval: 0.02}

problem: 1
base: ../spring_mass.yaml
# The patch sheet of patches/examples/spring_mass.yaml (python tools/make_scaled_patches.py
# writes it): the problem of ../spring_mass.yaml with its numbers and dials pinned.
variables:
  x: {scale: 100, amplifier: I02}
  v: {scale: 100, amplifier: I01}
sheet:
  notes:
    - "Problem (m = 1 kg): x'' = -c x' - k x, x(0) = x0, x'(0) = 0."
    - "Estimates: |x| <= 1 m, |x'| <= sqrt(k) x0 < 1 m/s -> X = 100 x, V = 100 x' (volts)."
    - "Scaled: dV/dt = -c V - k X,  dX/dt = V."
    - "Pots: c on V (gain 1), k/10 on X (gain 10); 0 <= c <= 1, 0 <= k <= 10."
  parameters: [c, k, x0]
  numbers: {P01: P03, P02: P01, P03: P02}
  settings:
    P01: "=c"         # c V      -> I01.in1
    P02: "=k/10"      # k/10 X   -> I01.in2 (x10)
    P03: "=x0"        # IC: X(0) = 100 x0
  recorders:
    stripchart:
      channels:
        - {signal: I02, label: x, scale: 0.01, unit: m}
        - {signal: I01, label: v, scale: 0.01, unit: m/s}
    printout: {signals: [I01, I02], at: [0, 1, 2, 5, end]}
  run: {duration: 15.0, record_interval: 0.01}

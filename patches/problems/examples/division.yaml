problem: 1
base: ../division.yaml
# The patch sheet of patches/examples/division.yaml (python tools/make_scaled_patches.py
# writes it): the problem of ../division.yaml with its numbers and dials pinned, and the
# quotient taken with the loop's own sign (z = -x/y: the amplifier carries -100 x / y).
title: Division z = -x / y through an implicit loop
variables:
  x: {scale: 100, amplifier: A03}
  y: {scale: 100, amplifier: A02}
  z: {scale: 100, amplifier: A01}
equations:
  - x = 0.4*sin(2*pi*f*t)
  - y = 0.6 - 0.3*cos(2*pi*f*t)
  - z = -x/y
sheet:
  title: Division z = -100 x / y through an implicit loop
  notes:
    - "A high-gain amplifier (no feedback element) drives its summing junction to zero. With the"
    - "servo multiplier in its feedback path (shaft = y, cup fed by the amplifier's own output z),"
    - "  x + y z / 100 = 0   =>   z = -100 x / y ,   valid for y > 0 (the loop's sign)."
    - "x = 40 sin(w t) on A03 from a resolver turned at constant speed; y = 60 - 30 cos(w t) >= 30 V."
  parameters: [f]
  numbers: {SC1: SR1, P01: P03, P03: P01}
  settings:
    SR1: {frequency: "=f"}
  recorders:
    stripchart:
      channels:
        - {signal: A03, label: x}
        - {signal: A02, label: y}
        - {signal: A01, label: z}
    xy:
      - {x: A03, y: A01, label: z against x}
  run: {record_interval: 0.02}

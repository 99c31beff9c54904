problem: 1
title: Division z = x / y through an implicit loop
# x = 0.4 sin(2 pi f t), y = 0.6 - 0.3 cos(2 pi f t) >= 0.3: |z| <= 0.4 / 0.3.
parameters:
  f: 0.1     # Hz
variables:
  x: {max: 0.4}
  y: {max: 0.9}
  z: {max: 1.3334}
equations:
  - x = 0.4*sin(2*pi*f*t)
  - y = 0.6 - 0.3*cos(2*pi*f*t)
  - z = x/y
time: {end: 10, unit: s}

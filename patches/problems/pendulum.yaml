problem: 1
title: Large-angle pendulum  theta'' = -(g/L) sin(theta), released at 2.5 rad (143 degrees)
# sin(theta) from a forward resolver (its shaft angle 100 V = 180 degrees).
parameters: {g: 9.81, L: 2.4525, th0: 2.5}
variables:
  th: {initial: "=th0", max: 2.5, unit: rad}
  w: {initial: 0, max: 4.0, unit: rad/s}
equations:
  - th' = w
  - w' = -(g/L)*sin(th)
time: {end: 10, unit: s}

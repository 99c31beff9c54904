problem: 1
title: First-order lag  tau y' + y = u, unit step
parameters:
  tau: 2.0     # s
  u: 1.0       # step height
variables:
  y: {initial: 0, max: 1.0}
equations:
  - y' = (u - y)/tau
time: {end: 10, unit: s}

problem: 1
title: Van der Pol oscillator  x'' - mu (1 - x^2) x' + x = 0
# The mu = 1 limit cycle: |x| ~ 2, |x'| ~ 2.7; estimates with margin 2.5 and 4.
parameters:
  mu: 1.0
  x0: 0.5
variables:
  x: {initial: "=x0", max: 2.5}
  v: {initial: 0, max: 4.0, unit: 1/s}
equations:
  - x' = v
  - v' = mu*(1 - x**2)*v - x
time: {end: 40, unit: s}

problem: 1
title: "Mathieu equation  x'' + (a - 2 q cos 2t) x = 0  (a = 1, q = 0.2, stable)"
parameters: {a: 1.0, q: 0.2}
variables:
  x: {initial: 1.0, max: 15.0}   # the q = 0.2 solution beats up to |x| = 12.8
  v: {initial: 0, max: 15.0, unit: 1/s}
equations:
  - x' = v
  - v' = -(a - 2*q*cos(2*t))*x
time: {end: 30, unit: s}

problem: 1
title: Forced spring-mass  x'' + c x' + k x = F (a force step from rest)
# x_ss = F/k = 0.5 m; the first overshoot is 0.763 m. Estimates |x|, |x'| <= 1.
parameters: {c: 0.8, k: 4.0, F: 2.0}
variables:
  x: {initial: 0, max: 1.0, unit: m}
  v: {initial: 0, max: 1.0, unit: m/s}
equations:
  - x' = v
  - v' = -c*v - k*x + F
time: {end: 15, unit: s}

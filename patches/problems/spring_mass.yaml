problem: 1
title: Damped spring-mass system  m x'' + c x' + k x = 0
# m = 1 kg. The textbook estimates: |x| <= x0 <= 1 m, |x'| <= sqrt(k) x0 = 1 m/s.
parameters:
  c: 0.8      # N s/m
  k: 4.0      # N/m
  x0: 0.5     # m
variables:
  x: {initial: "=x0", max: 1.0, unit: m}
  v: {initial: 0, max: 1.0, unit: m/s}
equations:
  - x' = v
  - v' = -c*v - k*x
time: {end: 15, unit: s}

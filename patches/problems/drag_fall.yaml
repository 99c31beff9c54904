problem: 1
title: Fall with quadratic drag  v' = g - k v |v|, y' = v (terminal speed sqrt(g/k) = 50 m/s)
parameters: {g: 9.81, k: "=9.81/2500"}
variables:
  v: {initial: 0, max: 55, unit: m/s}   # terminal speed 50 m/s, with margin
  y: {initial: 0, max: 1000, unit: m}
equations:
  - v' = g - k*v*abs(v)
  - y' = v
time: {end: 20, unit: s}

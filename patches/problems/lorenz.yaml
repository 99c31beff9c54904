problem: 1
title: Lorenz system  x' = s (y - x), y' = x (r - z) - y, z' = x y - b z
# Estimates on the attractor: |x| <= 20, |y| <= 27, 0 <= z <= 48.
parameters: {s: 10.0, r: 28.0, b: "=8/3"}
variables:
  x: {initial: 1, max: 20}
  y: {initial: 1, max: 27}
  z: {initial: 1, max: 48}
equations:
  - x' = s*(y - x)
  - y' = x*(r - z) - y
  - z' = x*y - b*z
time: {end: 30, unit: s}

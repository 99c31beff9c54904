problem: 1
title: Lotka-Volterra predator-prey  x' = a x - b x y, y' = -c y + d x y
# No estimates: scaled from the digital pre-run (analogsim scale --method prerun).
parameters: {a: 1.0, b: 0.5, c: 0.75, d: 0.25}
variables:
  x: {initial: 2.0, unit: prey}
  y: {initial: 1.0, unit: predators}
equations:
  - x' = a*x - b*x*y
  - y' = -c*y + d*x*y
time: {end: 20, unit: s}

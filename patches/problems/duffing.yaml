problem: 1
title: Driven Duffing oscillator  x'' + delta x' + alpha x + beta x^3 = gamma cos(omega t)
parameters: {delta: 0.3, alpha: 1.0, beta: 1.0, gamma: 0.5, omega: 1.4}
variables:
  x: {initial: 0.5, unit: m}
  v: {initial: 0, unit: m/s}
equations:
  - x' = v
  - v' = -delta*v - alpha*x - beta*x**3 + gamma*cos(omega*t)
time: {end: 40, unit: s}

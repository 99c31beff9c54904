analogsim: 1
title: First-order lag  tau y' + y = u, unit step
# Y = 100 y, U = 100 u.  dY/dt = (U - Y)/tau  ->  integrator inputs (Y - U)/tau.
# lag.yaml runs it on the slow time scale (one machine second per problem second);
# lag_fast.yaml is the same circuit with the time-scale switch at x10 and beta 0.1: the
# integrators run ten times faster and the answer in problem time is the same.
machine: pace-231r
time_scale: 1
problem_time: {beta: 1.0, unit: s}
parameters:
  tau: 2.0     # s, tau >= 1 (pot 1/tau)
  u: 1.0       # step height, |u| <= 1
components:
  I01: {type: integrator, ic: 0}              # out = Y
  P01: {type: pot, setting: "=1/tau"}         # Y / tau
  P02: {type: pot, setting: "=u/tau"}         # -U / tau  (from -REF)
wires:
  - I01 -> P01
  - P01 -> I01.in1
  - -REF -> P02
  - P02 -> I01.in2
recorders:
  stripchart:
    channels: [{signal: I01, label: y, scale: 0.01, unit: "1"}]
run: {duration: 10.0, record_interval: 0.01}

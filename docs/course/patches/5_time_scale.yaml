analogsim: 1
title: "Lesson 5: time scaling, a slow lag run ten times faster"
# tau y' + y = 1 with tau = 20 s. On the slow time scale this would take minutes; with the
# integrators' time-scale switch at x10 and beta 0.1 (0.1 machine second per problem second)
# the same answer comes in a tenth of the time. Y = 100 y.
machine: pace-231r
time_scale: 10
problem_time: {beta: 0.1, unit: s}
parameters: {tau: 20.0}
components:
  I01: {type: integrator, ic: 0}
  P01: {type: pot, setting: "=1/tau"}
  P02: {type: pot, setting: "=1/tau"}
wires:
  - I01 -> P01
  - P01 -> I01.in1
  - -REF -> P02
  - P02 -> I01.in2
recorders:
  stripchart: {channels: [{signal: I01, label: y, scale: 0.01, unit: "1"}]}
run: {duration: 2.0, record_interval: 0.001}

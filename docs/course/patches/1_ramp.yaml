analogsim: 1
title: "Lesson 1: an integrator on a constant"
machine: pace-231r
components:
  P01: {type: pot, setting: 0.2000}     # 0.2 of -REF: -20 V
  I01: {type: integrator, ic: 0}        # out = -(0 + integral of -20 V) = +20 V per second
wires:
  - -REF -> P01
  - P01 -> I01.in1
recorders:
  stripchart: {channels: [{signal: I01, label: ramp}]}
  printout: {signals: [I01], at: [3.0, end]}
run: {duration: 4.0, record_interval: 0.01}

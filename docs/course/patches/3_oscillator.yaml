analogsim: 1
title: "Lesson 3: the integrator loop, x'' = -omega^2 x"
machine: pace-231r
parameters: {omega: 2.0}
components:
  I01: {type: integrator, ic: 0, gains: {in1: 10}}    # -omega * integral of X
  I02: {type: integrator, ic: -80, gains: {in1: 10}}  # X, starts at +80 V
  A01: {type: inverter}
  P01: {type: pot, setting: "=omega/10"}
  P02: {type: pot, setting: "=omega/10"}
wires:
  - I02 -> P01
  - P01 -> I01.in1
  - I01 -> A01
  - A01 -> P02
  - P02 -> I02.in1
recorders:
  stripchart: {channels: [{signal: I02, label: x}, {signal: I01, label: "-x'/omega"}]}
run: {duration: 3.2, record_interval: 0.002}

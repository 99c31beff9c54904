analogsim: 1
title: "Lesson 4: amplitude scaling, a falling ball that bounces off nothing"
# h'' = -g with g = 9.81 m/s^2, h(0) = 40 m, h'(0) = 0, for 2.5 s (it falls 30.7 m).
# Scales: H = 2 V/m (40 m -> 80 V), V = 4 V/(m/s) (the speed reaches 24.5 m/s -> 98 V).
# V' = -4 g V/s = -39.24 V/s: pot 0.3924 of +REF on a gain-1 input of an integrator gives
# -39.24 V/s. H' = 2 h' = (2/4) V: pot 0.5000 on the velocity, into an integrator: its output
# is -H, so an inverter turns it round.
machine: pace-231r
components:
  P01: {type: pot, setting: 0.3924}
  I01: {type: integrator, ic: 0}         # V = 4 h' (volts)
  P02: {type: pot, setting: 0.5000}
  I02: {type: integrator, ic: 80}        # -H
  A01: {type: inverter}                  # H = 2 h
wires:
  - +REF -> P01
  - P01 -> I01.in1
  - I01 -> P02
  - P02 -> I02.in1
  - I02 -> A01
recorders:
  stripchart:
    channels:
      - {signal: A01, label: h, scale: 0.5, unit: m}
      - {signal: I01, label: "h'", scale: 0.25, unit: m/s}
run: {duration: 2.5, record_interval: 0.005}

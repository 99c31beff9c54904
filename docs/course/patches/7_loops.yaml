analogsim: 1
title: "Lesson 7: an algebraic loop - division through a high-gain amplifier"
# A high-gain amplifier (no feedback element) drives its summing junction to zero. With a
# servo multiplier in its feedback path (shaft = y, the cup fed by the amplifier's own output
# z): x + y z / 100 = 0, so z = -100 x / y (for y > 0: the loop's sign).
machine: pace-231r
components:
  P01: {type: pot, setting: 0.3000}          # x = +30 V
  P02: {type: pot, setting: 0.6000}          # y = +60 V
  A01: {type: highgain}                      # z
  SM1: {type: servo_multiplier}              # y z / 100
wires:
  - +REF -> P01, P02
  - P02 -> SM1.shaft
  - A01 -> SM1.in1
  - SM1.out1 -> A01.in1
  - P01 -> A01.in2
run: {duration: 0.1}

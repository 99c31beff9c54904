analogsim: 1
title: "Lesson 6: products and squares do not invert"
machine: pace-231r
components:
  P01: {type: pot, setting: 0.5000}          # +50 V: the shaft
  P02: {type: pot, setting: 0.4000}          # -40 V: a cup
  SM1: {type: servo_multiplier}              # out1 = shaft * in1 / 100
  SQ1: {type: squarer}                       # out = in^2 / 100
  SQ2: {type: squarer, function: abs_square} # out = in |in| / 100
wires:
  - +REF -> P01
  - -REF -> P02
  - P01 -> SM1.shaft
  - P02 -> SM1.in1, SQ1, SQ2
run: {duration: 0.1}

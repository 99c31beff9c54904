analogsim: 1
title: "Lesson 2: signs - a summer, an inverter, a gain of 10"
machine: pace-231r
components:
  P01: {type: pot, setting: 0.3000}               # +30 V
  P02: {type: pot, setting: 0.0500}               # -5 V
  A01: {type: summer, gains: {in2: 10}}           # -(30 + 10 * -5) = +20 V
  A02: {type: inverter}                           # -20 V
wires:
  - +REF -> P01
  - -REF -> P02
  - P01 -> A01.in1
  - P02 -> A01.in2
  - A01 -> A02
run: {duration: 0.1}

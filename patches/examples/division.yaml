analogsim: 1
title: Division z = -100 x / y through an implicit loop
# A high-gain amplifier (no feedback element) drives its summing junction to zero. With the
# servo multiplier in its feedback path (shaft = y, cup fed by the amplifier's own output z),
#   x + y z / 100 = 0   =>   z = -100 x / y ,   valid for y > 0 (the loop's sign).
# x = 40 sin(w t) from a resolver turned at constant speed; y = 60 - 30 cos(w t) >= 30 V.
machine: pace-231r
time_scale: 1
problem_time: {beta: 1.0, unit: s}
parameters:
  f: 0.1     # Hz
components:
  SR1: {type: sine_cosine, frequency: "=f", amplitude: 40}   # 40 sin, 40 cos
  P01: {type: pot, setting: 0.6}                              # 60 V of -REF -> -60
  P02: {type: pot, setting: 0.75}                             # 0.75 * 40 cos = 30 cos
  A02: {type: summer}                                         # y = -(-60 + 30 cos)
  A01: {type: highgain}                                       # z: forces x + y z/100 = 0
  SM1: {type: servo_multiplier}                               # out1 = y z / 100
wires:
  - -REF -> P01
  - SR1.cos -> P02
  - P01 -> A02.in1
  - P02 -> A02.in2
  - A02 -> SM1.shaft
  - A01 -> SM1.in1
  - SM1.out1 -> A01.in1
  - SR1.sin -> A01.in2
recorders:
  stripchart:
    channels:
      - {signal: SR1.sin, label: x}
      - {signal: A02, label: y}
      - {signal: A01, label: z}
  xy:
    - {x: SR1.sin, y: A01, label: z against x}
run: {duration: 10.0, record_interval: 0.02}

# Machine description: five PACE 231-R consoles of the TR65-79 size slaved to one mode control,
# for the segment-count scaling benchmark (the 20- and 40-segment Figure 29 circuits,
# benchmarks/bench_phase2.py), which no 1965 installation ran.
#
# This is a HYPOTHETICAL machine [estimate]: every count of pace-231r times five. EAI did expand 231-R
# installations with additional consoles, but these exact figures are not from a source.
# Everything else (reference, gains, time scales, cups) is that of pace-231r.
#
# Integrators are amplifiers with integrating networks: an integrator uses
# {amplifier: 1, integrator: 1}, so the 750 amplifiers include the 200 integrators.
# The reference supply (REF) is built in and not counted.

name: pace-231r-x5
title: EAI PACE 231-R, five slaved consoles (hypothetical)

v_ref: 100
gains: [1, 10]
amplifier_inputs: 6
high_gain: 1.0e7
pot_digits: 4
time_scales: [1, 10]
servo_cups: 5
resolver_cups: 2

resources:
  amplifier: 750          # 5 x 150 (integrators included)
  integrator: 200         # 5 x 40
  servo_multiplier: 50    # 5 x 10
  resolver: 20            # 5 x 4
  pot: 900                # 5 x 180 [estimate]
  squarer: 100            # 5 x 20 [estimate]
  function_generator: 50  # 5 x 10 [estimate]
  limiter: 100            # 5 x 20 [estimate]
  comparator: 50          # 5 x 10 [estimate]

type_resources:
  pot: {pot: 1}

resource_aliases:
  amplifiers: amplifier
  integrators: integrator
  servo_resolver: resolver
  multiplier: servo_multiplier
  potentiometer: pot
  attenuator: pot
  dfg: function_generator
  diode_function_generator: function_generator
  fixed_dfg: squarer

recorders:
  oscillographs: 10
  oscillograph_channels: 8
  xy_plotters: 5
  typewriters: 1

id_prefixes:
  reference: REF
  summer: A
  inverter: A
  highgain: A
  integrator: I
  pot: P
  servo_multiplier: SM
  resolver: SR
  squarer: [SQ, Q]
  function_generator: [DFG, F]
  limiter: L
  comparator: C
  step: S
  ramp: R
  sine_cosine: [SC, SR]   # a resolver turned at constant speed

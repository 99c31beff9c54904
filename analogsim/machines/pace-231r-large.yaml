# Machine description: a larger PACE 231-R installation, for patches that do not fit the
# console of TR65-79 (analogsim/machines/pace-231r.yaml).
#
# This is a HYPOTHETICAL machine [estimate]: two 231-R consoles of the TR65-79 size slaved
# to one mode control, i.e. every count of pace-231r doubled. EAI did expand 231-R
# installations with additional consoles, but these exact figures are not from a source.
# Everything else (reference, gains, time scales, cups) is that of pace-231r.
#
# Integrators are amplifiers with integrating networks: an integrator uses
# {amplifier: 1, integrator: 1}, so the 300 amplifiers include the 80 integrators.
# The reference supply (REF) is built in and not counted.

name: pace-231r-large
title: EAI PACE 231-R, two slaved consoles (hypothetical)

v_ref: 100
gains: [1, 10]
amplifier_inputs: 6
high_gain: 1.0e7
pot_digits: 4
time_scales: [1, 10]
servo_cups: 5
resolver_cups: 2

resources:
  amplifier: 300          # 2 x 150 (integrators included)
  integrator: 80          # 2 x 40
  servo_multiplier: 20    # 2 x 10
  resolver: 8             # 2 x 4
  pot: 360                # 2 x 180 [estimate]
  squarer: 40             # 2 x 20 [estimate]
  function_generator: 20  # 2 x 10 [estimate]
  limiter: 40             # 2 x 20 [estimate]
  comparator: 20          # 2 x 10 [estimate]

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
  oscillographs: 4
  oscillograph_channels: 8
  xy_plotters: 2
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

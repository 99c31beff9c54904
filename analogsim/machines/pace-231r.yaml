# Machine description: the EAI PACE 231-R as fitted for GM Defense Research Laboratories'
# mooring-line study (TR65-79, November 1965).
#
# Sources and status of each number:
#   [TR65-79]  read in the report: "the Pace Model 231-R fitted with 150 amplifiers,
#              40 integrators, 10 servo multipliers, and 4 servo resolvers, plus diode
#              squarers and other analog components"; results "read out on two eight-channel
#              oscillographs" and "an 11 by 17-inch x-y plotter"; a typewriter print-out.
#   [estimate] not stated anywhere we have read; a plausible figure for a 231-R console of
#              the period. Change it here when a primary source (the 231R-V Information
#              Manual, Aug 1964) says otherwise.
#   [emulator] a convention of analogsim, not a fact about the hardware.
#
# How the counts are used (analogsim/machine.py, MachineDescription.inventory/check_fits):
#   every component declares the machine resources it uses (`resources` in the component
#   contract); the inventory adds them up per resource and compares with `resources:` below.
#   * Integrators are amplifiers with an integrating (capacitor) network: an integrator uses
#     {amplifier: 1, integrator: 1}. So the 150 amplifiers INCLUDE the 40 integrators: a patch
#     may have at most 40 integrators and at most 150 amplifiers in all (summers, inverters,
#     high-gain amplifiers and integrators together), e.g. 40 integrators + 110 summers.
#   * The reference supply (+REF/-REF, the built-in REF component) is part of the console and
#     is not counted.
#   * A resource a component uses that is not listed here is one the machine does not have:
#     the patch does not fit.

name: pace-231r
title: EAI PACE 231-R (as fitted for TR65-79)

# Machine unit: every amplifier limits at +-v_ref volts. [verified for the EAI class of
# tube machines; 231-R primary source not read -> research notes 3.1]
v_ref: 100
# Input-network gains of an amplifier (resistor ratios 1 and 10). [research notes 3.2]
gains: [1, 10]
# Summing inputs per amplifier / integrator network. [estimate]
amplifier_inputs: 6
# Open-loop DC gain of a chopper-stabilised amplifier used without feedback. [estimate]
high_gain: 1.0e7
# Coefficient-pot dial resolution: four decimal digits (0.0000-1.0000). [research notes 3.2]
pot_digits: 4
# Time-scale programming: integrator rate multipliers selectable at the console. [estimate:
# x1 and x10; the 231R-V manual lists "Time-Scale Programming" without values]
time_scales: [1, 10]
# Potentiometer cups ganged on one servo-multiplier shaft. [estimate]
servo_cups: 5
# Spare cups on a servo resolver shaft, beyond its sine/cosine pair. [estimate]
resolver_cups: 2

resources:
  amplifier: 150          # [TR65-79] all operational amplifiers, integrators included
  integrator: 40          # [TR65-79] amplifiers with integrating networks (subset of the 150)
  servo_multiplier: 10    # [TR65-79]
  resolver: 4             # [TR65-79] servo resolvers
  pot: 180                # [estimate] coefficient potentiometers (manual and servo-set)
  squarer: 20             # [estimate] fixed diode function generators (x^2, x|x|); the report
                          #   says only "diode squarers"
  function_generator: 10  # [estimate] arbitrary (variable) diode function generators
  limiter: 20             # [estimate] diode limiters
  comparator: 10          # [estimate] electronic comparators with function relays

# Resources counted by component type, for types whose class declares none (the pot class
# declares no resources: a pot is a passive divider, but the console has only so many).
# A type's own `resources` win over these. [emulator]
type_resources:
  pot: {pot: 1}

# Other spellings of resource names that components may use. [emulator]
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

# Recording equipment. [TR65-79]
recorders:
  oscillographs: 2            # strip-chart recorders ...
  oscillograph_channels: 8    # ... of eight channels each
  xy_plotters: 1              # one 11x17-inch plotter; more X-Y plots mean successive runs
  typewriters: 1              # print-out of the digital voltmeter

# The console's numbering of components by type: patch files name components with these
# prefixes and a number (A001, I03, P017, SM2, SR1); a list gives accepted alternatives, the
# first being the usual one. A name that does not follow them is
# accepted with a warning. [emulator convention; the report's read-out shows amplifier
# numbers but their format is not legible]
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

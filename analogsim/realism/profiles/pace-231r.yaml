# Realism profile: the EAI PACE 231-R as it really was (GM Defense Research Laboratories,
# TR65-79, 1965). Every effect can be switched on or off on its own; equations and sources are
# in docs/realism.md.
#
# Source tags:
#   [TR65-79]   read in the GM DRL mooring-line report TR65-79 (1965), run on a PACE 231-R
#   [notes 3.1] verified facts of the research notes (analog_anchors.md section 3.1)
#   [notes 3.2] the research notes' "behaviour to model", marked there as unverified
#               order-of-magnitude figures for the class of machine
#   [estimate]  our own estimate, not read anywhere: change it when a primary source (the 231R-V
#               Information Manual, the EAI Handbook of Analog Computation) gives the number
realism: 1
name: pace-231r
title: EAI PACE 231-R as it really was (mostly estimates)
seed: 1965            # seeds every random draw: offsets, drifts, noise, error curves

effects:
  pot_loading:
    enabled: true
    source: "[notes 3.1] formula a/(1+a(1-a)R/R_L) (Pease); R and R_L: [estimate]"
    note: the load is read from the wiring at run time (compile step's loads)
    resistance_ohm: 30000       # [estimate] ten-turn wire-wound coefficient pot winding
    gain1_input_ohm: 1.0e+6     # [estimate] EAI-style 1 Mohm gain-1 input; a gain-10 input is 100 kohm
    windings_load: true         # a pot driving another pot or a servo/resolver cup sees its winding R

  pot_resolution:
    enabled: true
    source: "[notes 3.2] dials readable to 1 part in 10^4; machine description pot_digits"
    digits: null                # null: the machine's pot_digits (4): settings rounded to 1e-4

  pot_set:
    enabled: true
    source: "[notes 3.1] pot-set mode sets each dial with the real load connected"
    note: with pot_loading on, each dial is solved so that the loaded ratio is the coefficient

  servo_dynamics:
    enabled: true
    source: "[notes 3.2] small-signal bandwidth roughly 10-20 Hz, full-scale response a few Hz; values: [estimate]"
    natural_frequency_hz: 15.0  # [estimate] wn = 2 pi 15 rad/s
    damping: 0.7                # [estimate]
    max_rate_v_per_s: 1000.0    # [estimate] full scale (100 V) in 0.1 s; null: no rate limit

  resolver_dynamics:
    enabled: true
    source: "[notes 3.2] same servo bandwidth limits as the servo multipliers; values: [estimate]"
    natural_frequency_hz: 15.0  # [estimate] at r = v_ref (inverse mode: the loop gain scales with r)
    damping: 0.7                # [estimate]
    max_rate_v_per_s: 1000.0    # [estimate] 100 V of angle (180 degrees) in 0.1 s
    radius_normalised: false    # [estimate] true would model an AGC'd inverse-resolver servo

  resolver_wiper_noise:
    enabled: true
    source: "[TR65-79] p.41: noise 'most likely arose from the wiper contacts of the resolvers'; level and bandwidth: [estimate]"
    rms_fraction: 5.0e-4        # [estimate] 0.05 % of the pot's excitation, rms
    sample_interval_s: 0.002    # [estimate] about 250 Hz bandwidth (machine time)

  amplifier_offset:
    enabled: true
    source: "[notes 3.2] summer accuracy 0.01-0.05 % FS, offsets small but visible; value: [estimate]"
    max_junction_offset_v: 0.005   # [estimate] an inverter's output offset up to 0.01 % of reference

  integrator_drift:
    enabled: true
    source: "[notes 3.2] drift visible on long runs and on integrators (ramp error); value: [estimate]"
    max_drift_v_per_s: 0.001    # [estimate] 1 mV/s at time scale 1 (x k on the fast time scale)

  multiplier_static_error:
    enabled: true
    source: "[notes 3.2] servo-multiplier static accuracy about 0.05-0.1 % FS"
    fraction_fs: 0.001          # 0.1 % of the cup's excitation, largest error over the travel

  resolver_static_error:
    enabled: true
    source: "[notes 3.2] servo-resolver accuracy about 0.1-0.5 %"
    fraction_fs: 0.002          # 0.2 % of the excitation, largest error over a turn

  squarer_segments:
    enabled: true
    source: "[notes 3.2] biased-diode segments, scalloped error about 0.1-0.5 % FS; N: [estimate]"
    segments: 10                # [estimate] chord error h^2/(4 v_ref) = 0.25 % FS
    fit: chord                  # chord | equal_ripple (trimmed: +-0.125 % FS)

  overload_recovery:
    enabled: true
    source: "[notes 3.2] outputs saturate, overload lamps; recovery behaviour and times: [estimate]"
    windup_time_s: 0.05         # [estimate] the stabiliser winds up while overloaded
    recovery_time_s: 0.5        # [estimate] and unwinds with this time constant after
    max_windup_v: 5.0           # [estimate] largest wound-up offset at the output

analogsim_study: 1
title: Harmonic oscillator over omega and x0
# Every omega with every x0 (factorial): 3 x 4 = 12 runs of patches/examples/oscillator.yaml.
# Over one cycle at omega = 1 the oscillator returns to X = 100 x0 and V = 0; the peak |V| of
# I02 (the position) is 100 x0 volts for every omega, and nothing overloads.
patch: ../examples/oscillator.yaml        # relative to this file
vary:
  omega: [0.5, 1.0, 2.0]                  # rad/s, a named parameter of the patch (--set omega=...)
  x0: {range: [0.2, 0.8, 4]}              # 0.2, 0.4, 0.6, 0.8 m
design: factorial
outputs: [I02, I01]                       # position and velocity: final value, peak |V|, lamps
duration: 6.2832                          # machine seconds of OPERATE: one cycle at omega = 1

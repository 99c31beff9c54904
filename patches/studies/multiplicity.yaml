# TR65-79, Section I, "Variables studied":
#   "One of the limiting factors in this study was the multiplicity of cases. Desirably, the
#    problem should have been solved for several of each of the following: rope diameter, rope
#    type, current velocity structure, wind drag, water depth, scope (or tension) of mooring
#    line, wave height, wave frequency, current meter distribution ... If each tabulated
#    variable had a multiplicity of, perhaps, 3, there would be 3^9, or 19,683 cases, each
#    requiring roughly 10 minutes of computer time."
#
# This sheet is that study: the nine variables at three levels each, 19,683 cases. Each case
# is solved as the report did: the static rest state by the Phase I equations (direct solve),
# then the Phase II circuit (Figure 29) on the emulated PACE 231-R, scaled from a digital
# pre-run and run until the node loops repeat. One row per case: static T1, rope length,
# buoy offset, anchor angle; node-1 loop; top and bottom tension amplitudes; overload lamps.
#
#   analogsim sweep patches/studies/multiplicity.yaml --out runs/multiplicity --jobs 2
#   analogsim sweep patches/studies/multiplicity.yaml --out runs/mult-sample --sample 60
#
# Variables, sources and estimates: docs/multiplicity.md. Values a study does not vary take
# Case A's (steel, 1/2 in, strong current, 20-kn wind, 18,000 ft, T1 = 1/2 breaking strength,
# a meter at every node, 15 ft / 8 s); a `set:` mapping fixes any of them.
#
# The order below is the report's, except that the waves come last: the design varies the
# last name fastest, so the nine waves of one rest state follow each other and share its
# static solve and pre-runs (a worker gets them as one chunk).
analogsim_study: 1
title: "TR65-79 multiplicity: nine variables at three levels (3^9 = 19,683 cases)"
mooring: multiplicity
design: factorial
vary:
  # "rope diameter": "all with a diameter of 1/2 inch except for five cases of 2-inch nylon".
  # The report's two diameters and their geometric mean. Weight, breaking strength, stiffness
  # and the buoy drag (proportional to strength) scale as d^2 from the fitted 1/2-in ropes;
  # the rope drag as d.
  diameter_in: [0.5, 1, 2]
  # "rope type": "Only nylon, fiberglass, and steel were chosen". Glass has no dynamic spring
  # law in the report (Table 5 lost, and the dynamic study dropped it): E A is an ESTIMATE,
  # 1.0e6 lb for 1/2 in (docs/multiplicity.md).
  material: [steel, nylon, glass]
  # "current velocity structure": "Two basic water-velocity profiles were used": weak = basic
  # B ("a weak current of 0.5 knot ... California Current"), strong = basic A ("Wilson's
  # Design Current B ... the Gulf Stream"); moderate = basic A at half speed (not the
  # report's: an intermediate level between its two).
  current: [weak, moderate, strong]
  # "wind drag": Table 1's winds (profiles 3, 4, 5 share basic current A and differ only in
  # wind and buoy drag). The buoy drag is the fitted ratio of the current's own profile
  # (weak: 2, moderate/strong: 3) times ratio[wind's profile] / ratio[3], times the rope
  # strength ("buoy drag was assumed to be proportional to rope strength").
  wind_kn: [20, 50, 100]
  # "water depth": "Depths of 18,000, 6,000, and 1,800 feet were chosen as a reasonable
  # bracketing of practical conditions" (each with its printed node grid).
  depth_ft: [1800, 6000, 18000]
  # "scope (or tension)": T1 as a fraction of breaking strength. "The upper limit of tension
  # was usually half the breaking strength ... In some cases, however, the full breaking
  # strength was introduced at Node 1"; 0.2 is Case L's 1,440 of 7,200 lb, toward the slack
  # end. A rope that cannot reach the anchor depth at its T1 is a failed row saying so.
  t1_fraction: [0.2, 0.5, 1.0]
  # "current meter distribution": "one meter at each node" (the report's only one), meters
  # on the upper half of the rope only (nodes 1-5), and a bare rope.
  meters: [all, upper, none]
  # "wave frequency": the report's three longest periods of 2, 4, 8, 16 and 32 s; with the
  # heights below they give eight of the report's ten height/period pairs (and 5 ft / 32 s),
  # all waves the sea can make (50 ft at 4 s is steeper than a wave can stand).
  period_s: [8, 16, 32]
  # "wave height": "3 wave heights: 5, 15, and 50 feet".
  height_ft: [5, 15, 50]

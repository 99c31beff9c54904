problem: 1
base: ../lag.yaml
# The patch sheet of patches/examples/lag.yaml (python tools/make_scaled_patches.py
# writes it): the problem of ../lag.yaml with its numbers and dials pinned.
variables:
  y: {scale: 100}
sheet:
  notes:
    - "Y = 100 y, U = 100 u.  dY/dt = (U - Y)/tau  ->  integrator inputs (Y - U)/tau."
    - "lag.yaml runs it on the slow time scale (one machine second per problem second);"
    - "lag_fast.yaml is the same circuit with the time-scale switch at x10 and beta 0.1: the"
    - "integrators run ten times faster and the answer in problem time is the same."
    - "tau >= 1 (pot 1/tau), |u| <= 1."
  beta: 1
  time_scale: 1
  parameters: [tau, u]
  settings:
    P01: "=1/tau"      # Y / tau
    P02: "=u/tau"      # -U / tau  (from -REF)
  recorders:
    stripchart:
      channels: [{signal: I01, label: y, scale: 0.01, unit: "1"}]
  run: {record_interval: 0.01}

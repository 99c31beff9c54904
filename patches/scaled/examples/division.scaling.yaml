scaling_sheet: 1
problem: patches/problems/examples/division.yaml
method: bounds
beta: 1.0
time_scale: 1
time_unit: s
time_recovery: t = machine time / 1
t_signal_scale: 5.0
variables:
  x: {kind: algebraic, unit: '', scale_v_per_unit: 100.0, max_used: 0.4, amplifier: A03, expected_peak_v: 40.0,
    recovery: x = A03 / 100}
  y: {kind: algebraic, unit: '', scale_v_per_unit: 100.0, max_used: 0.9, amplifier: A02, expected_peak_v: 89.99999999999999,
    recovery: y = A02 / 100}
  z: {kind: algebraic, unit: '', scale_v_per_unit: 100.0, max_used: 1.3334, amplifier: A01, expected_peak_v: 76.9800218265271,
    recovery: z = A01 / 100}
coefficients:
- {term: 'x: +0.4*sin(0.628319*t)', into: A03.in1, from: A04, weight: 0.4, gain: 1, pot: P03, setting: 0.4,
  relative_error: 0.0}
- {term: 'y: -0.3*cos(0.628319*t)', into: A02.in1, from: SR1.cos, weight: 0.3, gain: 1, pot: P02, setting: 0.3,
  relative_error: 0.0}
- {term: 'y: +0.6*1', into: A02.in2, from: -REF, weight: 0.6, gain: 1, pot: P01, setting: 0.6, relative_error: 0.0}
- {term: 'z: numerator / denominator', into: A01.in2, from: A03, weight: 1.0, gain: 1, pot: null, setting: null,
  relative_error: 0.0}
expected_peaks_v: {A03: 40.0, A02: 90.0, A01: 76.9800218265, A04: 100.0}
problem_document:
  problem: 1
  title: Division z = -x / y through an implicit loop
  parameters: {f: 0.1}
  variables:
    x: {max: 0.4, scale: 100, amplifier: A03}
    y: {max: 0.9, scale: 100, amplifier: A02}
    z: {max: 1.3334, scale: 100, amplifier: A01}
  equations: [x = 0.4*sin(2*pi*f*t), y = 0.6 - 0.3*cos(2*pi*f*t), z = -x/y]
  time: {end: 10, unit: s}
  sheet:
    title: Division z = -100 x / y through an implicit loop
    notes: [A high-gain amplifier (no feedback element) drives its summing junction to zero. With the,
      'servo multiplier in its feedback path (shaft = y, cup fed by the amplifier''s own output z),',
      '  x + y z / 100 = 0   =>   z = -100 x / y ,   valid for y > 0 (the loop''s sign).', x = 40 sin(w
        t) on A03 from a resolver turned at constant speed; y = 60 - 30 cos(w t) >= 30 V.]
    parameters: [f]
    numbers: {SC1: SR1, P01: P03, P03: P01}
    settings:
      SR1: {frequency: =f}
    recorders:
      stripchart:
        channels:
        - {signal: A03, label: x}
        - {signal: A02, label: y}
        - {signal: A01, label: z}
      xy:
      - {x: A03, y: A01, label: z against x}
    run: {record_interval: 0.02}

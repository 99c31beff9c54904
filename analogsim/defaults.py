"""Every numeric default of analogsim, in one place.

Hardware constants of the EAI PACE 231-R (reference voltage, input gains, counts) live in the
machine description ``analogsim/machines/pace-231r.yaml``; the numbers here are the emulator's
own choices (step sizes, tolerances) and the fallbacks used when a description is silent.
"""

#: Machine unit: the +-100 V reference of the PACE 231-R. Every amplifier limits here.
V_REF = 100.0

#: Input-network gains a PACE amplifier offers (resistor ratios 1 and 10).
AMPLIFIER_GAINS = (1.0, 10.0)

#: Inputs per summing amplifier / integrator input network.
AMPLIFIER_INPUTS = 6

#: Open-loop DC gain of a chopper-stabilised amplifier used with no feedback element.
HIGH_GAIN = 1.0e7

#: Dial resolution of a ten-turn coefficient potentiometer: four decimal digits.
POT_DIGITS = 4

#: Cups ganged on one servo multiplier shaft, and spare cups on a servo resolver.
SERVO_MULTIPLIER_CUPS = 5
RESOLVER_SPARE_CUPS = 2

#: Resolver shaft angle scale: volts per degree (100 V = 180 degrees).
RESOLVER_VOLTS_PER_DEGREE = 100.0 / 180.0

#: Fixed-step RK4: steps per unit of the fastest integrator rate (1/(gain*time-scale)).
RK4_STEPS_PER_TIME_CONSTANT = 100.0
#: Upper bound of the default fixed step (machine seconds).
RK4_MAX_STEP = 0.01

#: Adaptive (Dormand-Prince 5(4)) tolerances, in volts.
ADAPTIVE_RTOL = 1.0e-7
ADAPTIVE_ATOL = 1.0e-7  # volts: 1e-9 of reference
ADAPTIVE_MAX_STEPS = 2_000_000

#: Algebraic-loop solver: Newton with finite-difference Jacobian (volts).
LOOP_TOL = 1.0e-9
LOOP_MAX_ITER = 50
LOOP_FD_STEP = 1.0e-6

#: RESET (IC) mode: passes of the IC networks until the integrator outputs settle.
IC_MAX_PASSES = 200
IC_TOL = 1.0e-12

#: Default samples recorded per machine second when a patch gives no output interval.
RECORD_INTERVAL = 0.01

#: Overload lamp: an output counts as overloaded above this fraction of its limit.
OVERLOAD_FRACTION = 1.0

#: Compiled path: RK4 segments run in the matrix form (engine/vector.py) when the patch has at
#: least this many affine components (summers, pots, integrators...). Below it the generated
#: scalar code is faster than numpy's per-call overhead (benchmarks/bench_engine.py).
VECTOR_MIN_AFFINE = 40

#: The matrix form uses sparse products (scipy.sparse) from this many matrix entries on: the
#: 20- and 40-segment mooring circuits (dense: about 100,000 and 350,000 entries, a few per cent
#: of them nonzero); below it numpy's dense products cost less.
VECTOR_SPARSE_MIN = 60_000

#: Events (comparator relays, engine/driver.py): a relay's throw is located in time within
#: this many machine seconds (times max(1, |t|)), in every method.
EVENT_TIME_TOL = 1.0e-10
#: A relay thrown back within this time of its last throw is chattering (a sliding mode: a
#: comparator held on its switching point): the driver holds it in its sliding mode.
RELAY_CHATTER_TIME = 1.0e-6
#: Sliding mode: the time step (machine seconds) of the finite difference that measures the
#: switching function's rate, and the time constant pulling the switching function back to 0,
#: in integration steps (2: stable and without overshoot for RK4 on a relay's own loop).
RELAY_SLIDE_PROBE = 1.0e-6
RELAY_SLIDE_STEPS = 2.0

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
#: The smallest |h lambda| on the boundary of RK4's stability region in the left half-plane
#: (2.62, at 125 degrees from the positive real axis; 2.785 on the negative real axis, 2.83 on
#: the imaginary axis): RK4 is stable for every decaying mode with |h lambda| below it.
RK4_STABILITY_RADIUS = 2.6
#: States a component declares fast and self-settling (``self_settling``: a servo shaft, whose
#: bandwidth is known) are stepped for stability only: h * (the circuit's spectral radius) at
#: most RK4_STABILITY_RADIUS / this margin (h wn <= 1 for a servo); the step's accuracy is
#: chosen on the slow modes alone (RK4_STEPS_PER_TIME_CONSTANT). At h wn = 1 RK4 follows a
#: servo's small-signal response to 1e-3 of its gain up to wn / 5 (tests/realism/test_servo_step.py).
RK4_FAST_STATE_MARGIN = 2.6
#: The automatic step may exceed those bounds by this fraction (never RK4_MAX_STEP): the driver
#: fits whole steps in a record interval, and a rate a hair above a round figure (a loaded pot,
#: a finite difference) would otherwise add a step to every interval.
RK4_STEP_SLACK = 0.01

#: Adaptive (Dormand-Prince 5(4)) tolerances, in volts.
ADAPTIVE_RTOL = 1.0e-7
ADAPTIVE_ATOL = 1.0e-7  # volts: 1e-9 of reference
ADAPTIVE_MAX_STEPS = 2_000_000

#: Algebraic-loop solver: Newton with finite-difference Jacobian (volts).
LOOP_TOL = 1.0e-9
LOOP_MAX_ITER = 50
LOOP_FD_STEP = 1.0e-6
#: A loop's first solve (no earlier answer to start from) starts where the machine's amplifiers
#: go out of RESET: every member at what it asks for with the others at 0 V, clipped at its
#: limit (a high-gain amplifier leaves 0 V towards the side its input drives it and saturates
#: there first). From there Newton walks to the branch the machine settles on: a square-root
#: loop (high gain, squarer feedback) started at 0 V takes the stable root, not the
#: regenerative one (tests/engine/test_loop_branch.py).

#: RESET (IC) mode: passes of the IC networks until the integrator outputs settle.
IC_MAX_PASSES = 200
IC_TOL = 1.0e-12

#: Default samples recorded per machine second when a patch gives no output interval.
RECORD_INTERVAL = 0.01

#: Record intervals per call of the native backend (engine/native.py): bounds the rows one call
#: holds and how long a run goes between the driver's budget checks (one per record).
NATIVE_CHUNK = 1024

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

#: The console (analogsim console): its port on 127.0.0.1 (231 for the PACE 231-R), the machine
#: thread's tick (seconds of wall time per OPERATE chunk), how long it waits for a page that
#: went away before it stops, the event stream's keep-alive, the frames kept for a slow page,
#: and the largest command it reads (bytes).
CONSOLE_PORT = 8231
CONSOLE_TICK = 0.05
CONSOLE_LINGER = 3.0
CONSOLE_HEARTBEAT = 1.0
CONSOLE_FRAMES_KEPT = 64
CONSOLE_MAX_POST = 65536
# ---- scaling (analogsim/scaling) -------------------------------------------------------------
#: The preferred series of scale factors and time scales: 1, 2, 5 per decade (their ratios are
#: short decimals a four-digit pot sets exactly).
SCALING_SERIES = (1.0, 2.0, 5.0)
#: The one relative tolerance of the coefficient arithmetic (a weight within it of 1 or 10 is a
#: direct cord; a weight within it of 10 still fits a gain-10 input).
SCALING_TOL = 1.0e-9
#: Headroom kept between a digitally pre-run peak and the reference (peak at <= 100/margin V).
SCALING_MARGIN = 1.1
#: Fastest rate of change (rad per machine second) a servo multiplier or resolver is asked to
#: follow: 1/30 of the servos' 15-Hz natural frequency (realism profile pace-231r, an estimate),
#: where a second-order servo's lag is a few hundredths of a radian.
SCALING_SERVO_OMEGA = 3.0
#: Samples of the digital pre-run (and of the ideal answer in a comparison) over the time span.
SCALING_PRERUN_SAMPLES = 4001
#: Recorded samples per run of a scaled patch.
SCALING_RECORD_SAMPLES = 1000
# -- limits on input files (analogsim/fileio.py; docs/reliability.md) --------------------------
#: Largest input file (patch, machine description, realism profile, study) read, in bytes.
MAX_INPUT_BYTES = 32 * 1024 * 1024
#: Deepest nesting of mappings and lists a YAML input may have.
MAX_YAML_DEPTH = 64
#: Nodes (mappings, lists and scalars) a YAML input may expand to through its aliases.
MAX_YAML_NODES = 1_000_000
#: Characters of scalars a YAML input may expand to through its aliases.
MAX_YAML_CHARS = 64 * 1024 * 1024
#: Patch documents remembered as valid against the schema (one empty marker file each under
#: ``<cache>/valid``, so a warm run skips jsonschema); past this many the folder is emptied.
MAX_VALID_MARKERS = 4096
#: Compiled generated programs kept on disk (``<cache>/code``, marshalled code objects keyed by
#: their source, so a warm run does not compile a large patch's program again; a few
#: megabytes each for the largest patches); past this many the folder is emptied.
MAX_CODE_FILES = 64
#: Components a patch may have once its templates are expanded (refused before they are
#: built). The largest machine described (five consoles) holds a few thousand.
MAX_COMPONENTS = 20_000

# -- budgets: work refused before it is allocated (analogsim/budget.py) -------------------------
#: Each is overridable (``--limit NAME=VALUE``, ``Budget(limits={...})``); the hard bounds below
#: them are not.
BUDGET_LIMITS = {
    "steps": 200_000_000,  # integration steps of one run (all rep-op cycles)
    "records": 20_000_000,  # samples recorded by one run (all cycles)
    "cycles": 1_000_000,  # rep-op cycles of one run
    "cases": 1_000_000,  # cases of one study
    "memory": 4 * 1024 ** 3,  # bytes one run's records (or one study's rows) may take
}
#: Smallest integration step (machine seconds), and smallest record interval, accepted at all.
MIN_STEP = 1.0e-9
#: Longest OPERATE (machine seconds) accepted at all.
MAX_DURATION = 1.0e7
#: Smallest adaptive tolerances accepted (rtol, relative; atol, volts): below them the step
#: size falls under the rounding of the time itself.
MIN_RTOL = 1.0e-13
MIN_ATOL = 1.0e-12
#: Bytes the engine holds per recorded value (a Python float in a tuple, then the arrays).
BYTES_PER_RECORDED_VALUE = 48
#: Parallel workers per core at most (``--jobs``).
JOBS_PER_CORE = 4
#: zlib level of the Phase II plots (xy.png, stripchart.png: two a study run): level 1
#: writes the same pixels as Pillow's default 6 in 0.6 of its time, in 15-20 % more bytes.
PLOT_PNG_LEVEL = 1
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

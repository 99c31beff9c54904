"""Class 4 of issue 12: work not bounded before allocation.

A study range of 1e9 values, 140 signals x 1e6 records, rep-op with 1e12 cycles and a duration
of 1e12 each ended in a MemoryError traceback after minutes. Now the budget (analogsim/budget.py)
estimates steps, records, cycles, cases and memory from the files alone and refuses in one line
saying what the work would need, in seconds, under a 3 GB address-space limit; the limits are
documented defaults that ``--limit`` raises."""
from .cli import EX, analogsim, small_patch


def test_a_study_range_of_a_billion_values_is_refused_before_it_is_made(tmp_path):
    study = tmp_path / "s.yaml"
    study.write_text(f"analogsim_study: 1\npatch: {EX / 'oscillator.yaml'}\n"
                     "vary:\n  omega: {range: [0.1, 1.0, 1000000000]}\noutputs: [I02]\n")
    r = analogsim("sweep", study, "--out", tmp_path / "o", timeout=60)
    r.one_line_error(2, "s.yaml:4", "1,000,000,000 values", "--limit cases")
    assert r.seconds < 30 and not (tmp_path / "o").exists()


def test_a_factorial_past_the_cases_budget_is_refused(tmp_path):
    study = tmp_path / "s.yaml"
    study.write_text(f"analogsim_study: 1\npatch: {EX / 'oscillator.yaml'}\nvary:\n"
                     "  omega: {range: [0.1, 1.0, 2000]}\n  x0: {range: [0.1, 0.9, 2000]}\n"
                     "outputs: [I02]\n")
    r = analogsim("sweep", study, "--out", tmp_path / "o", timeout=60)
    r.one_line_error(2, "4,000,000 cases", "--limit cases")


def many_signals(tmp_path, duration, interval):
    # 140 recorded signals: an integrator and 139 inverters of it
    comps = "".join(f"  A{i:02d}: {{type: inverter}}\n" for i in range(1, 140))
    wires = "".join(f"  - I01 -> A{i:02d}\n" for i in range(1, 140))
    p = tmp_path / "wide.yaml"
    p.write_text("analogsim: 1\nmachine: pace-231r-large\ncomponents:\n"
                 f"  I01: {{type: integrator, ic: 0}}\n{comps}wires:\n  - -REF -> I01.in1\n"
                 f"{wires}run: {{duration: {duration}, record_interval: {interval}}}\n")
    return p


def test_140_signals_by_a_million_records_is_refused_saying_what_it_needs(tmp_path):
    r = analogsim("run", many_signals(tmp_path, 10000, 0.01), timeout=60)
    # 140 signals and the reference's two outputs; a record at RESET, 1e6 in OPERATE, 1 in HOLD
    r.one_line_error(2, "wide.yaml", "field run.record_interval", "6.86 GB",
                     "1,000,002 samples of 142 signals", "--limit memory")
    assert r.seconds < 30


def test_a_trillion_rep_op_cycles_is_refused(tmp_path):
    p = small_patch(tmp_path, run="run: {duration: 0.1, repop: {cycles: 1000000000000}}")
    r = analogsim("run", p, timeout=60)
    r.one_line_error(2, "p.yaml", "field run.repop.cycles", "1,000,000,000,000 rep-op cycles")


def test_a_duration_of_1e12_is_refused(tmp_path):
    r = analogsim("run", small_patch(tmp_path, run="run: {duration: 1.0e12}"), timeout=60)
    r.one_line_error(2, "p.yaml", "field run.duration", "longest run")


def test_limits_are_documented_defaults_a_user_can_change(tmp_path):
    p = small_patch(tmp_path, run="run: {duration: 100}")
    r = analogsim("run", p, "--limit", "steps=1000", timeout=60)
    r.one_line_error(2, "10,000 integration steps", "limit of 1,000", "--limit steps")
    assert analogsim("run", p, timeout=120).returncode == 0
    r = analogsim("run", p, "--limit", "nosuch=1")
    r.one_line_error(2, "--limit", "steps, records, cycles, cases, memory")
    r = analogsim("run", p, "--limit", "steps=-5")
    r.one_line_error(2, "not a positive number")

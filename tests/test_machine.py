"""Machine descriptions: loading, context, inventory and the fit check."""
from __future__ import annotations

import pytest

from analogsim.component import REGISTRY, Component, MachineContext, register
from analogsim.errors import AnalogsimError, MachineError
from analogsim.machine import (DEFAULT_MACHINE, MACHINES_DIR, InventoryRow, MachineDescription,
                               available_machines, load_machine, machine_from_text,
                               resource_words, suggest_machine)
from analogsim.patch import check_machine, load_patch_text


def integrator_patch(n_integrators, machine="pace-231r", extra=""):
    """A patch with n integrators written through a template (each with its own IC)."""
    return f"""\
analogsim: 1
machine: {machine}
templates:
  stage:
    parameters: [n]
    components:
      I{{n:02d}}: {{type: integrator, ic: 0}}
instances:
  - {{template: stage, n: {list(range(1, n_integrators + 1))}}}
{extra}run: {{duration: 1}}
"""


# -- the built-in descriptions ------------------------------------------------------------------
def test_builtin_descriptions_are_listed():
    names = available_machines()
    assert "pace-231r" in names and "pace-231r-large" in names
    assert DEFAULT_MACHINE == "pace-231r"
    assert (MACHINES_DIR / "pace-231r.yaml").is_file()


def test_pace_231r_counts_from_tr65_79():
    m = load_machine("pace-231r")
    assert m.name == "pace-231r"
    assert m.v_ref == 100.0
    assert m.gains == (1.0, 10.0)
    assert m.time_scales == (1.0, 10.0)
    assert m.resources["amplifier"] == 150
    assert m.resources["integrator"] == 40
    assert m.resources["servo_multiplier"] == 10
    assert m.resources["resolver"] == 4
    for res in ("pot", "squarer", "function_generator", "limiter", "comparator"):
        assert m.resources[res] > 0
    assert m.oscillographs == 2 and m.oscillograph_channels == 8
    assert m.servo_cups == 5 and m.resolver_cups == 2
    assert m.high_gain == 1.0e7
    assert m.id_prefix("integrator") == "I"
    assert m.id_prefix("servo_multiplier") == "SM"
    assert m.path is not None and m.path.name == "pace-231r.yaml"


def test_large_description_is_bigger_everywhere():
    small, large = load_machine("pace-231r"), load_machine("pace-231r-large")
    for res, n in small.resources.items():
        assert large.resources[res] >= n
    assert large.resources["integrator"] > small.resources["integrator"]
    assert large.v_ref == small.v_ref and large.gains == small.gains


def test_description_documents_estimates_and_the_amplifier_interpretation():
    text = (MACHINES_DIR / "pace-231r.yaml").read_text()
    assert "[estimate]" in text
    assert "{amplifier: 1, integrator: 1}" in text
    assert "not counted" in text  # the reference supply


def test_context_carries_the_description():
    m = load_machine("pace-231r")
    ctx = m.context(10)
    assert isinstance(ctx, MachineContext)
    assert ctx.time_scale == 10.0
    assert ctx.v_ref == 100.0 and ctx.gains == (1.0, 10.0)
    assert ctx.amplifier_inputs == 6 and ctx.servo_cups == 5 and ctx.resolver_cups == 2
    assert ctx.time_scales == (1.0, 10.0)
    assert m.context().time_scale == 1.0


def test_context_refuses_a_time_scale_the_machine_has_not():
    with pytest.raises(MachineError) as exc:
        load_machine("pace-231r").context(3)
    assert "time scale" in exc.value.one_line() and "1, 10" in exc.value.one_line()


def test_unknown_machine_name():
    with pytest.raises(MachineError) as exc:
        load_machine("pace-999")
    msg = exc.value.one_line()
    assert "pace-999" in msg and "pace-231r" in msg


def test_machine_by_path(tmp_path):
    path = tmp_path / "tiny.yaml"
    path.write_text("name: tiny\nresources: {amplifier: 3, integrator: 1}\n"
                    "time_scales: [1, 100]\nhigh_gain: 1e6\n")
    m = load_machine(str(path))
    assert m.name == "tiny" and m.resources == {"amplifier": 3, "integrator": 1}
    assert m.time_scales == (1.0, 100.0)
    assert m.high_gain == 1e6
    # relative to a base directory (a patch's folder)
    assert load_machine("tiny.yaml", base_dir=tmp_path).name == "tiny"


@pytest.mark.parametrize("text, line, field, words", [
    ("name: x\nv_ref: -5\n", 2, "v_ref", "greater than 0"),
    ("name: x\nresources:\n  amplifier: 1.5\n", 3, "resources.amplifier", "whole number"),
    ("name: x\ncolour: red\n", 2, "colour", "unknown key"),
    ("name: x\ngains: [1, ten]\n", 2, "gains[1]", "number"),
    ("name: x\nrecorders: {plotters: 2}\n", 2, "recorders.plotters", "unknown recorder"),
    ("v_ref: 100\n", 1, "name", "needs 'name'"),
])
def test_bad_descriptions_name_file_line_and_field(text, line, field, words):
    with pytest.raises(MachineError) as exc:
        machine_from_text(text, file="m.yaml")
    err = exc.value
    assert err.file == "m.yaml" and err.line == line and err.field == field
    assert words in err.one_line()
    assert err.one_line().startswith(f"m.yaml:{line}: field {field}: ")


@pytest.mark.parametrize("text", ["- 1\n- 2\n", "", "name: [\n", b"name: \xff\n"])
def test_garbage_descriptions_are_machine_errors(text):
    with pytest.raises(MachineError):
        machine_from_text(text, file="m.yaml")


def test_description_built_in_code_has_defaults():
    m = MachineDescription(name="bare", resources={"amplifier": 2})
    assert m.context().v_ref == 100.0
    assert m.oscillographs == 2


# -- inventory ----------------------------------------------------------------------------------
def test_inventory_counts_integrators_as_amplifiers_and_skips_ref():
    patch = load_patch_text("""\
analogsim: 1
components:
  I01: {type: integrator, ic: 0}
  I02: {type: integrator, ic: 0}
  A01: {type: summer}
  P01: {type: pot, setting: 0.5}
  SM1: {type: servo_multiplier}
wires:
  - +REF -> P01
  - P01 -> A01
recorders:
  stripchart: {channels: [I01, I02]}
run: {duration: 1}
""", file="inv.yaml")
    rows = {r.resource: r for r in patch.machine.inventory(patch)}
    assert rows["amplifier"].used == 3  # two integrators and a summer
    assert rows["amplifier"].available == 150
    assert rows["integrator"].used == 2
    assert rows["pot"].used == 1  # counted by type (the pot class declares no resources)
    assert rows["servo_multiplier"].used == 1
    assert rows["oscillograph"].used == 1 and rows["oscillograph"].available == 2
    assert rows["integrator"].users == ("I01", "I02")
    assert all("REF" not in r.users for r in rows.values())
    assert all(r.fits for r in rows.values())
    # rows unpack as (resource, used, available), as the command line reads them
    res, used, avail = rows["integrator"]
    assert (res, used, avail) == ("integrator", 2, 40)
    assert patch.inventory() == patch.machine.inventory(patch)
    assert check_machine(patch) == patch.machine.inventory(patch)


def test_forty_integrators_fit_forty_one_do_not():
    patch = load_patch_text(integrator_patch(40), file="forty.yaml")
    rows = {r.resource: r for r in check_machine(patch)}
    assert rows["integrator"].used == 40 and rows["integrator"].spare == 0

    patch = load_patch_text(integrator_patch(41), file="big.yaml")
    with pytest.raises(MachineError) as exc:
        check_machine(patch)
    err = exc.value
    assert err.one_line() == ("big.yaml: does not fit: uses 41 integrators, the pace-231r has "
                              "40; use --machine pace-231r-large")
    assert err.resource == "integrator" and err.suggestion == "pace-231r-large"
    assert isinstance(err, AnalogsimError)
    assert not patch.machine.fits(patch)
    # the same check straight on the description
    with pytest.raises(MachineError):
        patch.machine.check_fits(patch)
    assert suggest_machine(patch, exclude="pace-231r") == "pace-231r-large"


def test_large_machine_takes_the_patch():
    patch = load_patch_text(integrator_patch(41, machine="pace-231r-large"), file="big.yaml")
    rows = {r.resource: r for r in check_machine(patch)}
    assert rows["integrator"].used == 41 and rows["integrator"].available == 80


def test_machine_override_replaces_the_file_machine():
    text = integrator_patch(41)
    patch = load_patch_text(text, file="big.yaml", machine="pace-231r-large")
    assert patch.machine.name == "pace-231r-large"
    check_machine(patch)


def test_nothing_fits_means_no_suggestion():
    # the largest machine file (pace-231r-x5, the scaling study's) has 200 integrators
    patch = load_patch_text(integrator_patch(201), file="huge.yaml")
    with pytest.raises(MachineError) as exc:
        check_machine(patch)
    assert "--machine" not in exc.value.one_line()
    assert "uses 201 integrators, the pace-231r has 40" in exc.value.one_line()


def test_the_next_machine_that_fits_is_suggested():
    patch = load_patch_text(integrator_patch(81), file="huge.yaml")
    with pytest.raises(MachineError) as exc:
        check_machine(patch)
    assert exc.value.one_line().endswith("use --machine pace-231r-x5")


def test_too_many_strip_charts():
    chart = "    - {channels: [I01]}\n"
    extra = "recorders:\n  stripchart:\n" + chart * 3
    patch = load_patch_text(integrator_patch(1, extra=extra), file="charts.yaml")
    with pytest.raises(MachineError) as exc:
        check_machine(patch)
    assert "uses 3 oscillographs, the pace-231r has 2" in exc.value.one_line()


class _Noise(Component):
    type_name = "test_noise_generator"
    PARAMS = {}
    resources = {"noise_generator": 1}

    def _setup(self):
        self.inputs = ()
        self.outputs = ("out",)
        self.feedthrough = frozenset()
        self.limits = {}

    def output(self, t, u, x):
        return [0.0 * t]


@pytest.fixture
def noise_type():
    assert _Noise.type_name not in REGISTRY
    register(_Noise)
    yield _Noise
    REGISTRY.pop(_Noise.type_name, None)


def test_a_resource_the_machine_has_not(noise_type):
    patch = load_patch_text("analogsim: 1\ncomponents:\n  N1: {type: test_noise_generator}\n"
                            "run: {duration: 1}\n", file="noise.yaml")
    rows = {r.resource: r for r in patch.inventory()}
    assert rows["noise_generator"].available == 0 and not rows["noise_generator"].fits
    with pytest.raises(MachineError) as exc:
        check_machine(patch)
    assert "uses 1 noise generator, the pace-231r has none" in exc.value.one_line()


def test_resource_aliases_and_type_resources():
    m = MachineDescription(name="m", resources={"resolver": 1, "pot": 2},
                           resource_aliases={"servo_resolver": "resolver"},
                           type_resources={"pot": {"pot": 1}})

    class Fake:
        type_name = "x"
        resources = {"servo_resolver": 1}

    class FakePot:
        type_name = "pot"
        resources = {}

    assert m.usage(Fake()) == {"resolver": 1}
    assert m.usage(FakePot()) == {"pot": 1}
    rows = {r.resource: r for r in m.inventory({"SR1": Fake(), "P1": FakePot(),
                                                "P2": FakePot()})}
    assert rows["resolver"].used == 1 and rows["pot"].used == 2


def test_inventory_row_and_words():
    row = InventoryRow("integrator", 41, 40)
    assert not row.fits and row.spare == -1
    assert resource_words("servo_multiplier") == "servo multipliers"
    assert resource_words("integrator", 1) == "integrator"


def test_naming_warnings_follow_the_numbering():
    patch = load_patch_text("""\
analogsim: 1
components:
  I01: {type: integrator, ic: 0}
  X1: {type: integrator, ic: 0}
  SR1: {type: sine_cosine, frequency: 1}
run: {duration: 1}
""", file="names.yaml")
    assert len(patch.warnings) == 1
    assert "X1" in patch.warnings[0] and "I<n>" in patch.warnings[0]

"""Every loader (patch, machine description, realism profile, study) fed random bytes and
random YAML trees, whole or grafted into a valid file: each answers with a valid object or one
``AnalogsimError`` line, never another exception (which the program would report as its own
failure)."""
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from analogsim.errors import AnalogsimError
from analogsim.machine import machine_from_text
from analogsim.patch import load_patch_text
from analogsim.realism.profile import load_profile
from analogsim.sweep import load_study

from .cli import EX, ROOT

SETTINGS = settings(max_examples=80, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow,
                                           HealthCheck.function_scoped_fixture])

scalars = (st.none() | st.booleans() | st.integers(-10 ** 6, 10 ** 6) |
           st.floats(allow_nan=True, allow_infinity=True) | st.text(max_size=12) |
           st.sampled_from(["=1/0", "=x", "I01", "-REF -> I01", "1e400", "pace-231r",
                            "factorial", "rk4", "adaptive", "{n}", "*", "&a"]))
trees = st.recursive(scalars, lambda c: st.lists(c, max_size=4) |
                     st.dictionaries(st.text(max_size=8) | st.sampled_from(
                         ["components", "wires", "run", "type", "enabled", "effects",
                          "resources", "vary", "patch", "seed", "duration"]), c, max_size=4),
                     max_leaves=25)

VALID = {
    "patch": (EX / "lag.yaml").read_text(),
    "machine": (ROOT / "analogsim" / "machines" / "pace-231r.yaml").read_text(),
    "profile": (ROOT / "analogsim" / "realism" / "profiles" / "pace-231r.yaml").read_text(),
    "study": f"analogsim_study: 1\npatch: {EX / 'lag.yaml'}\nvary:\n  tau: [0.5, 1.0]\n",
}


def load(kind, data, tmp_path):
    if kind == "patch":
        return load_patch_text(data, file="p.yaml")
    if kind == "machine":
        return machine_from_text(data, file="m.yaml")
    f = tmp_path / f"{kind}.yaml"
    f.write_bytes(data if isinstance(data, bytes) else data.encode("utf-8", "surrogatepass"))
    return load_profile(f) if kind == "profile" else load_study(f)


def answers(kind, data, tmp_path):
    try:
        obj = load(kind, data, tmp_path)
    except AnalogsimError as err:
        line = err.one_line()
        assert line and "\n" not in line, line
        return None
    assert obj is not None
    return obj


def graft(text, tree, key):
    doc = yaml.safe_load(text)
    target = doc
    path = [k for k in key.split(".") if k]
    for k in path[:-1]:
        target = target.setdefault(k, {}) if isinstance(target.get(k), dict) else target
    target[path[-1]] = tree
    return yaml.safe_dump(doc, allow_unicode=True)


KINDS = st.sampled_from(sorted(VALID))


@SETTINGS
@given(kind=KINDS, data=st.binary(max_size=300))
def test_random_bytes(tmp_path, kind, data):
    answers(kind, data, tmp_path)


@SETTINGS
@given(kind=KINDS, tree=trees)
def test_random_yaml_trees(tmp_path, kind, tree):
    answers(kind, yaml.safe_dump(tree, allow_unicode=True), tmp_path)


GRAFT_KEYS = {
    "patch": ["components", "components.I01", "wires", "run", "run.duration", "recorders",
              "parameters", "templates", "instances", "machine", "time_scale", "problem_time"],
    "machine": ["resources", "gains", "v_ref", "recorders", "id_prefixes", "type_resources"],
    "profile": ["effects", "effects.pot_loading", "seed", "name", "realism",
                "effects.squarer_segments", "effects.amplifier_offset"],
    "study": ["vary", "vary.tau", "patch", "design", "outputs", "set", "duration"],
}


@SETTINGS
@given(data=st.data(), kind=KINDS, tree=trees)
def test_random_trees_grafted_into_valid_files(tmp_path, data, kind, tree):
    key = data.draw(st.sampled_from(GRAFT_KEYS[kind]))
    answers(kind, graft(VALID[kind], tree, key), tmp_path)


@SETTINGS
@given(kind=KINDS, cut=st.integers(0, 2000), junk=st.binary(max_size=20))
def test_truncated_and_spliced_valid_files(tmp_path, kind, cut, junk):
    raw = VALID[kind].encode()
    cut = min(cut, len(raw))
    answers(kind, raw[:cut] + junk + raw[cut:cut + 200], tmp_path)

"""Realism profiles: the file format, the built-ins, variants (analogsim/realism/profile.py)."""
import pytest
import yaml

from analogsim.realism import EFFECTS, RealismError, available_profiles, load_profile
from analogsim.realism.profile import PROFILE_DIR, profile_from_dict


def test_builtins():
    assert {"ideal", "pace-231r"} <= set(available_profiles())
    ideal = load_profile("ideal")
    assert ideal.is_ideal and ideal.active == []
    pace = load_profile("pace-231r")
    assert pace.active == list(EFFECTS)
    assert pace.seed == 1965
    assert load_profile(None).is_ideal
    assert load_profile(pace) is pace


@pytest.mark.parametrize("name", ["ideal", "pace-231r"])
def test_every_effect_is_in_the_file_with_its_source_and_parameters(name):
    doc = yaml.safe_load((PROFILE_DIR / f"{name}.yaml").read_text())
    assert set(doc["effects"]) == set(EFFECTS)
    for ename, entry in doc["effects"].items():
        assert isinstance(entry["enabled"], bool)
        assert entry["source"].strip(), f"{ename} has no source"
        assert set(EFFECTS[ename].params) <= set(entry), f"{ename} misses a parameter"


def test_ideal_and_pace_share_their_parameters():
    ideal, pace = load_profile("ideal"), load_profile("pace-231r")
    for n in EFFECTS:
        assert ideal.effects[n].params == pace.effects[n].params


def test_load_from_a_path_and_defaults(tmp_path):
    f = tmp_path / "mine.yaml"
    f.write_text("realism: 1\nseed: 3\neffects:\n  pot_loading: {enabled: true, "
                 "resistance_ohm: 1.0e4, gain1_input_ohm: 1.0e6, source: estimate}\n")
    p = load_profile(str(f))
    assert p.name == "mine" and p.seed == 3 and p.active == ["pot_loading"]
    assert p.effects["pot_loading"]["resistance_ohm"] == 1.0e4
    assert p.effects["pot_loading"]["gain1_input_ohm"] == 1.0e6  # YAML 1.1 text "1.0e6"
    assert p.effects["pot_loading"]["windings_load"] is True  # default


@pytest.mark.parametrize("doc, message", [
    ({"realism": 2}, "realism: 1 is required"),
    ({"realism": 1, "effects": {"pot_lodaing": {}}}, "unknown realism effect 'pot_lodaing'"),
    ({"realism": 1, "effects": {"pot_loading": {"ohms": 3}}}, "has no parameter 'ohms'"),
    ({"realism": 1, "effects": {"pot_loading": {"enabled": "yes"}}}, "true or false"),
    ({"realism": 1, "effects": {"pot_set": {"values": {"P01": 1}}}}, "draws no per-component"),
    ({"realism": 1, "effects": {"squarer_segments": {"fit": "spline"}}}, "chord or equal_ripple"),
    ({"realism": 1, "effects": {"servo_dynamics": {"damping": "high"}}}, "expected a number"),
    ({"realism": 1, "colour": 1}, "unknown key 'colour'"),
    ({"realism": 1, "seed": -1}, "seed must be"),
])
def test_bad_profiles_one_line_errors(doc, message):
    with pytest.raises(RealismError, match=message) as err:
        profile_from_dict(doc, file="bad.yaml")
    assert "\n" not in str(err.value) and "bad.yaml" in str(err.value)


def test_unknown_profile_name():
    with pytest.raises(RealismError, match="no realism profile 'pace-9'"):
        load_profile("pace-9")


def test_variants():
    pace = load_profile("pace-231r")
    only = pace.only("pot_loading", "pot_set")
    assert only.active == ["pot_loading", "pot_set"]
    assert pace.active == list(EFFECTS)  # the original is untouched
    assert "servo_dynamics" not in pace.without("servo_dynamics").active
    tuned = load_profile("ideal").tuned("servo_dynamics", natural_frequency_hz=5.0)
    assert tuned.active == ["servo_dynamics"]
    assert tuned.effects["servo_dynamics"]["natural_frequency_hz"] == 5.0
    with pytest.raises(RealismError, match="no parameter"):
        pace.tuned("servo_dynamics", bandwidth=3)
    with pytest.raises(RealismError, match="unknown realism effect"):
        pace.only("servo")
    assert len(pace.describe()) == 2 + len(EFFECTS)

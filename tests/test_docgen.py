"""docs/components.md is generated from the component classes and is current."""
from analogsim import docgen
from analogsim.component import REGISTRY, component_class


def test_components_md_is_current():
    text = docgen.DOC_PATH.read_text(encoding="utf-8")
    assert text == docgen.components_markdown(), \
        "docs/components.md is stale: run python -m analogsim.docgen"


def test_every_registered_type_has_a_section_with_its_equation():
    component_class("reference")
    text = docgen.components_markdown()
    for name, cls in REGISTRY.items():
        assert f"\n## `{name}`\n" in text
        assert f"| [`{name}`](#{name}) |" in text
        doc_first = (cls.__doc__ or "").strip().splitlines()[0]
        assert doc_first in text


def test_probe_shows_the_signs_the_issue_names():
    component_class("reference")

    def probe(name, **params):
        for _, comp in docgen.variants(REGISTRY[name]):
            if all(comp.params.get(k) == v for k, v in params.items()):
                return dict(zip(comp.outputs, docgen.probe(comp)[0]))

    assert probe("servo_multiplier")["out1"] == 25.0         # shaft * in / 100, not inverted
    assert probe("squarer", function="square")["out"] == 25.0  # in^2 / 100, not inverted
    assert probe("summer")["out"] < 0 and probe("inverter")["out"] == -50.0
    assert probe("comparator")["out"] == 50.0                # a when in1 + in2 >= 0
    fwd = probe("resolver", mode="forward")                  # 50 V = 90 deg
    assert abs(fwd["sin"] - 50.0) < 1e-9 and abs(fwd["cos"]) < 1e-9
    text = docgen.components_markdown()
    signs = text.split("**Signs.**")[1].split("**Limits.**")[0]
    inverting, plain = signs.split("Not inverting")
    assert "`summer`" in inverting and "`servo_multiplier`" in plain and "`squarer`" in plain

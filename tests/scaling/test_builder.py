"""The patch builder's YAML text (analogsim/scaling/builder.py): ``dump`` writes with
libyaml's emitter where PyYAML has it; the text is PyYAML's own emitter's, byte for byte."""
import yaml

from analogsim.mooring import phase2
from analogsim.scaling import builder


def _python_dump(doc):
    return yaml.dump(doc, Dumper=yaml.SafeDumper, sort_keys=False, default_flow_style=None,
                     width=100, allow_unicode=True)


def test_dump_is_pyyamls_text():
    for case, height, period in (("A", 50, 16), ("C", 5, 2)):
        dsg = phase2.design(case, height, period, phase2.dyn.rest_state(case).segments)
        doc = builder._numbers(phase2.patch_document(dsg), 12)
        assert builder.dump(doc) == _python_dump(doc)
    odd = {"title": "y' \u2192 downstream: 'quoted' # not a comment", "list": [1.5e-12, -0.0, 3],
           "long": ["word " * 30], "empty": {}, "none": None, "flag": True}
    assert builder.dump(odd) == _python_dump(odd)

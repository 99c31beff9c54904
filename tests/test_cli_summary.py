"""The end-of-run summary covers every output in use: amplifiers as % of reference, and the
servo-multiplier and resolver cups, comparators and sources beside them; a hold_on that never
fired because its comparator was set from t = 0 is said."""
import analogsim
from analogsim.cli import summary_lines
from analogsim.patch import load_patch_text

from .test_checking import PATCH


def test_summary_lists_cups_resolver_and_comparator_outputs():
    patch = load_patch_text(PATCH, file="every.yaml")
    text = "\n".join(summary_lines(patch, analogsim.run(patch)))
    other = text.split("Peak |V| of the other outputs")[1]
    assert "SM1.out1" in other and "  25.00" in other.split("SM1.out1")[1].splitlines()[0]
    assert "SR1.c1_sin" in other and "SR1.c1_cos" not in other   # c1_cos drives nothing
    assert "SR1.sin" in text.split("Peak |V| of the other outputs")[0]  # an amplifier
    assert "C01.state" not in other and "P01.out" not in other


def test_summary_says_hold_on_never_fired():
    patch = load_patch_text(PATCH.replace("- A01 -> C01.in1", "- P01 -> C01.in1"),
                            file="set.yaml")
    result = analogsim.run(patch)
    assert result.stopped_by is None
    lines = summary_lines(patch, result)
    assert any(ln.startswith("hold_on C01 was at +100 V from t = 0") for ln in lines)

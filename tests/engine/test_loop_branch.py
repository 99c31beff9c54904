"""A square-root loop started at 0 V settles on the branch the machine settles on.

A high-gain amplifier A01 with a squarer in its feedback forces its summing junction to zero:
``-x + y**2/100 = 0``, so ``y = +10 sqrt(x)`` or ``y = -10 sqrt(x)``. Out of RESET the
amplifier sits at 0 V with its input at -x: it is driven positive, and on the positive root the
loop is degenerative (the return difference 1 + 2 A y / 100 > 0), on the negative root it is
regenerative (a real amplifier runs away from it). The loop solver must take the positive root
on every path, from the first evaluation on, and stay on it as x moves."""
import numpy as np
import pytest

import analogsim

PATCH = """\
analogsim: 1
title: Square root through an implicit loop, y = 10 sqrt(x)
machine: pace-231r
parameters: {{a: {a}}}
components:
  P01: {{type: pot, setting: "=a"}}
  RMP: {{type: ramp, slope: {slope}}}
  A01: {{type: highgain}}
  Q01: {{type: squarer}}
wires:
  - -REF -> P01
  - P01 -> A01.in1
  - RMP -> A01.in2
  - A01 -> Q01
  - Q01 -> A01.in3
run: {{duration: 1.0, record_interval: 0.05}}
"""


def _patch(tmp_path, a=0.5, slope=0.0, name="sqrt.yaml"):
    path = tmp_path / name
    path.write_text(PATCH.format(a=a, slope=slope))
    return analogsim.load(path)


def _expected(result, a, slope):
    x = 100.0 * a - slope * result.t  # the junction: -100 a + slope t + y^2/100 = 0
    return 10.0 * np.sqrt(x)


@pytest.mark.parametrize("fast", [False, True], ids=["reference", "compiled"])
@pytest.mark.parametrize("a", [0.5, 0.04])
def test_square_root_from_zero_volts_takes_the_stable_root(tmp_path, fast, a):
    result = analogsim.run(_patch(tmp_path, a=a), fast=fast)
    y = result.signal("A01")
    # finite open-loop gain: the junction is off by y/A, far below the 1e-6 V asked here
    assert np.allclose(y, _expected(result, a, 0.0), atol=1e-6)
    assert not result.overloads


@pytest.mark.parametrize("fast", [False, True], ids=["reference", "compiled"])
def test_square_root_follows_its_branch_as_the_input_moves(tmp_path, fast):
    # x from 50 V down to 10 V over the run: y from 70.7 V down to 31.6 V, always positive
    result = analogsim.run(_patch(tmp_path, a=0.5, slope=40.0), fast=fast)
    assert np.allclose(result.signal("A01"), _expected(result, 0.5, 40.0), atol=1e-6)


def test_square_root_batch_takes_the_stable_root_in_every_case(tmp_path):
    settings = (0.5, 0.2, 0.04)
    patches = [_patch(tmp_path, a=a, name=f"sqrt{k}.yaml") for k, a in enumerate(settings)]
    for a, result in zip(settings, analogsim.run_batch(patches)):
        assert np.allclose(result.signal("A01"), _expected(result, a, 0.0), atol=1e-6)

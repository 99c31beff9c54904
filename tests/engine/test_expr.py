"""Expression nodes (engine/expr.py): evaluation, rendered scalar and batch code, intervals.

A component's arithmetic exists once, as nodes; its evaluation, the generated scalar code (math
module, plain floats) and the batch code (numpy arrays) are all rendered from them, and the
bounds the code generator uses to leave out limits that never act are computed on them. These
tests hold the scalar and batch renderings equal to the last bit on random expressions and
inputs (and to numpy's own functions where there is one), and every value inside the bounds
computed from the bounds of the leaves.
"""
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from analogsim.component import MachineContext, component_class
from analogsim.engine import expr as E
from analogsim.realism.signals import BandNoise

U0, U1, X0 = E.inp(0, "in1"), E.inp(1, "in2"), E.state(0)
P0 = E.param("a", 0.25, 0.0, 1.0)
LEAF_BOUNDS = {U0: (-100.0, 100.0), U1: (-100.0, 100.0), X0: (-100.0, 100.0),
               E.TIME: (0.0, 10.0)}


def run_all(nodes, t, u, x):
    """(rendered scalar code, rendered batch code on a batch of one) of nodes at one point."""
    ev = E.Evaluator(nodes)
    scalar = ev.function(True)(t, u, x, ev.P, ev.A[True])
    batch = ev.function(False)(np.array([t]), [np.array([v]) for v in u],
                               [np.array([v]) for v in x], ev.P, ev.A[False])
    return [float(v) for v in scalar], [float(np.broadcast_to(v, (1,))[0]) for v in batch]


def test_operators_build_nodes_rendered_with_their_precedence():
    a = U0 * 2.0 + U1
    r = E.Renderer(True, lambda n: {"u": f"s{n.args[0]}", "x": "x0", "t": "_t"}.get(n.op, "p0"))
    lines, exprs = r.render([E.clip(a, -1.0, P0), -a, 1.0 - (U0 - U1), -(U0 - -2.0)])
    # the sum is used three times: one temporary; clip reads its operands as names
    assert lines == ["_e0 = s0 * 2.0 + s1"]
    assert exprs == ["(p0 if _e0 > p0 else (-1.0 if _e0 < -1.0 else _e0))", "-_e0",
                     "1.0 - (s0 - s1)", "-(s0 - -2.0)"]
    rb = E.Renderer(False, lambda n: f"s{n.args[0]}" if n.op == "u" else "p0")
    assert rb.render([E.where(U0 > 0.0, U0, -U1)])[1] == ["_np.where(s0 > 0.0, s0, -s1)"]


def test_nodes_are_immutable_shared_and_have_no_truth_value():
    assert U0 + 1.0 == U0 + 1.0 and hash(U0 + 1.0) == hash(U0 + 1.0)
    assert E.const(0.0) != E.const(-0.0)
    with pytest.raises(AttributeError):
        U0.op = "x"
    with pytest.raises(TypeError):
        bool(U0 > 1.0)


def test_evaluation_broadcasts_over_a_batch_axis():
    ev = E.Evaluator([E.where(U0 >= 0.0, U0 * P0, 0.0), E.call("abs", U1)])
    out = ev(0.0, [np.array([-2.0, 4.0]), np.array([-1.0, 3.0])], [])
    np.testing.assert_array_equal(out[0], [0.0, 1.0])
    np.testing.assert_array_equal(out[1], [1.0, 3.0])
    assert ev(0.0, [4.0, -1.0], []) == [1.0, 1.0]


def test_interp_and_clip_follow_numpy():
    xp, fp = E.array([-50.0, 0.0, 50.0]), E.array([-20.0, 10.0, 0.0])
    nodes = [E.interp(U0, xp, fp), E.clip(U0, -10.0, 10.0)]
    for v in (-80.0, -25.0, 0.0, 12.5, 50.0, 75.0):
        scalar, batch = run_all(nodes, 0.0, [v, 0.0], [0.0])
        assert scalar == batch == [float(np.interp(v, [-50, 0, 50], [-20, 10, 0])),
                                   float(np.clip(v, -10, 10))]
    ev = E.Evaluator([E.clip(U0, -1.0, 1.0)])
    assert math.isnan(ev(0.0, [math.nan], [])[0])  # NaN stays NaN
    assert np.isnan(ev(0.0, [np.array([math.nan, 3.0])], [])[0][0])


def test_bounds_of_common_shapes():
    bounds = E.bounds([-U0, U0 * P0, E.call("sin", U0) * 50.0, E.clip(U0 + U1, -5.0, 5.0),
                       E.call("abs", U0 - 150.0), U0 / 4.0, U0 * U1, U0 % 7.0],
                      LEAF_BOUNDS.get)
    assert bounds == [(-100.0, 100.0), (-100.0, 100.0), (-50.0, 50.0), (-5.0, 5.0),
                      (50.0, 250.0), (-25.0, 25.0), (-1e4, 1e4), (0.0, 7.0)]
    assert E.bounds([U0 / U1, U0 * 2.0], lambda n: None) == [E.UNBOUNDED, E.UNBOUNDED]
    assert E.bounds([U0 / (E.call("abs", U1) + 1.0)], LEAF_BOUNDS.get) == [(-100.0, 100.0)]


def test_unwired_inputs_read_ground_once_the_wiring_is_bound():
    summer = component_class("summer")("A1", {"gains": {"in2": 10}}, MachineContext())
    u = [1.0, 2.0, 3.0, 0.0, 0.0, 0.0]
    assert summer.output(0.0, u, [])[0] == -(1.0 + 20.0 + 3.0)  # not bound: every input read
    summer.bind_wiring({"in2"})
    assert summer.output(0.0, u, [])[0] == -20.0
    (node,) = summer.expressions("o")
    assert {leaf.args[0] for leaf in E.leaves([node]) if leaf.op == "param"} == {"gain:in2"}


def test_patches_differing_only_in_settings_share_one_structure():
    # pot settings, ICs and input gains are parameters of the generated program, not text
    from analogsim.engine.codegen import CodeGen
    from analogsim.engine.compiler import compile_patch
    from analogsim.patch import load_patch
    path = Path(__file__).resolve().parents[2] / "patches" / "examples" / "oscillator.yaml"
    a, b = load_patch(path), load_patch(path, overrides={"omega": 2.0})
    b.components["I01"].set_param("gains", {"in1": 1})
    b.components["I01"].set_param("ic", 50.0)
    ga, gb = (CodeGen(compile_patch(p)) for p in (a, b))
    assert ga.structure_key() == gb.structure_key()
    assert ga.param_values != gb.param_values
    k = ga.param_keys.index(("I01", "gain:in1"))
    assert (ga.param_values[k], gb.param_values[k]) == (10.0, 1.0)


def test_a_pot_set_directly_is_read_at_once():
    pot = component_class("pot")("P1", {"setting": 0.5}, MachineContext())
    assert pot.output(0.0, [100.0, 0.0], [])[0] == 50.0
    pot.setting = 0.25  # a trim sets the dial itself
    assert pot.output(0.0, [100.0, 0.0], [])[0] == 25.0


def test_band_noise_is_the_same_number_on_every_path():
    n = BandNoise(4, "resolver_wiper_noise", "SR1", "sin", interval=0.002)
    t = np.linspace(0.0, 0.05, 97)
    va = n(t)
    for k in (0, 13, 96):
        assert n(float(t[k])) == va[k]  # scalar (math) and numpy flavours, bit for bit
    nodes = [n.emit(E.Context(), E.TIME)]
    scalar, batch = run_all(nodes, 0.0137, [], [])
    assert scalar == batch == [n(0.0137)]


# -- property: rendered scalar, rendered batch and evaluated values agree; bounds hold -----------
_leaf = st.sampled_from([U0, U1, X0, P0, E.TIME]) | \
    st.floats(-10.0, 10.0, allow_nan=False).map(E.const)


def _grow(children):
    two = st.tuples(children, children)
    return st.one_of(
        two.map(lambda ab: ab[0] + ab[1]), two.map(lambda ab: ab[0] - ab[1]),
        two.map(lambda ab: ab[0] * ab[1]), children.map(lambda a: -a),
        st.tuples(children, st.sampled_from([0.5, 3.0, -4.0, 7.0])).map(lambda a: a[0] / a[1]),
        children.map(lambda a: a % 7.0),
        st.tuples(st.sampled_from(["abs", "sin", "cos", "floor"]), children).map(
            lambda a: E.call(a[0], a[1])),
        st.tuples(st.sampled_from(["min", "max"]), two).map(
            lambda a: E.call(a[0], *a[1])),
        st.tuples(two, two).map(lambda a: E.where((a[0][0] > a[0][1]) | (a[0][0] <= -1.0),
                                                  a[1][0], a[1][1])),
        st.tuples(children, st.floats(-50.0, 0.0), st.floats(0.0, 50.0)).map(
            lambda a: E.clip(a[0], a[1], a[2])),
        children.map(lambda a: E.interp(a, E.array([-20.0, 0.0, 30.0]),
                                        E.array([5.0, -3.0, 8.0]))),
    )


_expr = st.recursive(_leaf, _grow, max_leaves=12)
_volt = st.floats(-100.0, 100.0, allow_nan=False)


@settings(max_examples=300, deadline=None)
@given(st.lists(_expr, min_size=1, max_size=3), _volt, _volt, _volt, st.floats(0.0, 10.0))
def test_scalar_and_batch_renderings_agree_and_bounds_hold(nodes, u0, u1, x0, t):
    scalar, batch = run_all(nodes, t, [u0, u1], [x0])
    for s, b in zip(scalar, batch):
        assert s == b or (math.isnan(s) and math.isnan(b)), (s, b)
    for s, (lo, hi) in zip(scalar, E.bounds(nodes, LEAF_BOUNDS.get)):
        assert math.isnan(s) or lo <= s <= hi, (s, lo, hi)
    numpy_sin = E.Evaluator([E.call("sin", n) for n in nodes])
    for s, v in zip(numpy_sin(t, [u0, u1], [x0]), numpy_sin(np.array([t]), [u0, u1], [x0])):
        assert s == float(np.ravel(v)[0])  # math.sin and np.sin on the same value


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(-50.0, 50.0) | st.integers(-3, 3).map(float), min_size=1,
                max_size=E.INLINE_INTERP + 4),
       st.lists(st.floats(-20.0, 20.0), min_size=E.INLINE_INTERP + 4,
                max_size=E.INLINE_INTERP + 4),
       st.lists(st.floats(-60.0, 60.0) | st.just(math.nan), min_size=1, max_size=8))
def test_scalar_interp_written_out_is_the_helper_bit_for_bit(xp, fp, values):
    # a short table is written out as nested conditionals; ties, repeated breakpoints (steps),
    # the clamped ends and NaN as the helper (np.interp) gives them
    xp = sorted(xp)
    fp = fp[:len(xp)]
    ev = E.Evaluator([E.interp(U0 * 1.0, E.array(xp), E.array(fp))])
    f = ev.function(True)
    for v in values + xp:
        got, want = f(0.0, [v], [], ev.P, ev.A[1])[0], E._interp(v, tuple(xp), tuple(fp))
        assert got == want or (math.isnan(got) and math.isnan(want)), (v, got, want)


def test_folds_are_exact_for_every_operand():
    # the folds made at construction give the bits of the operations they replace, signed
    # zeros, infinities and NaN included; constant operands become one constant
    assert U0 * 1.0 is U0 and 1.0 * U0 is U0 and U0 / 1.0 is U0 and U0 - 0.0 is U0
    assert E.const(2.0) * 3.0 + 1.0 == E.const(7.0) and -E.const(2.0) == E.const(-2.0)
    assert U0 + 0.0 != U0  # -0.0 + 0.0 is +0.0: not folded
    specials = [0.0, -0.0, 1.5, -2.25, math.inf, -math.inf, math.nan, 1e308]
    forms = [lambda a, b: a * 1.0, lambda a, b: -1.0 * a, lambda a, b: a / -1.0,
             lambda a, b: a + -0.0, lambda a, b: -0.0 + a, lambda a, b: a - 0.0,
             lambda a, b: a + -b, lambda a, b: -b + a, lambda a, b: a - -b,
             lambda a, b: -(-a)]
    for build in forms:
        ev = E.Evaluator([build(U0, U1)])
        for a in specials:
            for b in specials:
                got, want = ev(0.0, [a, b], [])[0], build(a, b)
                assert (math.isnan(got) and math.isnan(want)) or \
                    (got == want and math.copysign(1.0, got) == math.copysign(1.0, want)), \
                    (a, b, got, want)


def test_scalar_min_max_floor_are_the_builtins():
    ev = E.Evaluator([E.call("min", U0, U1), E.call("max", U0, U1), E.call("floor", U0)])
    for a in (0.0, -0.0, 1.5, -2.5, math.inf, -math.inf, math.nan):
        for b in (0.0, -0.0, 1.5, -2.5, math.nan):
            lo, hi, fl = ev(0.0, [a, b], [])
            for got, want in ((lo, min(a, b)), (hi, max(a, b))):
                assert (math.isnan(got) and math.isnan(want)) or (
                    got == want and math.copysign(1.0, got) == math.copysign(1.0, want))
            if math.isfinite(a):
                assert fl == math.floor(a) and isinstance(fl, float)

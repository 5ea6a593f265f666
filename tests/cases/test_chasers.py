"""The chasing obstacle: its rule, its simulator, and its symbolic evasion fixpoint against the explicit product."""

from __future__ import annotations

import numpy as np
import pytest

from abstraction import InputError
from cases import build_case, build_case_spec, build_world, unregister_case_kind
from cases.chasers import ChaserRule, register_chaser
from cases.missions import build_mission, solve_mission


@pytest.fixture
def kinds():
    register_chaser("test-evasion", moves="king", half_speed=True)
    register_chaser("test-rook", moves="rook", half_speed=False)
    yield
    unregister_case_kind("test-evasion")
    unregister_case_kind("test-rook")


def scenario(kind: str, n: int, c: int = 0, box=None, obstacles=()):
    world = build_world([[0, n], [0, n]], 0.5, [0.5, 0.5], [n - 0.5, 0.5], list(obstacles), corner_cutting=True)
    box = box or [[n - 2, n], [n - 2, n]]
    params = {"count": c} if kind == "test-evasion" else {}
    return world, build_case_spec(world, kind, period=1, movers=[{"box": box}], **params)


def explicit(model, mission):
    saved = model.rules.solve_mission
    model.rules.solve_mission = lambda *a, **k: None
    try:
        return solve_mission(model, mission)
    finally:
        model.rules.solve_mission = saved


@pytest.mark.parametrize("n,c,known", [(8, 0, True), (8, 1, False), (16, 3, True), (16, 4, False)])
def test_published_answers(kinds, n, c, known):
    world, spec = scenario("test-evasion", n, c)
    result = solve_mission(build_case(world, spec), build_mission(world, avoid=["hit"]))
    assert result.realizable is known
    assert "own method" in result.route


@pytest.mark.parametrize("seed", range(12))
def test_the_fixpoint_agrees_with_the_explicit_product(kinds, seed):
    rng = np.random.default_rng(seed)
    n, c = int(rng.integers(4, 8)), int(rng.integers(0, 3))
    x, y = int(rng.integers(1, n - 1)), int(rng.integers(1, n - 1))
    kind = "test-evasion" if seed % 3 else "test-rook"
    world, spec = scenario(kind, n, c, box=[[x - 1, x + 1], [y - 1, y + 1]] if (x, y) != (1, 1) else None)
    mission = build_mission(world, avoid=["hit"])
    model = build_case(world, spec)
    own = solve_mission(model, mission)
    reference = explicit(build_case(world, spec), mission)
    assert own.realizable == reference.realizable, (n, c, x, y, kind)


def test_the_simulator_makes_only_the_rules_moves(kinds):
    world, spec = scenario("test-evasion", 6, 1)
    model = build_case(world, spec)
    rule = model.rules.explicit_rule(model)
    rng = np.random.default_rng(0)
    state = model.reset()
    for k in range(200):
        new = model.step(rng, state, [world.start_cell])
        assert model.rules.check_change(model, state, new, [world.start_cell], k + 1) is None
        assert new.glitches <= 1
        state = new
    jump = rule.state_of(rule.words_of([0], [0], [0])[0], state, 201)
    if rule.position_of(state.movers[0]) not in (0, 1, rule.shape[1], rule.shape[1] + 1):
        assert model.rules.check_change(model, state, jump, [world.start_cell], 201) is not None


def test_half_speed_spends_glitches(kinds):
    world, spec = scenario("test-evasion", 5, 1)
    model = build_case(world, spec)
    rule = model.rules.explicit_rule(model)
    words = rule.initial_words()[None, :]
    _, after = rule.moves(words)
    pos, moved, glitches = rule.fields(after)
    assert set(glitches[moved == 1].tolist()) == {1}  # it just "moved": moving again spends a glitch
    _, again = rule.moves(after[(moved == 1)][:1])
    assert (rule.fields(again)[1] == 0).all()  # the budget is spent: it can only stand still


def test_bad_parameters_are_refused(kinds):
    world = build_world([[0, 6], [0, 6]], 0.5, [0.5, 0.5], [5.5, 0.5])
    with pytest.raises(InputError, match="aligned to the cells"):
        build_case_spec(world, "test-rook", movers=[{"box": [[1.5, 3.5], [1, 3]]}])
    with pytest.raises(InputError, match="one cell per axis"):
        build_case_spec(world, "test-rook", movers=[{"box": [[2, 4], [2, 4]], "step": [2, 1]}])
    with pytest.raises(InputError, match="exactly one obstacle"):
        build_case_spec(world, "test-rook", movers=[])
    with pytest.raises(InputError, match="count"):
        build_case_spec(world, "test-evasion", count=-1, movers=[{"box": [[2, 4], [2, 4]]}])


def test_rule_positions_round_trip(kinds):
    world, spec = scenario("test-rook", 6, box=[[2, 4], [1, 3]])
    model = build_case(world, spec)
    rule = model.rules.explicit_rule(model)
    assert isinstance(rule, ChaserRule)
    p = rule.initial_position
    assert rule.position_of(rule.box_of(p)) == p
    occ = rule.occupancy(rule.initial_words()[None, :])[0]
    assert occ.sum() == 4 and world.grid.blocked_by_boxes([rule.box_of(p)]).tolist() == occ.tolist()

"""The schedule's phase automaton: compressed, frozen, and free long periods (the robot ends them)."""

from __future__ import annotations

import numpy as np
import pytest

from abstraction import InputError
from abstraction.exploration import VERTEX_ENVIRONMENT, VERTEX_PLANNER, explore_game
from abstraction.phases import build_phases, free_long_periods, frozen_after
from cases import build_case, build_case_spec, build_world
from cases.methods.explicit import explicit_rule_of


def test_free_long_periods_keeps_the_short_ones_whole_and_frees_the_rest():
    table = free_long_periods(2, "paper", keep=4)  # 2, 2, 4 kept; 12, 48, ... one free phase
    assert table.lengths == (2, 2, 4, 12) and table.kept == (2, 2, 4, 1)
    free = table.offset[-1]
    assert table.may_end[free] and int(table.next_phase[free]) == free and not table.ends_period[free]
    assert int(table.next_type[-1]) == table.n_types - 1 and table.tail_merged
    assert not table.may_end[:free].any() and table.may_end.sum() == 1
    # the kept periods end exactly at their last move
    assert np.flatnonzero(table.ends_period).tolist() == [1, 3, 7]
    with pytest.raises(InputError):
        free_long_periods(0, "paper", keep=4)
    with pytest.raises(InputError):
        free_long_periods(1, "weekly", keep=4)


def test_other_tables_have_no_free_phase():
    assert build_phases(1, "paper", cap=8).may_end is None
    assert frozen_after(build_phases(1, "paper", cap=8), 2).may_end is None


def test_a_move_in_a_free_period_may_end_it_or_go_on():
    world = build_world(bounds=[[0, 1.2], [0, 0.8]], h=0.2, start=[0.2, 0.2], goal=[1.0, 0.6])
    spec = build_case_spec(world, "2a", count=1, period=1, schedule="paper", region=[[0.4, 0.8], [0, 0.8]])
    model = build_case(world, spec)
    rule = explicit_rule_of(model)
    table = free_long_periods(1, "paper", keep=1)
    game = explore_game(rule, world.grid, world.static_blocked, world.start_cell, None, table, max_states=10**6)
    ids = np.arange(game.n_vertices)
    kind = game.kind(ids)
    free = np.flatnonzero((kind == VERTEX_PLANNER) & (game.phase(ids) == table.offset[-1]))
    assert free.shape[0] > 0
    for v in free.tolist():
        succ = game.game.successors(v)
        planner = succ[kind[succ] == VERTEX_PLANNER]
        env = succ[kind[succ] == VERTEX_ENVIRONMENT]
        # the same cells both ways: going on (still free) or ending the period
        assert sorted(game.cell(planner).tolist()) == sorted(game.cell(env).tolist())
        assert (game.phase(planner) == table.offset[-1]).all()

"""Case 4's ``fenced-movers``: movers the robot keeps clear of fenced off; a win there is a real win (issue 24).

On tiny random worlds with two or three movers, every win it claims is a
win of the exhaustive solver (an independent reading of the rules) within
its bound, and its strategy, played in the real case (every mover
present) against the checked adversary, arrives within that bound.  On
paper-3d-b with a third mover over the start, unknown before, it proves
the win.
"""

from __future__ import annotations

import math
import zlib

import numpy as np
import pytest

from cases import build_case
from cases.kinds.case4.fenced import FencedWorld, mover_reach
from cases.methods import Budget, Status, get_method
from cases.methods.explicit import explicit_rule_of
from otg_games.loop import run_on_the_go
from otg_games.verdicts.game_planner import GamePlanner
from otg_games.verdicts.variants import variant
from otg_games.verdicts.verdict import solve_case
from tests.cases.reference_game import reference_value
from tests.cases.tiny_cases import random_tiny_case
from tests.otg_games.test_adversary import CheckedAdversary
from tests.reference_scale import scaled


def _played_within(world, spec, verdict, seeds=2):
    for seed in range(seeds):
        trace = run_on_the_go(world, spec, GamePlanner(verdict=verdict), seed=seed, environment=CheckedAdversary(4),
                              max_steps=verdict.steps_upper + 5)
        assert trace.outcome.value == "reached", trace.message
        assert trace.steps <= verdict.steps_upper, (trace.steps, verdict.steps_upper)


@pytest.mark.parametrize("schedule", ["constant", "paper"])
def test_every_win_it_claims_is_the_exhaustive_solvers_and_its_strategy_arrives(schedule):
    rng = np.random.default_rng(zlib.crc32(f"fenced-movers {schedule}".encode()))
    method = get_method("fenced-movers")
    checked = claimed = 0
    while checked < scaled(12):
        drawn = random_tiny_case(rng, "4", schedule, max_x=6, max_y=4, min_side=1, max_movers=3)
        if drawn is None or len(drawn[1].movers) < 2:
            continue
        world, spec = drawn
        model = build_case(world, spec)
        if method.applies(model) is not None or not method.candidate_sets(model):
            continue
        try:
            ref = reference_value(world, spec, max_states=60_000)
        except RuntimeError:
            continue
        checked += 1
        result = method.solve(model, Budget())
        assert result.status is not Status.NOT_WINNABLE
        if result.status is Status.WINNABLE:
            claimed += 1
            assert ref < math.inf and ref <= result.steps_upper, (schedule, ref, result.steps_upper, result.reason)
            verdict = solve_case(world, spec, method="fenced-movers")
            assert verdict.steps_lower <= ref <= verdict.steps_upper
            _played_within(world, spec, verdict)
    assert claimed > 0, "no draw was won with movers fenced off: the draw needs widening"


def test_the_fence_is_every_cell_a_mover_can_reach_and_keeps_off_the_other_movers():
    rng = np.random.default_rng(zlib.crc32(b"fence"))
    method = get_method("fenced-movers")
    seen = 0
    while seen < 20:
        drawn = random_tiny_case(rng, "4", "constant", max_x=6, max_y=4, max_movers=3)
        if drawn is None or len(drawn[1].movers) < 2:
            continue
        world, spec = drawn
        model = build_case(world, spec)
        if method.applies(model) is not None:
            continue
        seen += 1
        rule = explicit_rule_of(model)
        for fenced, fence, d in method.candidate_sets(model):
            union = np.zeros(world.grid.n_cells, dtype=bool)
            for i in fenced:
                union |= mover_reach(rule.lattices[i], world.grid.n_cells)
            assert np.array_equal(fence, union)
            assert not fence[world.start_cell] and not fence[world.goal_cell] and d >= 0
            for j in set(range(len(rule.lattices))) - set(fenced):
                lat = rule.lattices[j]
                cells = lat.cells[lat.allowed]
                assert not fence[cells[cells >= 0]].any()
            reduced = FencedWorld("w", world.grid, world.start, world.goal, world.obstacles, fence=fence)
            assert np.array_equal(reduced.static_blocked, world.static_blocked | fence)


def test_it_proves_the_win_of_paper_3d_b_with_a_third_mover():
    world, spec = variant("3d-b case 4, a third mover", "constant")
    verdict = solve_case(world, spec)
    assert verdict.winnable is True and verdict.method == "fenced-movers", verdict.reason
    assert verdict.steps_lower == 20 and verdict.steps_upper >= 20
    _played_within(world, spec, verdict, seeds=1)

"""Case 2a's ``every-move`` bound: a placement before every move is a stronger environment (issue 24).

On tiny random worlds under every period and both schedules, where it
claims a win the exhaustive solver's minimax is finite and at most its
bound, and its strategy (:class:`abstraction.DescendValues`) arrives
within the bound against the adversary, every change checked by the
kind's own rule.  It also decides 3D worlds no exact method fits.
"""

from __future__ import annotations

import math
import zlib

import numpy as np
import pytest

from cases import build_case, get_world, paper_case
from cases.methods import Budget, Status, get_method
from otg_games.loop import run_on_the_go
from otg_games.verdicts.game_planner import GamePlanner
from otg_games.verdicts.verdict import solve_case
from tests.cases.reference_game import reference_value
from tests.cases.tiny_cases import random_tiny_case
from tests.otg_games.test_adversary import CheckedAdversary
from tests.reference_scale import scaled


@pytest.mark.parametrize("schedule", ["constant", "paper"])
def test_its_bound_holds_and_its_strategy_arrives_within_it(schedule):
    rng = np.random.default_rng(zlib.crc32(f"every-move {schedule}".encode()))
    method = get_method("every-move")
    claimed = checked = 0
    while checked < scaled(25):
        drawn = random_tiny_case(rng, "2a", schedule, max_x=5, max_y=4)
        if drawn is None:
            continue
        world, spec = drawn
        model = build_case(world, spec)
        if method.applies(model) is not None:
            continue
        try:
            ref = reference_value(world, spec, max_states=60_000)
        except RuntimeError:
            continue
        checked += 1
        result = method.solve(model, Budget())
        if result.status is not Status.WINNABLE:
            continue
        claimed += 1
        where = (schedule, spec.period, world.grid.shape, world.start.tolist(), world.goal.tolist())
        assert ref != math.inf and ref <= result.steps_upper, (where, ref, result.steps_upper)
        verdict = solve_case(world, spec, method="every-move")
        trace = run_on_the_go(world, spec, GamePlanner(verdict=verdict), seed=checked,
                              environment=CheckedAdversary(4), max_steps=verdict.steps_upper + 5)
        assert trace.outcome.value == "reached" and trace.steps <= verdict.steps_upper, (where, trace.message)
    assert claimed > checked // 3, (claimed, checked)


def test_it_decides_a_3d_case_no_exact_method_fits():
    world = get_world("paper-3d-a")
    spec = paper_case("2a", world, count=4, period=2, region=[[3.4, 4.8], [3.2, 8.0], [0.0, 9.2]])
    verdict = solve_case(world, spec)
    assert verdict.winnable and verdict.method == "every-move"
    assert verdict.steps_lower == 35 <= verdict.steps_upper <= 45, verdict.summary()

"""The on-the-fly method (issue 24's general method) against the exhaustive solver, by play, and by what it skips.

* On tiny random worlds of every kind under both schedules its verdict is
  :mod:`tests.cases.reference_game`'s, its bounds contain the real
  minimax, and they are exact where they say so.
* Its wins are played by the on-the-go loop against the adversary (every
  change checked by the kind's own rule): the robot arrives within the
  upper bound.  Its losses go through the driver's replay under the
  simulator's rule.
* Where the answer is settled near the start it explores a small part of
  the game the explicit method builds in full, and a budget it cannot
  decide within gives unknown with a typed reason (counted work: the same
  on every machine).
"""

from __future__ import annotations

import math
import zlib

import numpy as np
import pytest

from abstraction.exploration import explore_game
from abstraction.local_solving import solve_on_the_fly
from abstraction.phases import build_phases
from cases import build_case, build_case_spec, build_world
from cases.methods import Budget, Status, WorkRefused, get_method
from cases.methods.explicit import explicit_rule_of, phase_cap
from otg_games.loop import run_on_the_go
from otg_games.verdicts.game_planner import GamePlanner
from otg_games.verdicts.verdict import solve_case
from tests.cases.reference_game import reference_value
from tests.cases.tiny_cases import random_tiny_case
from tests.otg_games.test_adversary import CheckedAdversary
from tests.reference_scale import scaled

KINDS = ["static", "1", "2a", "2b", "3", "4"]


@pytest.mark.parametrize("schedule", ["constant", "paper"])
@pytest.mark.parametrize("kind", KINDS)
def test_the_verdict_and_bounds_are_the_exhaustive_solvers(kind, schedule):
    rng = np.random.default_rng(zlib.crc32(f"on-the-fly {kind} {schedule}".encode()))
    checked = played = 0
    while checked < scaled(4):
        drawn = random_tiny_case(rng, kind, schedule, max_x=5, max_y=3)
        if drawn is None:
            continue
        world, spec = drawn
        try:
            ref = reference_value(world, spec, max_states=60_000)
        except RuntimeError:  # the reference's own size limit: draw another
            continue
        verdict = solve_case(world, spec, method="on-the-fly")
        where = (kind, schedule, spec.period, world.grid.shape, world.start.tolist(), world.goal.tolist())
        assert verdict.winnable is not None, (where, verdict.reason)
        assert verdict.winnable == (ref != math.inf), (where, ref, verdict.summary())
        if verdict.winnable:
            assert verdict.steps_lower <= ref <= verdict.steps_upper, (where, ref, verdict.summary())
            if verdict.steps_exact:
                assert verdict.worst_case_steps == ref, (where, ref)
            trace = run_on_the_go(world, spec, GamePlanner(verdict=verdict), seed=checked,
                                  environment=CheckedAdversary(4), max_steps=verdict.steps_upper + 5)
            assert trace.outcome.value == "reached" and trace.steps <= verdict.steps_upper, (where, trace.message)
            played += 1
        checked += 1


def _corridor_case3():
    # a 5 x 3 open world, the goal one cell from the start; case 3 may drop one cell anywhere off the path, 3 times
    # (the explicit game: 73,578 vertices)
    world = build_world(bounds=[[0, 2.0], [0, 1.2]], h=0.2, start=[0.2, 0.2], goal=[0.6, 0.2])
    return world, build_case_spec(world, "3", count=1, max_total=3, period=2)


def test_a_win_settled_near_the_start_explores_a_small_part_of_the_game():
    world, spec = _corridor_case3()
    model = build_case(world, spec)
    rule = explicit_rule_of(model)
    phases = build_phases(spec.period, spec.schedule, phase_cap(model, rule))
    full = explore_game(rule, world.grid, world.static_blocked, world.start_cell, world.goal_cell, phases,
                        max_states=10_000_000)
    sol = solve_on_the_fly(rule, world.grid, world.static_blocked, world.start_cell, world.goal_cell, phases,
                           max_states=10_000_000)
    assert sol.winnable and sol.exact and sol.steps_upper == 1
    assert sol.explored * 1000 < full.n_vertices, (sol.explored, full.n_vertices)


def test_a_budget_it_cannot_decide_within_is_unknown_with_a_typed_reason():
    far = build_world(bounds=[[0, 2.4], [0, 1.6]], h=0.2, start=[0.2, 0.2], goal=[2.2, 1.4])
    spec = build_case_spec(far, "3", count=1, max_total=4, period=2)
    result = get_method("on-the-fly").solve(build_case(far, spec), Budget(max_work=40))
    assert result.status is Status.UNKNOWN and isinstance(result.refusal, WorkRefused)
    assert "budget" in result.reason
    again = get_method("on-the-fly").solve(build_case(far, spec), Budget(max_work=40))
    assert again.status is Status.UNKNOWN and again.work == result.work  # counted work: the same every time


@pytest.mark.parametrize("name", ["on-the-fly", "frozen-movers", "chasing-movers", "fenced-movers"])
def test_a_time_limit_asked_for_is_honoured_and_named(name):
    from cases.methods import TimeRefused
    from otg_games.verdicts.variants import variant

    world, spec = variant("3d-b case 4, a third mover", "constant")
    result = get_method(name).solve(build_case(world, spec), Budget(time_limit=1e-6))
    assert result.status is Status.UNKNOWN and isinstance(result.refusal, TimeRefused), result.reason


def test_the_explicit_game_honours_a_time_limit_asked_for_and_names_it():
    from cases.methods import TimeRefused

    small = build_world(bounds=[[0, 1.2], [0, 0.8]], h=0.2, start=[0.2, 0.2], goal=[1.0, 0.6])
    spec = build_case_spec(small, "3", count=1, max_total=2, period=2)
    result = get_method("explicit").solve(build_case(small, spec), Budget(time_limit=1e-9))
    assert result.status is Status.UNKNOWN and isinstance(result.refusal, TimeRefused), result.reason
    assert get_method("explicit").solve(build_case(small, spec), Budget()).definite  # without it, it decides

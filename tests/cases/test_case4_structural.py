"""Case 4's structural methods (outrun, wait-frozen) against the explicit mover game and the simulator."""

from __future__ import annotations

import numpy as np
import pytest

from cases import build_case, build_case_spec, get_world, paper_case
from cases.methods import Budget, get_method
from otg_games.verdicts.game_planner import GamePlanner
from otg_games.loop import run_on_the_go
from otg_games.trace import Outcome
from otg_games.verdicts.verdict import solve_case, verdict_of
from tests.cases.random_worlds import CELL, random_world
from tests.reference_scale import scaled

STEPS = ([0.4, 0.4], [0.4, 0.2], [0.2, 0.2], [0.0, 0.4], [0.8, 0.4])


def random_mover_case(rng, world, schedule):
    """One or two one-cell movers in random regions, a random step and period; None if no cell fits."""
    nx, ny = world.grid.shape
    free = [c for c in np.flatnonzero(~world.static_blocked).tolist() if c not in (world.start_cell, world.goal_cell)]
    if not free:
        return None
    movers = []
    for cell in rng.choice(free, size=min(len(free), int(rng.integers(1, 3))), replace=False).tolist():
        i, j = world.grid.unravel(cell).tolist()
        x0, y0 = int(rng.integers(0, i + 1)), int(rng.integers(0, j + 1))
        x1, y1 = int(rng.integers(i + 1, nx + 1)), int(rng.integers(j + 1, ny + 1))
        movers.append({"box": [[i * CELL, (i + 1) * CELL], [j * CELL, (j + 1) * CELL]],
                       "region": [[x0 * CELL, x1 * CELL], [y0 * CELL, y1 * CELL]],
                       "step": STEPS[int(rng.integers(0, len(STEPS)))]})
    return build_case_spec(world, "4", movers=movers, period=int(rng.integers(1, 5)), schedule=schedule)


def _cases(seed, schedule, n=40):
    rng = np.random.default_rng(90_000 + seed)
    for _ in range(n):
        world = random_world(rng, max_x=5, max_y=4)
        if world is None:
            continue
        spec = random_mover_case(rng, world, schedule)
        if spec is not None:
            yield world, spec


def _play(world, spec, solution, runs=3):
    """The method's strategy in the simulator (random movers): it arrives within its bound, never falling back."""
    for run in range(runs):
        planner = GamePlanner(verdict=verdict_of(solution, world, spec))
        trace = run_on_the_go(world, spec, planner, seed=run)
        assert trace.outcome is Outcome.REACHED and trace.steps <= solution.steps_upper, (trace.outcome, trace.steps)
        assert planner.fallbacks == 0


def _solve(name, model):
    """One registered method on the model (None when it finds no win)."""
    result = get_method(name).solve(model, Budget())
    return result if result.winnable else None


@pytest.mark.parametrize("seed", range(scaled(8)))
def test_outrun_and_wait_frozen_are_sound_against_the_explicit_game(seed):
    """Constant period: where a method says winnable within S moves, the explicit game (the simulator's rule,
    solved exactly) is winnable within at most S; and the strategy arrives within S in the simulator."""
    found = 0
    for world, spec in _cases(seed, "constant"):
        model = build_case(world, spec)
        for name in ("outrun", "wait-frozen"):
            solution = _solve(name, model)
            if solution is not None:
                found += 1
                exact = solve_case(world, spec, method="explicit")
                assert exact.winnable, (solution.method, solution.reason)
                assert exact.steps_exact and exact.worst_case_steps <= solution.steps_upper
                if solution.steps_exact:
                    assert exact.worst_case_steps == solution.steps_upper
                _play(world, spec, solution)
    assert found >= 3  # the draw is not vacuous


@pytest.mark.parametrize("seed", range(scaled(3)))  # 75 draws; OTG_REFERENCE_SCALE multiplies them
def test_the_paper_schedule_strategies_arrive_within_their_bounds(seed):
    found = 0
    for world, spec in _cases(seed, "paper", n=25):
        model = build_case(world, spec)
        for name in ("outrun", "wait-frozen"):
            solution = _solve(name, model)
            if solution is not None:
                found += 1
                exact = solve_case(world, spec, method="explicit")
                assert exact.winnable and exact.worst_case_steps <= solution.steps_upper
                _play(world, spec, solution, runs=2)
    assert found >= 2


def test_the_paper_experiments_under_the_paper_schedule_are_winnable():
    """paper-3d-a: a route of 35 moves (the static shortest path: exact); paper-3d-b: at most 26;
    paper-2d: wait until change 5 (step 34), then at most 51 moves among the still movers."""
    expected = {"paper-3d-a": ("outrun", 35, True), "paper-3d-b": ("outrun", 26, False),
                "paper-2d": ("wait-frozen", 85, False)}
    for name, (method, steps, exact) in expected.items():
        world = get_world(name)
        verdict = solve_case(world, paper_case("4", world, schedule="paper"))
        assert (verdict.winnable, verdict.method, verdict.worst_case_steps, verdict.steps_exact) == \
            (True, method, steps, exact)


def test_a_mover_that_stays_keeps_its_box_exactly_in_the_replay():
    """Found by the wider draws: a box drawn at 0.2 * 6 = 1.2000000000000002 on a static obstacle's edge.

    The explicit game's realisation of its position is 1.2; the replay read that as a move onto the static
    obstacle the initial box overlaps and called the counterexample spurious (unknown, where the goal is walled
    off).  A stay now keeps the previous box.
    """
    from cases import build_case_spec, build_world
    from otg_games.verdicts.verdict import solve_case

    x = 0.2 * 6
    world = build_world([[0, 2.0], [0, 0.4]], 0.2, [1.8, 0.2], [1.0, 0.2],
                        [[[0.4, 0.8], [0.0, 0.4]], [[x, 1.6], [0.0, 0.4]]])
    movers = [{"box": [[x, 1.6], [0.0, 0.2]], "region": [[0.2, 2.0], [0.0, 0.2]], "step": [0.4, 0.4]},
              {"box": [[0.4, 0.6], [0.0, 0.2]], "region": [[0.2, 0.6], [0.0, 0.2]], "step": [0.2, 0.0]},
              {"box": [[0.4, 0.8], [0.0, 0.4]], "region": [[0.0, 2.0], [0.0, 0.4]], "step": [0.4, 0.4]}]
    spec = build_case_spec(world, "4", period=2, schedule="paper", movers=movers)
    verdict = solve_case(world, spec)
    assert verdict.winnable is False, verdict.reason

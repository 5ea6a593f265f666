"""Routes chosen at decision cells (case 4's gap-routes) against the explicit product game on the same face."""

from __future__ import annotations

import numpy as np
import pytest

from abstraction import MemoryCeilingExceeded, solve_product_game
from cases.kinds.case4 import gap_face
from cases import build_case, build_case_spec, build_world, get_world, paper_case
from otg_games import run_on_the_go
from otg_games.verdicts.game_planner import GamePlanner
from otg_games.verdicts.verdict import solve_case, verdict_of
from tests.reference_scale import scaled

CELL = 0.4



def _method(name, model, max_bytes=None):
    """A registered method's win on the model, or None (it found none, or its tables would not fit)."""
    from cases.methods import Budget, get_method

    budget = Budget() if max_bytes is None else Budget(max_bytes=int(max_bytes))
    result = get_method(name).solve(model, budget)
    return result if result.winnable else None

def walled_world(rng, walls: int, widest: int = 10, period: int = 1):
    """A room 13 cells wide with ``walls`` thin walls across it, each with an opening of 3 to ``widest`` cells
    that a one-cell mover roams at half the robot's speed."""
    nx, ny = 13, int(rng.integers(9, 13) if widest <= 10 else rng.integers(12, 15))
    obstacles, movers = [], []
    for k in range(walls):
        x = (4 + 5 * k) * CELL if walls == 2 else 6 * CELL
        lo = int(rng.integers(0, max(1, ny - widest)))
        hi = int(rng.integers(lo + 3, min(ny, lo + widest) + 1))
        if lo > 0:
            obstacles.append([[x, x + CELL], [0, lo * CELL]])
        if hi < ny:
            obstacles.append([[x, x + CELL], [hi * CELL, ny * CELL]])
        y0 = float(rng.integers(lo, hi)) * CELL
        movers.append({"box": [[x, x + CELL], [y0, y0 + CELL]], "region": [[x, x + CELL], [lo * CELL, hi * CELL]],
                       "step": [0.2, 0.2]})
    world = build_world([[0, nx * CELL], [0, ny * CELL]], 0.2, [0.2, 0.2], [nx * CELL - 0.2, ny * CELL - 0.2],
                        obstacles, name="walled")
    return world, build_case_spec(world, "4", movers=movers, period=period)


@pytest.mark.parametrize("walls", [1, 2])
def test_gap_routes_win_only_where_the_product_game_wins(walls):
    """Wherever gap-routes says winnable, the explicit game on its face does too, in no more moves than its
    bound (T = 1 and 2: the bound counts the waits for a period's start at each decision cell); and the
    strategy, played in the loop against the simulator's movers, arrives within it."""
    won = lost = 0
    for seed in range(scaled(24 if walls == 1 else 12)):
        rng = np.random.default_rng(60_000 + 100 * walls + seed)
        world, spec = walled_world(rng, walls, widest=10 if walls == 1 else 14, period=1 + seed % 2)
        model = build_case(world, spec)
        found = _method("gap-routes", model)
        if found is None:
            lost += 1
            continue
        won += 1
        face = gap_face(model)
        exact = solve_product_game(face, world.grid, world.static_blocked, world.start_cell, world.goal_cell,
                                   spec.period, method="explicit")
        assert exact.winnable and exact.start_moves <= found.steps_upper, (seed, exact.start_moves, found.steps_upper)
        # the explicit game fits these rooms (solve_case would play it): play gap-routes' own strategy instead
        verdict = verdict_of(found, world, spec)
        for run in range(3):
            trace = run_on_the_go(world, spec, GamePlanner(verdict=verdict), seed=run)
            assert trace.outcome.value == "reached" and trace.planner_stats.fallbacks == 0, (seed, run, trace.outcome)
            assert trace.steps <= found.steps_upper
    assert won >= 2 and lost >= 1, (won, lost)


def test_paper_3d_a_case_4_is_winnable_by_gap_routes():
    """The two movers roam gaps 3.6 m wide at half the robot's speed: seen from in front of each gap, one of
    16 (then 17) routes outruns every position; the strategy plays without a fallback."""
    w = get_world("paper-3d-a")
    verdict = solve_case(w, paper_case("4", w))
    assert (verdict.winnable, verdict.method, verdict.steps_exact) == (True, "gap-routes", False)
    assert 35 <= verdict.worst_case_steps <= 47
    trace = run_on_the_go(w, paper_case("4", w), GamePlanner(verdict=verdict), seed=0)
    assert trace.outcome.value == "reached" and trace.planner_stats.fallbacks == 0
    assert trace.steps <= verdict.worst_case_steps


def test_gap_routes_do_not_apply_over_the_memory_ceiling():
    """Refused before the face is built (paper-3d-a: its footprints alone need more than 10 MiB), and before
    the arrival times are computed (a room that gap-routes wins, one byte under its estimate)."""
    from abstraction.grid_games.gap_routes import gap_routes, gap_routes_bytes

    w = get_world("paper-3d-a")
    model = build_case(w, paper_case("4", w))
    assert _method("gap-routes", model, max_bytes=10 * 2**20) is None
    world, spec = walled_world(np.random.default_rng(60_100), 1)  # seed 0 of the soundness test: won there
    model = build_case(world, spec)
    env = gap_face(model)
    need = gap_routes_bytes(env)
    args = (world.grid, world.static_blocked, world.start_cell, world.goal_cell, env)
    assert gap_routes(*args, max_bytes=need) is not None
    with pytest.raises(MemoryCeilingExceeded):
        gap_routes(*args, max_bytes=need - 1)

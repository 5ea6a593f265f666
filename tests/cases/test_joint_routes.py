"""Routes through two movers met together (case 4's joint-routes): every play of the face, the explicit game."""

from __future__ import annotations

import copy
import json
import subprocess
import sys
import numpy as np
import pytest

from abstraction import MemoryCeilingExceeded, solve_product_game
from abstraction.grid_games.joint_routes import JointObservedRoutes, joint_routes, joint_routes_bytes
from abstraction.moves import flat_offsets, legal_moves
from abstraction.strategy import StrategyView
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

def window_world(rng, period: int = 1):
    """A room with a wall one or two cells thick, whose window a one-cell mover roams; the window opens
    straight into the region (two or three cells deep, over part of the window's height or all of it) that
    a second one-cell mover roams behind it.  Both at half the robot's speed."""
    thick, depth, ny = int(rng.integers(1, 3)), int(rng.integers(2, 4)), int(rng.integers(9, 13))
    lo = int(rng.integers(1, 3))
    hi = int(rng.integers(lo + 5, min(ny, lo + 9) + 1))
    if rng.random() < 0.5:  # over part of the window
        b_lo = int(rng.integers(max(0, lo - 2), hi - 2))
        b_hi = min(ny, b_lo + int(rng.integers(3, 6)))
    else:
        b_lo, b_hi = max(0, lo - int(rng.integers(0, 3))), min(ny, hi + int(rng.integers(0, 3)))
    wall, back = 3 * CELL, (3 + thick) * CELL
    nx = 3 + thick + depth + 3
    obstacles = [[[wall, back], [0, lo * CELL]]]
    if hi < ny:
        obstacles.append([[wall, back], [hi * CELL, ny * CELL]])
    y0, y1 = float(rng.integers(lo, hi)) * CELL, float(rng.integers(b_lo, b_hi)) * CELL
    movers = [
        {"box": [[wall, wall + CELL], [y0, y0 + CELL]], "region": [[wall, back], [lo * CELL, hi * CELL]],
         "step": [0.2, 0.2]},
        {"box": [[back, back + CELL], [y1, y1 + CELL]],
         "region": [[back, back + depth * CELL], [b_lo * CELL, b_hi * CELL]], "step": [0.2, 0.2]},
    ]
    world = build_world([[0, nx * CELL], [0, ny * CELL]], 0.2, [0.2, 0.2], [nx * CELL - 0.2, ny * CELL - 0.2],
                        obstacles, name="window")
    return world, build_case_spec(world, "4", movers=movers, period=period)


class _Remembered:
    """The legs of a :class:`abstraction.grid_games.joint_routes.JointRoutes`, each computed once (the plays share them)."""

    def __init__(self, routes):
        self.routes, self.prefix, self.first, self.second = routes, routes.prefix, routes.first, routes.second
        self._legs = {}

    def first_leg_route(self, v0, v1):
        key = ("first", v0, v1)
        if key not in self._legs:
            self._legs[key] = self.routes.first_leg_route(v0, v1)
        return self._legs[key]

    def second_leg_route(self, e, v1):
        key = ("second", e, v1)
        if key not in self._legs:
            self._legs[key] = self.routes.second_leg_route(e, v1)
        return self._legs[key]


def every_play_arrives(world, env, strategy, period: int, bound: int) -> int:
    """The most moves to the goal over every play of the face against ``strategy`` (an AssertionError when a
    play leaves the strategy, makes an illegal move or outlasts ``bound``).

    Every period the strategy plans from the movers' values; the robot follows the plan for T moves, each
    legal on the grid with the movers' cells then; then each mover takes every successor that keeps off
    the robot's cell.  The plays are merged by (cell, the strategy's memory, values).
    """
    grid, goal = world.grid, world.goal_cell
    comps = env.components
    offsets = flat_offsets(grid)
    strategy = JointObservedRoutes(_Remembered(strategy.routes), env)
    legal_of: dict = {}
    occ = [c.occupancy for c in comps]
    frontier = {(world.start_cell, (), tuple(env.initial)): strategy.new_run()}
    longest, t = 0, 0
    while frontier:
        assert t <= bound, f"a play is still on its way after {t} moves (bound {bound})"
        nxt = {}
        for (cell, _, values), run in frontier.items():
            run = copy.copy(run)  # each play keeps its own run (route, place on it, leg)
            path = run.plan(StrategyView(grid, None, cell, goal, 0, np.array(values)))
            assert path is not None and int(path[0]) == cell, (cell, values)
            if values not in legal_of:
                legal_of[values] = legal_moves(grid, world.static_blocked | occ[0][values[0]] | occ[1][values[1]])
            legal = legal_of[values]
            here, moved = cell, 0
            for step in [int(c) for c in path[1:period + 1]]:
                move = np.flatnonzero(offsets == step - here)
                assert any(legal[here, m] for m in move), f"illegal move {here} -> {step} against {values}"
                here, moved = step, moved + 1
                if here == goal:
                    break
            if here == goal:
                longest = max(longest, t + moved)
                continue
            key_memory = (run.route, run.at, run.leg)
            for a in comps[0].successors(values[0]):
                if occ[0][a, here]:
                    continue
                for b in comps[1].successors(values[1]):
                    if not occ[1][b, here]:
                        nxt[(here, key_memory, (int(a), int(b)))] = run
        frontier, t = nxt, t + period
    return longest


@pytest.mark.parametrize("period", [1, 2])
def test_joint_routes_win_every_play_of_the_face(period):
    """Wherever joint-routes says winnable, every play of its face against its strategy reaches the goal
    within its bound (T = 1 and 2), and the explicit product game agrees in no more moves; the loop plays it
    against the simulator's movers without a fallback."""
    won = lost = 0
    for seed in range(scaled(12)):
        world, spec = window_world(np.random.default_rng(61_000 + 100 * period + seed), period)
        model = build_case(world, spec)
        assert _method("gap-routes", model) is None  # the window opens into the second mover's region
        found = _method("joint-routes", model)
        if found is None:
            lost += 1
            continue
        won += 1
        face = gap_face(model)
        longest = every_play_arrives(world, face, found.strategy, period, found.steps_upper)
        exact = solve_product_game(face, world.grid, world.static_blocked, world.start_cell, world.goal_cell,
                                   period, method="explicit")
        assert exact.winnable and exact.start_moves <= longest <= found.steps_upper, (seed, exact.start_moves, found.steps_upper)
        verdict = verdict_of(found, world, spec)
        for run in range(2):
            trace = run_on_the_go(world, spec, GamePlanner(verdict=verdict), seed=run)
            assert trace.outcome.value == "reached" and trace.planner_stats.fallbacks == 0, (seed, run, trace.outcome)
            assert trace.steps <= found.steps_upper
    assert won >= 2 and lost >= 1, (won, lost)


def test_paper_3d_b_case_4_plays_joint_routes_within_its_bound():
    """The window's mover and the one behind it cannot be met one at a time (the window opens into the second
    mover's region: gap-routes does not apply); seen together from in front of the window, they are
    outrun.  The loop plays the strategy against the simulator's movers without a fallback."""
    w = get_world("paper-3d-b")
    verdict = solve_case(w, paper_case("4", w))
    assert (verdict.winnable, verdict.method, verdict.steps_exact) == (True, "joint-routes", False)
    assert 20 <= verdict.worst_case_steps <= 24  # the static shortest path is 20
    for seed in range(2):
        trace = run_on_the_go(w, paper_case("4", w), GamePlanner(verdict=verdict), seed=seed)
        assert trace.outcome.value == "reached" and trace.planner_stats.fallbacks == 0
        assert trace.steps <= verdict.worst_case_steps


def test_joint_routes_do_not_apply_over_the_memory_ceiling():
    """None at one byte under its estimate, before the tails' tables (and, far under, before anything)."""
    world, spec = window_world(np.random.default_rng(61_104), 1)  # seed 4 of the T = 1 soundness test: won
    model = build_case(world, spec)
    env = gap_face(model)
    args = (world.grid, world.static_blocked, world.start_cell, world.goal_cell, env)
    found = joint_routes(*args)
    assert found is not None
    need = joint_routes_bytes(env, found.tables.tails.shape[0])
    assert joint_routes(*args, max_bytes=need) is not None
    with pytest.raises(MemoryCeilingExceeded):
        joint_routes(*args, max_bytes=need - 1)
    with pytest.raises(MemoryCeilingExceeded):
        joint_routes(*args, max_bytes=joint_routes_bytes(env) - 1)


MEASURE = r"""
import json
from abstraction.grid_games.joint_routes import joint_routes, joint_routes_bytes
from cases import build_case, get_world, paper_case
from cases.kinds.case4 import gap_face
from otg_games.verdicts.verdict import peak_mib  # VmHWM: getrusage's maximum is inherited from the parent process

def resident():
    with open("/proc/self/status") as status:
        return next(int(line.split()[1]) * 1024 for line in status if line.startswith("VmRSS"))

w = get_world("paper-3d-b")
model = build_case(w, paper_case("4", w))
env = gap_face(model)       # the interpreter, numpy and the face: the baseline
with open("/proc/self/clear_refs", "w") as refs:
    refs.write("5")                     # the peak restarts from what is resident now (the face's build is over)
base = resident()
found = joint_routes(w.grid, w.static_blocked, w.start_cell, w.goal_cell, env)
print(json.dumps({"used": peak_mib() * 2**20 - base, "bound": found.bound,
                  "estimate": joint_routes_bytes(env, found.tables.tails.shape[0], found.deadline)}))
"""


def test_the_estimate_bounds_the_measured_peak_on_paper_3d_b():
    """Measured in a fresh process (217 MiB of a 672 MiB estimate when written)."""
    out = subprocess.run([sys.executable, "-c", MEASURE], capture_output=True, text=True, check=True)
    result = json.loads(out.stdout)
    assert result["used"] <= result["estimate"] <= 4 * result["used"], result
    assert result["bound"] <= 24

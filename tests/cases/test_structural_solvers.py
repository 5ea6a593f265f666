"""Every structural solver agrees with the explicit product game and its attractor.

On random small worlds (tests/cases/random_worlds.py): the same
``winnable`` and the same ``worst_case_steps`` (the minimax number of agent
moves) from every start cell, under both schedules where the kind solves
them; and a not-winnable verdict's counterexample replays as real.
"""

from __future__ import annotations

import numpy as np
import pytest

from cases import build_case, build_case_spec
from otg_games import Outcome, run_on_the_go
from otg_games.verdicts.counterexample import find_counterexample
from otg_games.verdicts.game_planner import GamePlanner
from otg_games.verdicts.verdict import solve_case
from tests.cases.random_worlds import random_spec, random_world, with_start
from tests.reference_scale import scaled

WORLDS_PER_SEED = 10


def _compare(world, spec_of, all_starts: bool):
    free = np.flatnonzero(~world.static_blocked)
    starts = [c for c in free if c != world.goal_cell] if all_starts else [world.start_cell]
    for cell in starts:
        w = with_start(world, int(cell))
        spec = spec_of(w)
        explicit = solve_case(w, spec, method="explicit")
        structural = solve_case(w, spec)
        assert structural.method != "explicit"
        # the game's own answer (before its counterexample is replayed: a face placement may be smaller
        # than the real rule's, which dominance makes harmless but the replay refuses)
        game_answer = (explicit.winnable, explicit.worst_case_steps)
        assert (structural.winnable, structural.worst_case_steps) == game_answer, (
            w.grid.flat_centre(int(cell)).tolist(), spec.period, spec.count)
        if explicit.winnable is False:
            cx = find_counterexample(w, spec)
            assert cx is not None and not cx.spurious, cx.reason
        elif structural.winnable and cell == world.start_cell:
            planner = GamePlanner(verdict=structural)
            for seed in range(3):  # the structural strategy keeps its bound against the simulator
                trace = run_on_the_go(w, spec, planner, seed=seed)
                assert trace.outcome is Outcome.REACHED and trace.steps <= structural.worst_case_steps
            assert planner.fallbacks == 0


@pytest.mark.parametrize("seed", range(50))
def test_case_1_matches_the_explicit_game(seed):
    rng = np.random.default_rng(seed)
    for k in range(WORLDS_PER_SEED):
        world = random_world(rng)
        if world is None:
            continue
        spec0 = random_spec(rng, world, "1")
        region, count, period = spec0.region.tolist(), spec0.count, spec0.period
        schedule = ("constant", "paper")[k % 2]
        _compare(world, lambda w: build_case_spec(w, "1", region=region, count=count, period=period,
                                                  schedule=schedule), all_starts=k < 2)


@pytest.mark.parametrize("seed", range(50))
def test_case_2a_period_one_matches_the_explicit_game(seed):
    rng = np.random.default_rng(10_000 + seed)
    for k in range(WORLDS_PER_SEED):
        world = random_world(rng)
        if world is None:
            continue
        spec0 = random_spec(rng, world, "2a", period=1)
        region, count = spec0.region.tolist(), spec0.count
        _compare(world, lambda w: build_case_spec(w, "2a", region=region, count=count, period=1),
                 all_starts=k < 2)


def test_case_2a_period_one_handles_3d():
    """A 3 x 3 x 2 box, the middle layer cuttable: one obstacle above the robot each move keeps it below."""
    from cases import build_world

    world = build_world([[0, 1.2], [0, 1.2], [0, 1.2]], 0.2, [0.2, 0.2, 0.2], [1.0, 1.0, 1.0], name="cube")
    for count in (1, 2):
        spec = build_case_spec(world, "2a", region=[[0, 1.2], [0, 1.2], [0.4, 0.8]], count=count, period=1)
        explicit = solve_case(world, spec, method="explicit")
        structural = solve_case(world, spec)
        assert structural.method == "period-one"
        assert (structural.winnable, structural.worst_case_steps) == (explicit.winnable,
                                                                       explicit.worst_case_steps)


@pytest.mark.parametrize("kind", ["2b", "3"])
@pytest.mark.parametrize("seed", range(scaled(25)))
def test_a_timed_cut_is_a_real_win_of_the_environment(kind, seed):
    """Where the timed cut applies the explicit game agrees (constant schedule) and the script replays as real."""
    rng = np.random.default_rng(20_000 + seed)
    found = 0
    for k in range(20):
        world = random_world(rng, max_x=7, max_y=4)
        if world is None:
            continue
        spec0 = random_spec(rng, world, kind if kind == "2b" else "2b")
        schedule = ("constant", "paper")[k % 2]
        params = dict(count=spec0.count, period=spec0.period, max_total=int(rng.integers(1, 4)), schedule=schedule)
        if kind == "2b":
            params["region"] = spec0.region.tolist()
        spec = build_case_spec(world, kind, **params)
        verdict = solve_case(world, spec)
        if schedule == "constant":
            explicit = solve_case(world, spec, method="explicit")
            if verdict.method == "timed-cut":
                assert explicit.winnable is False
            else:
                assert (verdict.winnable, verdict.worst_case_steps) == (explicit.winnable, explicit.worst_case_steps)
        if verdict.method == "timed-cut" and verdict.winnable is False:
            found += 1
            cx = find_counterexample(world, spec)
            assert cx is not None and not cx.spurious, cx.reason
            assert world.goal_cell not in cx.trace.cells


def unrolled_value(world, spec, horizon):
    """Naive reference: the schedule unrolled move by move up to ``horizon`` (no freezing), Python loops.

    value[t][(cell, placement)] = least agent moves to the goal the robot can guarantee from time t.
    """
    from itertools import combinations

    from abstraction import neighbour_table
    from cases import change_times

    model = build_case(world, spec)
    cells = model.rules.placement_cells(model).tolist()
    placements = [frozenset(c) for k in range(spec.count + 1) for c in combinations(cells, k)]
    times = set(change_times(spec.period, spec.schedule, horizon))
    static = world.static_blocked
    free = [int(c) for c in np.flatnonzero(~static)]
    inf = float("inf")

    def moves(cell, placement):
        blocked = static.copy()
        blocked[list(placement)] = True
        row = neighbour_table(world.grid, blocked)[cell]
        return [int(v) for v in row if v >= 0]  # stay included

    later = {(c, p): (0 if c == world.goal_cell else inf) for c in free for p in placements if c not in p}
    for t in range(horizon - 1, -1, -1):
        now = {}
        for (c, p) in later:
            if c == world.goal_cell:
                now[(c, p)] = 0
                continue
            best = inf
            for d in moves(c, p):
                if (t + 1) in times:
                    worst = max(later[(d, q)] for q in placements if d not in q)
                else:
                    worst = later[(d, p)]
                best = min(best, 1 + worst)
            now[(c, p)] = best
        later = now
    return later[(world.start_cell, frozenset())]


@pytest.mark.parametrize("seed", range(scaled(40)))
def test_case_2a_rounds_match_the_unrolled_schedule(seed):
    rng = np.random.default_rng(30_000 + seed)
    world = None
    while world is None:
        world = random_world(rng, max_x=4, max_y=3)
    spec0 = random_spec(rng, world, "2a")
    spec = build_case_spec(world, "2a", region=spec0.region.tolist(), count=spec0.count, period=spec0.period,
                           schedule="paper")
    n_free = int((~world.static_blocked).sum())
    lengths = build_case(world, spec).rules.round_lengths(build_case(world, spec))
    horizon = sum(lengths) + n_free + 2  # past the freeze: a cut-off robot would need more than this
    ref = unrolled_value(world, spec, horizon)
    verdict = solve_case(world, spec, method="rounds")
    auto = solve_case(world, spec)  # every-move first: the same verdict, exact where its bound meets the path
    assert auto.winnable == verdict.winnable and (not auto.steps_exact or auto.worst_case_steps == ref)
    if ref == float("inf") or ref > sum(lengths[:-1]) + n_free:
        assert verdict.winnable is False
        cx = find_counterexample(world, spec)
        assert cx is not None and not cx.spurious, cx.reason
    else:
        assert verdict.winnable and verdict.worst_case_steps == ref
        planner = GamePlanner.for_case(world, spec)
        for run in range(5):
            trace = run_on_the_go(world, spec, planner, seed=run)
            assert trace.outcome is Outcome.REACHED and trace.steps <= ref


@pytest.mark.parametrize("kind", ["2b", "3"])
@pytest.mark.parametrize("seed", range(scaled(10)))
def test_never_cut_is_a_real_win_within_its_bound(kind, seed):
    """Where no max_total cells can ever cut the start off: brute force over every placement confirms the
    bound, and the strategy (wait for the cap, then walk) reaches the goal within it in the simulator."""
    from cases import get_case_kind

    rng = np.random.default_rng(40_000 + seed)
    found = 0
    for k in range(30):
        world = random_world(rng, max_x=6, max_y=4)
        if world is None:
            continue
        spec0 = random_spec(rng, world, "2b")
        schedule = ("constant", "paper")[k % 2]
        params = dict(count=spec0.count, period=spec0.period, max_total=int(rng.integers(1, 3)), schedule=schedule)
        if kind == "2b":
            params["region"] = spec0.region.tolist()
        spec = build_case_spec(world, kind, **params)
        solution = get_case_kind(kind).never_cut(build_case(world, spec))
        if solution is None:
            continue
        found += 1
        assert solution.winnable and not solution.steps_exact
        # brute force: every placement of at most max_total placeable cells leaves a path within the bound
        from itertools import combinations

        from abstraction import grid_distances
        from cases import change_times

        model = build_case(world, spec)
        cells = get_case_kind(kind).placement_cells(model).tolist()
        changes = solution.strategy.changes  # the robot waits for this change (the cap's, or an early one)
        times = [0] + list(change_times(spec.period, spec.schedule, changes + 1))
        wait = times[changes]
        final = min(spec.max_total, len(cells))
        early = changes * spec.count < final  # before the cap: the walk must end before the next change
        for size in range(0, min(changes * spec.count, final) + 1):
            for placed in combinations(cells, size):
                blocked = world.static_blocked.copy()
                blocked[list(placed)] = True
                d = int(grid_distances(world.grid, blocked, world.start_cell)[world.goal_cell])
                assert 0 <= d <= solution.steps_upper - wait, (placed, d, solution.steps_upper, wait)
                assert not early or d <= times[changes + 1] - wait, (placed, d, times, changes)
        verdict = solve_case(world, spec)
        planner_verdict = verdict if verdict.method == "never-cut" else None
        if planner_verdict is None:  # another method decided first; play the never-cut strategy itself
            from dataclasses import replace

            planner_verdict = replace(verdict, result=solution, winnable=True, method="never-cut",
                                      worst_case_steps=solution.steps_upper)
        planner = GamePlanner(verdict=planner_verdict)
        for run_seed in range(2):
            trace = run_on_the_go(world, spec, planner, seed=run_seed)
            assert trace.outcome is Outcome.REACHED and trace.steps <= solution.steps_upper
        assert planner.fallbacks == 0
    assert found > 0


def test_never_cut_walks_before_the_cap_when_the_worst_walk_fits_a_period():
    """The paper's schedule reaches the cap late (change 4, after step 10); after change 3 (step 4) the next
    period has 6 moves, and the 3 cells placed by then cannot lengthen the 5-move path: at most 4 + 5 moves,
    not 10 + 5; the strategy arrives within that in the simulator."""
    from cases import build_world, get_case_kind

    world = build_world(bounds=[[0, 3.2], [0, 1.6]], h=0.2, start=[0.2, 0.2], goal=[2.2, 0.2])
    spec = build_case_spec(world, "2b", count=1, max_total=5, period=1, schedule="paper",
                           region=[[2.4, 3.2], [0.8, 1.6]])
    solution = get_case_kind("2b").never_cut(build_case(world, spec))
    assert solution.winnable and solution.steps_upper == 9 and solution.strategy.changes == 3, solution.reason
    verdict = solve_case(world, spec)
    assert verdict.winnable and verdict.steps_lower <= 5 <= verdict.steps_upper <= 9
    from dataclasses import replace

    played = replace(verdict, result=solution, winnable=True, method="never-cut", worst_case_steps=9)
    for seed in range(3):
        trace = run_on_the_go(world, spec, GamePlanner(verdict=played), seed=seed)
        assert trace.outcome is Outcome.REACHED and trace.steps <= 9

"""Exact reachability probabilities of the random model against brute force over the simulator's draws."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from abstraction import UnsupportedParameterError, grid_distances, neighbour_table
from cases import build_case, build_case_spec, get_world, paper_case
from otg_games.planners import WavefrontPlanner
from otg_games.probability import case_probability
from tests.cases.random_worlds import random_region, random_world


def case_1_reference(world, spec, first_cell):
    """Case 1, T = 1: the fraction of the simulator's equally likely placements that leave the cell joined to the goal."""
    model = build_case(world, spec)
    cands = [c for c in model.rules.placement_cells(model).tolist() if c != first_cell]
    size = min(spec.count, len(cands))
    ok = total = 0
    for placement in itertools.combinations(cands, size):
        blocked = world.static_blocked.copy()
        blocked[list(placement)] = True
        total += 1
        ok += grid_distances(world.grid, blocked, world.goal_cell)[first_cell] >= 0
    return ok / total


@pytest.mark.parametrize("seed", range(40))
def test_case_1_probabilities_match_the_average_over_placements(seed):
    rng = np.random.default_rng(40_000 + seed)
    world = None
    while world is None:
        world = random_world(rng, max_x=5, max_y=3)
    spec = build_case_spec(world, "1", region=random_region(rng, world), count=int(rng.integers(1, 3)))
    if world.start_cell == world.goal_cell:
        return
    d0 = grid_distances(world.grid, world.static_blocked, world.goal_cell)
    if d0[world.start_cell] <= 1:  # reached before the change
        assert case_probability(world, spec).probability == (1.0 if d0[world.start_cell] >= 0 else 0.0)
        return
    row = neighbour_table(world.grid, world.static_blocked)[world.start_cell]
    moves = [int(c) for c in row if c >= 0]
    best = max(case_1_reference(world, spec, c) for c in moves)
    exact = case_probability(world, spec)
    assert exact.lower <= best + 1e-9 and best <= exact.upper + 1e-9 and exact.upper - exact.lower <= 1e-8
    path = WavefrontPlanner().plan(world.grid, world.static_blocked, world.start_cell, world.goal_cell)
    first = world.start_cell if path is None else int(path[1])
    wave = case_probability(world, spec, planner="wavefront")
    assert abs(wave.probability - case_1_reference(world, spec, first)) <= 1e-8
    assert wave.probability <= exact.probability + 1e-9
    # within a horizon: never more than eventually, and exact
    h = case_probability(world, spec, horizon=2 * world.grid.n_cells)
    assert abs(h.probability - exact.probability) <= 1e-8


def test_the_paper_2d_case_2a_probability_is_bracketed_and_bounded_in_time():
    w = get_world("paper-2d")
    spec = paper_case("2a", w, count=1)
    r = case_probability(w, spec, eps=1e-6)
    assert 0.0 <= r.lower <= r.upper <= 1.0 and r.upper - r.lower <= 1e-6
    assert case_probability(w, spec, horizon=10).probability == 0.0    # 43 moves at least


@pytest.mark.parametrize("kind, words", [("3", "covered path"), ("4", "not a finite Markov model")])
def test_kinds_without_a_finite_markov_model_are_refused(kind, words):
    w = get_world("paper-2d")
    with pytest.raises(UnsupportedParameterError, match=words):
        case_probability(w, paper_case(kind, w, count=1, max_total=1) if kind == "3" else paper_case(kind, w))


def test_the_paper_schedule_is_refused():
    w = get_world("paper-2d")
    with pytest.raises(UnsupportedParameterError, match="constant period"):
        case_probability(w, paper_case("2a", w, count=1, schedule="paper"))


@pytest.mark.parametrize("seed", range(30))
def test_the_wavefront_with_a_longer_period_matches_case_1_exactly(seed):
    """T > 1: the wavefront walks T moves of its static path, then the one change decides (exact reference)."""
    rng = np.random.default_rng(41_000 + seed)
    world = None
    while world is None:
        world = random_world(rng, max_x=5, max_y=3)
    period = int(rng.integers(2, 4))
    spec = build_case_spec(world, "1", region=random_region(rng, world), count=int(rng.integers(1, 3)), period=period)
    if world.start_cell == world.goal_cell:
        return
    path = WavefrontPlanner().plan(world.grid, world.static_blocked, world.start_cell, world.goal_cell)
    wave = case_probability(world, spec, planner="wavefront")
    if path is None:
        assert wave.probability == 0.0
        return
    if len(path) - 1 <= period:  # the goal before the change
        assert wave.probability == 1.0
        return
    assert abs(wave.probability - case_1_reference(world, spec, int(path[period]))) <= 1e-8


@pytest.mark.parametrize("kind", ["2a", "2b"])
def test_the_wavefront_with_a_longer_period_matches_the_simulator(kind):
    """Cases 2a and 2b, T = 2: the chain's probability within a horizon against 600 simulated runs (5 sigma)."""
    from cases import build_world
    from otg_games import run_on_the_go

    world = build_world([[0, 4.0], [0, 1.2]], 0.2, [0.2, 0.6], [3.8, 0.6], name="corridor")
    spec = build_case_spec(world, kind, period=2, region=[[1.6, 2.4], [0.0, 1.2]], count=1, max_total=2)
    horizon = 9  # the shortest path's length: a detour or a wait costs the goal (p = 0.8 and 0.75)
    exact = case_probability(world, spec, planner="wavefront", horizon=horizon).probability
    assert 0.5 < exact < 0.99
    runs = 600
    reached = sum(run_on_the_go(world, spec, "wavefront", seed=s, max_steps=horizon, max_wait=horizon).outcome.value
                  == "reached" for s in range(runs))
    p = min(max(exact, 0.0), 1.0)
    sigma = max(np.sqrt(p * (1 - p) / runs), 1e-3)
    assert abs(reached / runs - exact) <= 5 * sigma, (reached / runs, exact)

"""The structural solvers' building blocks against brute force on tiny grids."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from abstraction import CellArena, Grid, SearchBudgetExceeded, grid_distances, separating_cut


def _arena(rng, nx=5, ny=4, wall=0.15, cut=0.5):
    grid = Grid([[0, nx * 0.4], [0, ny * 0.4]], 0.2)
    static = rng.random(grid.n_cells) < wall
    free = np.flatnonzero(~static)
    if free.shape[0] < 3:
        return None
    src, goal = rng.choice(free, size=2, replace=False)
    cuttable = (rng.random(grid.n_cells) < cut) & ~static
    cuttable[[src, goal]] = False
    return CellArena(grid, static, int(goal), cuttable), int(src)


@pytest.mark.parametrize("seed", range(60))
def test_most_vital_is_the_brute_force_maximum(seed):
    rng = np.random.default_rng(seed)
    made = _arena(rng)
    if made is None:
        return
    arena, src = made
    budget = int(rng.integers(1, 4))
    cells = np.flatnonzero(arena.cuttable).tolist()
    best = -1.0
    for k in range(budget + 1):
        for p in itertools.combinations(cells, k):
            blocked = arena.static_blocked.copy()
            blocked[list(p)] = True
            d = int(grid_distances(arena.grid, blocked, arena.goal)[src])
            best = max(best, float("inf") if d < 0 else float(d))
    value, placement = arena.most_vital(src, budget, exclude=(src,))
    assert value == best
    assert len(placement) <= budget and set(placement) <= set(cells)
    blocked = arena.static_blocked.copy()
    blocked[list(placement)] = True
    d = int(grid_distances(arena.grid, blocked, arena.goal)[src])
    assert (float("inf") if d < 0 else float(d)) == value  # the placement forces the value


@pytest.mark.parametrize("seed", range(60))
def test_separating_cut_is_a_minimum_cut(seed):
    rng = np.random.default_rng(100 + seed)
    made = _arena(rng, cut=0.7)
    if made is None:
        return
    arena, src = made
    if arena.cuttable.sum() > 10:  # the brute force below is exponential
        arena.cuttable[np.flatnonzero(arena.cuttable)[10:]] = False
    cut = separating_cut(arena.grid, arena.static_blocked, src, arena.goal, arena.cuttable)
    cells = np.flatnonzero(arena.cuttable).tolist()

    def separates(p):
        blocked = arena.static_blocked.copy()
        blocked[list(p)] = True
        return grid_distances(arena.grid, blocked, arena.goal)[src] < 0

    smallest = next((k for k in range(len(cells) + 1)
                     if any(separates(p) for p in itertools.combinations(cells, k))), None)
    if smallest is None:
        assert cut is None
    else:
        assert cut is not None and separates(cut.tolist()) and cut.shape[0] == smallest


def test_a_search_past_its_budget_stops():
    grid = Grid([[0, 4.0], [0, 4.0]], 0.2)                     # 10 x 10, everything cuttable
    cuttable = np.ones(grid.n_cells, dtype=bool)
    centre = 55
    cuttable[[centre, grid.n_cells - 1]] = False
    arena = CellArena(grid, np.zeros(grid.n_cells, bool), grid.n_cells - 1, cuttable, budget=20)
    with pytest.raises(SearchBudgetExceeded, match="budget of 20 evaluations"):
        arena.most_vital(centre, 3, exclude=(centre,))   # three cells cannot cut the centre off: a full search

"""weakest_cut against brute force over every small set of eligible cells."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from abstraction import Grid, InputError, grid_distances, weakest_cut


def brute_weakest(grid, static, sources, target, eligible, corner_cutting, limit):
    """The fewest eligible cells (at most ``limit``; else None) whose blocking cuts some source off the target,
    by the moves' own legality under each blocked set (no axis reduction)."""
    cells = [c for c in np.flatnonzero(eligible & ~static).tolist() if c != target]
    for size in range(limit + 1):
        for cut in itertools.combinations(cells, size):
            blocked = static.copy()
            blocked[list(cut)] = True
            free_sources = [s for s in sources.tolist() if s not in cut]
            if not free_sources:
                continue
            reach = grid_distances(grid, blocked, target, corner_cutting=corner_cutting)
            # a source inside the cut is not cut off by it (it is the agent's cell, never blocked): skip those
            if (reach[free_sources] < 0).any():
                return size
    return None


@pytest.mark.parametrize("seed", range(60))
def test_weakest_cut_is_the_fewest_cells_that_cut_a_source_off(seed):
    rng = np.random.default_rng(5_000 + seed)
    three_d = seed % 5 == 0
    shape = (3, 3, 2) if three_d else (int(rng.integers(2, 6)), int(rng.integers(2, 4)))
    grid = Grid([[0, 0.4 * k] for k in shape], 0.2)
    static = rng.random(grid.n_cells) < 0.2
    free = np.flatnonzero(~static)
    if free.shape[0] < 2:
        return
    target = int(rng.choice(free))
    joined = np.flatnonzero(grid_distances(grid, static, target) >= 0)
    sources = rng.choice(joined, size=min(3, joined.shape[0]), replace=False)
    eligible = rng.random(grid.n_cells) < 0.6
    corner_cutting = bool(seed % 2)
    got = weakest_cut(grid, static, sources, target, eligible, corner_cutting=corner_cutting)
    limit = 4
    # a source may be in another source's cut but never in its own: brute force source by source
    want = [brute_weakest(grid, static & True, np.array([s]), target, eligible & (np.arange(grid.n_cells) != s),
                          corner_cutting, limit) for s in sources.tolist()]
    want = [w for w in want if w is not None]
    expected = min(want) if want else None
    if expected is None:
        assert got.size is None or got.size > limit
    else:
        assert got.size == expected
        assert got.source in sources.tolist()
        own = brute_weakest(grid, static, np.array([got.source]), target,
                            eligible & (np.arange(grid.n_cells) != got.source), corner_cutting, limit)
        assert own == expected


def test_stop_at_stops_at_the_first_small_cut():
    grid = Grid([[0, 2.0], [0, 1.2]], 0.2)  # 5 x 3, target in a corner
    every = np.ones(grid.n_cells, bool)
    full = weakest_cut(grid, np.zeros(15, bool), np.arange(14), 14, every)
    early = weakest_cut(grid, np.zeros(15, bool), np.arange(14), 14, every, stop_at=3)
    assert full.size == 2 and not full.stopped
    assert early.stopped and early.size <= 3 and early.flows <= full.flows


def test_sources_joined_through_ineligible_cells_have_no_cut_and_bad_cells_are_refused():
    grid = Grid([[0, 2.0], [0, 0.4]], 0.2)  # a 5 x 1 corridor
    none = np.zeros(5, bool)
    assert weakest_cut(grid, none, np.array([0]), 4, none).size is None
    static = np.zeros(5, bool)
    static[2] = True
    assert weakest_cut(grid, static, np.array([0]), 4, np.ones(5, bool)).size == 0  # cut off already
    with pytest.raises(InputError, match="free cells"):
        weakest_cut(grid, static, np.array([2]), 4, np.ones(5, bool))
    with pytest.raises(InputError, match="bool"):
        weakest_cut(grid, np.zeros(4, bool), np.array([0]), 4, np.ones(5, bool))

"""The tables gap-routes builds on, against direct references: arrival times and the cells of many boxes."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.sparse.csgraph import shortest_path

from abstraction import EnvComponent, Grid
from abstraction.grid_games.gap_routes import arrival_times


@pytest.mark.parametrize("seed", range(20))
def test_arrival_times_are_the_fewest_steps_to_a_covering_value(seed):
    rng = np.random.default_rng(8_000 + seed)
    n_values, n_cells = int(rng.integers(2, 40)), int(rng.integers(2, 90))
    occ = rng.random((n_values, n_cells)) < 0.08
    succ = [sorted(set(rng.choice(n_values, size=int(rng.integers(0, 4))).tolist()) | ({v} if rng.random() < 0.8
                                                                                          else set()))
            for v in range(n_values)]
    indptr = np.concatenate([[0], np.cumsum([len(x) for x in succ])]).astype(np.int64)
    indices = np.array([u for x in succ for u in x], dtype=np.int64)
    comp = EnvComponent("random", occ, np.zeros_like(occ), indptr, indices)
    cells = np.flatnonzero(occ.any(axis=0))
    got = arrival_times(comp, cells)
    hops = shortest_path(sp.csr_matrix((np.ones(indices.shape[0]), indices, indptr), shape=(n_values,) * 2),
                         unweighted=True)
    for j, x in enumerate(cells.tolist()):
        want = hops[:, occ[:, x]].min(axis=1)
        reachable = np.isfinite(want)
        assert (got[reachable, j] == want[reachable]).all()
        assert (got[~reachable, j] > 10**6).all()


@pytest.mark.parametrize("rule", ["overlap", "touch"])
def test_the_cells_of_each_box_are_blocked_by_boxes_one_at_a_time(rule):
    rng = np.random.default_rng(9_000)
    grid = Grid([[0, 4.0], [0, 2.4], [0, 1.6]], 0.2)
    lo = rng.uniform(-0.5, 3.5, size=(50, 3))
    hi = lo + rng.uniform(0, 1.5, size=(50, 3))
    rows = grid.cells_of_each_box(lo, hi, rule)
    for k in range(50):
        assert (rows[k] == grid.blocked_by_boxes([np.stack([lo[k], hi[k]], axis=1)], rule)).all()

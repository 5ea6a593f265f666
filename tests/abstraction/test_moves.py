"""Move sets, corner cutting, adjacency: against a brute-force rule."""

import itertools

import numpy as np
import pytest

from abstraction import Grid, free_adjacency, move_set, neighbour_table


def brute_force_moves(grid, blocked, corner_cutting):
    """Straight from the rule, cell by cell."""
    shape = grid.shape
    out = {}
    for idx in itertools.product(*(range(s) for s in shape)):
        u = int(grid.ravel(idx))
        if blocked[u]:
            out[u] = set()
            continue
        dests = set()
        for off in itertools.product((-1, 0, 1), repeat=grid.ndim):
            if not any(off):
                continue
            dest = tuple(i + o for i, o in zip(idx, off))
            if not all(0 <= d < s for d, s in zip(dest, shape)):
                continue
            if blocked[int(grid.ravel(dest))]:
                continue
            ok = True
            if not corner_cutting:
                nz = [a for a in range(grid.ndim) if off[a]]
                for keep in itertools.product((0, 1), repeat=len(nz)):
                    sub = list(idx)
                    for a, k in zip(nz, keep):
                        sub[a] += off[a] * k
                    if blocked[int(grid.ravel(sub))]:
                        ok = False
            if ok:
                dests.add(int(grid.ravel(dest)))
        out[u] = dests
    return out


@pytest.mark.parametrize("ndim", [2, 3])
@pytest.mark.parametrize("corner_cutting", [False, True])
@pytest.mark.parametrize("seed", range(4))
def test_neighbour_table_matches_brute_force(ndim, corner_cutting, seed):
    rng = np.random.default_rng(seed)
    grid = Grid([[0, 2.0], [0, 1.6], [0, 1.2]][:ndim], 0.2)
    blocked = rng.random(grid.n_cells) < 0.3
    table = neighbour_table(grid, blocked, corner_cutting=corner_cutting)
    expected = brute_force_moves(grid, blocked, corner_cutting)
    for u in range(grid.n_cells):
        got = set(table[u, 1:][table[u, 1:] >= 0].tolist())
        assert got == expected[u], u
        assert table[u, 0] == (-1 if blocked[u] else u)  # stay


def test_move_set_sizes():
    assert move_set(2).n_moves == 9 and move_set(3).n_moves == 27
    assert move_set(2, "axis").n_moves == 5 and move_set(3, "axis").n_moves == 7
    assert np.allclose(sorted(set(move_set(3).costs.round(6))), [0, 1, np.sqrt(2).round(6), np.sqrt(3).round(6)])


def test_adjacency_is_symmetric_and_sparse():
    rng = np.random.default_rng(3)
    grid = Grid([[0, 4], [0, 4]], 0.2)
    blocked = rng.random(grid.n_cells) < 0.25
    adj = free_adjacency(neighbour_table(grid, blocked))
    assert adj.shape == (100, 100)
    assert (adj != adj.T).nnz == 0
    assert adj[np.flatnonzero(blocked)].nnz == 0


@pytest.mark.parametrize("ndim", [2, 3])
@pytest.mark.parametrize("corner_cutting", [False, True])
@pytest.mark.parametrize("connectivity", ["full", "axis"])
@pytest.mark.parametrize("seed", range(6))
def test_bitset_bfs_equals_the_frontier_bfs(ndim, corner_cutting, connectivity, seed):
    from abstraction import flat_offsets, legal_moves
    from abstraction import bfs_distances, bitset_distances, grid_distances

    rng = np.random.default_rng(seed)
    grid = Grid([[0, 0.4 * int(rng.integers(3, 13))] for _ in range(ndim)], 0.2)
    blocked = rng.random(grid.n_cells) < 0.3
    source = int(rng.integers(grid.n_cells))
    blocked[source] = False
    frontier = bfs_distances(legal_moves(grid, blocked, corner_cutting=corner_cutting, connectivity=connectivity),
                             flat_offsets(grid, connectivity), source)
    bitset = bitset_distances(grid, blocked, source, corner_cutting=corner_cutting, connectivity=connectivity)
    assert frontier.tolist() == bitset.tolist()
    for method in ("auto", "bitset", "frontier"):
        got = grid_distances(grid, blocked, source, corner_cutting=corner_cutting, connectivity=connectivity,
                             method=method)
        assert got.tolist() == frontier.tolist()

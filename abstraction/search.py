"""Breadth-first distances over a neighbour table (vectorised by layers)."""

from __future__ import annotations

import numpy as np

__all__ = ["bfs_distances"]

# Below this many cells a layer's frontier is found by scanning the labels
# (2 numpy calls) rather than de-duplicating the new cells (4 calls).
_SCAN_LIMIT = 1 << 16


def bfs_distances(table: np.ndarray, sources) -> np.ndarray:
    """Moves from the nearest source to every cell (-1 where unreachable).

    Parameters
    ----------
    table : int64[n_cells, n_moves]
        A neighbour table (:func:`abstraction.neighbour_table`), NO_CELL = -1
        for illegal moves; column 0 ("stay") is skipped.  The move relation
        must be symmetric for these to be distances *to* the sources as well
        (it is for grid moves, with or without corner cutting).
    sources : int or array of int

    Notes
    -----
    One loop iteration per BFS layer: a gather of the frontier's rows, a
    filter and a scatter; O(n_cells * n_moves) in total.  The label array
    has one extra slot, always "visited", which NO_CELL (-1) indexes, so
    illegal moves need no masking.

    Examples
    --------
    >>> from abstraction import Grid, neighbour_table
    >>> grid = Grid([[0, 1.2], [0, 0.4]], 0.2)              # 3 x 1 cells
    >>> bfs_distances(neighbour_table(grid, np.zeros(3, bool)), 0).tolist()
    [0, 1, 2]
    """
    n = table.shape[0]
    dist = np.full(n + 1, -1, dtype=np.int32)
    dist[n] = 0  # the sentinel that NO_CELL = -1 points at
    frontier = np.asarray(sources, dtype=np.int64).reshape(-1)
    dist[frontier] = 0
    moves = table[:, 1:]
    scan = n <= _SCAN_LIMIT
    stamp = None if scan else np.empty(n + 1, dtype=np.int64)
    depth = 0
    while frontier.shape[0]:
        depth += 1
        nxt = moves[frontier].reshape(-1)
        nxt = nxt[dist[nxt] < 0]
        dist[nxt] = depth
        if scan:
            frontier = np.flatnonzero(dist == depth)
        else:
            order = np.arange(nxt.shape[0])
            stamp[nxt] = order
            frontier = nxt[stamp[nxt] == order]
    return dist[:n]

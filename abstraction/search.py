"""Breadth-first distances on a grid (vectorised by layers)."""

from __future__ import annotations

import numpy as np

__all__ = ["bfs_distances"]

# Below this many cells a layer's frontier is found by scanning the labels
# (2 numpy calls) rather than de-duplicating the new cells (4 calls).
_SCAN_LIMIT = 1 << 16


def bfs_distances(legal: np.ndarray, offsets: np.ndarray, sources) -> np.ndarray:
    """Moves from the nearest source to every cell (-1 where unreachable).

    Parameters
    ----------
    legal : bool[n_cells, n_moves]
        :func:`abstraction.legal_moves`; column 0 ("stay") is ignored.
    offsets : int64[n_moves]
        :func:`abstraction.flat_offsets`: the destination of legal move m
        from cell c is ``c + offsets[m]``.
    sources : int or array of int

    Notes
    -----
    Grid moves are symmetric (with or without corner cutting), so these are
    also the distances *to* the sources.  One loop iteration per BFS layer:
    the frontier's candidate cells, a filter and a scatter;
    O(n_cells * n_moves) in total.

    Examples
    --------
    >>> from abstraction import Grid, legal_moves, flat_offsets
    >>> grid = Grid([[0, 1.2], [0, 0.4]], 0.2)              # 3 x 1 cells
    >>> bfs_distances(legal_moves(grid, np.zeros(3, bool)), flat_offsets(grid), 0).tolist()
    [0, 1, 2]
    """
    n = legal.shape[0]
    dist = np.full(n, -1, dtype=np.int32)
    frontier = np.asarray(sources, dtype=np.int64).reshape(-1)
    dist[frontier] = 0
    legal = legal[:, 1:]
    offsets = np.asarray(offsets[1:], dtype=np.int64)
    scan = n <= _SCAN_LIMIT
    stamp = None if scan else np.empty(n, dtype=np.int64)
    depth = 0
    while frontier.shape[0]:
        depth += 1
        nxt = (frontier[:, None] + offsets)[legal[frontier]]
        nxt = nxt[dist[nxt] < 0]
        dist[nxt] = depth
        if scan:
            frontier = np.flatnonzero(dist == depth)
        else:
            order = np.arange(nxt.shape[0])
            stamp[nxt] = order
            frontier = nxt[stamp[nxt] == order]
    return dist

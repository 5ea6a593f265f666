"""Breadth-first distances on a grid, in one module with one ``method=`` dispatch.

:func:`grid_distances` is the entry point (the wavefront planner's labels,
every full recompute): ``method="bitset"`` runs the bit-parallel BFS
(:func:`bitset_distances`: the whole padded grid is one Python integer,
one bit per cell, a layer is a few dozen shifts, ANDs and ORs whatever the
number of cells; on a 50 x 40 grid each is a ~0.1 µs operation, an order of
magnitude cheaper than the numpy calls of the frontier BFS, whose per-call
overhead dominates on small grids); ``method="frontier"`` runs the numpy
frontier BFS (:func:`bfs_distances`: per layer the frontier's candidate
cells, a filter and a scatter; it only touches the frontier, so it wins on
large grids and serves any move set given as ``legal`` / ``offsets``, such
as the drone's); ``method="auto"`` picks the bitset BFS up to
:data:`BITSET_LIMIT` cells on the grid's own move set.  Both are tested
equal.

Bit-parallel depths are accumulated as bit-planes (layer d ORs its new
cells into the planes of the bits of d) and decoded once at the end.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from abstraction.errors import InputError
from abstraction.grid import Grid, c_strides, corner_rule
from abstraction.moves import Connectivity, flat_offsets, legal_moves, move_set

__all__ = ["grid_distances", "bfs_distances", "bitset_distances", "BITSET_LIMIT", "BFS_METHODS"]

#: The methods of :func:`grid_distances`.
BFS_METHODS: tuple[str, ...] = ("auto", "bitset", "frontier")

def grid_distances(grid: Grid, blocked: np.ndarray, source, *, corner_cutting: bool | None = None,
                   connectivity: Connectivity = "full", legal: np.ndarray | None = None,
                   offsets: np.ndarray | None = None,
                   method: Literal["auto", "bitset", "frontier"] = "auto") -> np.ndarray:
    """BFS distances (moves) from ``source`` to every cell, -1 where unreachable.

    Parameters
    ----------
    grid : Grid
        The workspace's grid.
    blocked : bool[n_cells]
        Cells the robot may not enter (static and dynamic obstacles).
    source : int
        Flat cell (the goal, for the wavefront).
    corner_cutting : bool, optional
        Default: the grid's rule (:class:`abstraction.Grid`).
        Diagonals without the corner rule.
    connectivity : {"full", "axis"}
        The grid's move set.
    legal, offsets : bool[n_cells, n_moves], int64[n_moves], optional
        Another symmetric move set (the drone's); only the frontier BFS
        runs on it.  ``legal`` alone: the grid's moves, precomputed.
    method : {"auto", "bitset", "frontier"}
        See the module docstring.  Cost: bitset ~ layers x moves x cells /
        64 word operations; frontier ~ cells x moves.

    Returns
    -------
    int32[n_cells]

    Raises
    ------
    InputError
        For an unknown method, or ``bitset`` on another move set.

    Examples
    --------
    >>> g = Grid([[0, 1.2], [0, 0.8]], 0.2)                    # 3 x 2
    >>> blocked = np.array([0, 0, 1, 0, 0, 0], bool)
    >>> grid_distances(g, blocked, 4).tolist() == grid_distances(g, blocked, 4, method="frontier").tolist()
    True
    """
    if method not in BFS_METHODS:
        raise InputError(f"method must be one of {', '.join(BFS_METHODS)}, got {method!r}")
    if method == "auto":
        method = "bitset" if offsets is None and grid.n_cells <= BITSET_LIMIT else "frontier"
    if method == "bitset":
        if offsets is not None:
            raise InputError("the bitset BFS runs on the grid's own move set; use method='frontier'")
        return bitset_distances(grid, blocked, source, corner_cutting=corner_cutting, connectivity=connectivity)
    if legal is None:
        legal = legal_moves(grid, blocked, corner_cutting=corner_cutting, connectivity=connectivity)
    return bfs_distances(legal, flat_offsets(grid, connectivity) if offsets is None else offsets, source)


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
        The start cells.

    Returns
    -------
    int32[n_cells]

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


#: Grids with at most this many cells use the bit-parallel BFS by default.
BITSET_LIMIT = 100_000  # measured: bitset wins at 5·10^4 cells (14 vs 20 ms), frontier at 8·10^5


def _padded_strides(shape: tuple[int, ...]) -> tuple[tuple[int, ...], np.ndarray]:
    padded = tuple(s + 2 for s in shape)
    return padded, c_strides(padded)


def bitset_distances(grid: Grid, blocked: np.ndarray, source: int, *, corner_cutting: bool | None = None,
                     connectivity: Connectivity = "full") -> np.ndarray:
    """Moves from ``source`` to every cell (-1 where unreachable), bit-parallel.

    Same moves and corner rule as :func:`abstraction.legal_moves`; the
    result equals :func:`bfs_distances` (tested).

    Parameters
    ----------
    grid : Grid
        The workspace's grid.
    blocked : bool[n_cells]
        Cells blocked by static obstacles.
    source : int
        The start vertex (a flat cell).
    corner_cutting : bool, optional
        Default: the grid's rule (:class:`abstraction.Grid`).
    connectivity : {"full", "axis"}
        Moves: to every neighbour (diagonals included), or along the axes only.

    Returns
    -------
    int32[n_cells]

    Examples
    --------
    >>> g = Grid([[0, 1.2], [0, 0.8]], 0.2)                    # 3 x 2
    >>> bitset_distances(g, np.array([0, 0, 1, 0, 0, 0], bool), 4).tolist()
    [4, 3, -1, 2, 0, 1]
    """
    corner_cutting = corner_rule(grid, corner_cutting)
    shape = grid.shape
    padded, strides = _padded_strides(shape)
    free = np.zeros(padded, dtype=bool)
    free[tuple(slice(1, 1 + s) for s in shape)] = ~np.asarray(blocked, dtype=bool).reshape(shape)
    nbits = free.size
    nbytes = (nbits + 7) // 8
    free_int = int.from_bytes(np.packbits(free.reshape(-1), bitorder="little").tobytes(), "little")
    moves = move_set(grid.ndim, connectivity)
    deltas = (moves.offsets @ strides).tolist()

    def at(x: int, delta: int) -> int:
        """The set {u : u + delta in x}."""
        return x >> delta if delta >= 0 else x << -delta

    # per move: the cells that must be free around the start (swept cells), as one mask
    plain_up, plain_down, need = [], [], []
    for m in range(1, moves.n_moves):
        subs = () if corner_cutting else moves.sweeps[m]
        if not subs:  # nothing swept: the frontier is free already, no mask needed
            (plain_up if deltas[m] >= 0 else plain_down).append(abs(deltas[m]))
            continue
        mask = free_int
        for sub in subs:
            mask &= at(free_int, deltas[sub])
        need.append((deltas[m], mask))
    src_idx = np.asarray(grid.unravel(source)) + 1
    src_bit = int(src_idx @ strides)
    visited = 1 << src_bit
    if not (free_int >> src_bit) & 1:
        visited = 0
    frontier = visited
    planes: list[int] = []
    depth = 0
    while frontier:
        depth += 1
        reached = 0
        for delta in plain_up:
            reached |= frontier << delta
        for delta in plain_down:
            reached |= frontier >> delta
        for delta, mask in need:
            # start in the frontier with its swept cells free, land on a free cell
            step = frontier & mask
            reached |= (step << delta if delta >= 0 else step >> -delta)
        frontier = reached & free_int & ~visited
        if not frontier:
            break
        visited |= frontier
        while (1 << len(planes)) <= depth:
            planes.append(0)
        for b in range(len(planes)):
            if depth >> b & 1:
                planes[b] |= frontier

    def unpack(x: int) -> np.ndarray:
        raw = np.frombuffer(x.to_bytes(nbytes, "little"), dtype=np.uint8)
        return np.unpackbits(raw, bitorder="little")[:nbits].reshape(padded)

    inner = tuple(slice(1, 1 + s) for s in shape)
    dist = np.zeros(padded, dtype=np.int32)
    for b, plane in enumerate(planes):
        dist |= unpack(plane).astype(np.int32) << b
    dist[~unpack(visited).astype(bool)] = -1
    return np.ascontiguousarray(dist[inner]).reshape(-1)

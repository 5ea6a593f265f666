"""Bit-parallel breadth-first search for small grids.

The whole (padded) grid is one Python integer, one bit per cell; a BFS
layer is a few dozen shifts, ANDs and ORs of that integer, one per move
and swept cell, whatever the number of cells.  On a 50 x 40 grid each is a
~0.1 µs operation on 2,000 bits, an order of magnitude cheaper than the
numpy calls of the frontier BFS (:func:`abstraction.search.bfs_distances`),
whose per-call overhead dominates on small grids.  On large grids the
integer operations grow with the grid while the frontier BFS only touches
the frontier, so :func:`grid_distances` picks by size.

Depths are accumulated as bit-planes (layer d ORs its new cells into the
planes of the bits of d) and decoded into an array once at the end.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from abstraction.grid import Grid
from abstraction.moves import Connectivity, flat_offsets, legal_moves, move_set
from abstraction.search import bfs_distances

__all__ = ["bitset_distances", "grid_distances", "BITSET_LIMIT"]

#: Grids with at most this many cells use the bit-parallel BFS by default.
BITSET_LIMIT = 100_000  # measured: bitset wins at 5·10^4 cells (14 vs 20 ms), frontier at 8·10^5


def _padded_strides(shape: tuple[int, ...]) -> tuple[tuple[int, ...], np.ndarray]:
    padded = tuple(s + 2 for s in shape)
    strides = np.cumprod(np.concatenate([[1], np.asarray(padded)[::-1][:-1]]))[::-1].astype(np.int64)
    return padded, strides


def bitset_distances(grid: Grid, blocked: np.ndarray, source: int, *, corner_cutting: bool = False,
                     connectivity: Connectivity = "full") -> np.ndarray:
    """Moves from ``source`` to every cell (-1 where unreachable), bit-parallel.

    Same moves and corner rule as :func:`abstraction.legal_moves`; the
    result equals :func:`abstraction.search.bfs_distances` (tested).

    Examples
    --------
    >>> g = Grid([[0, 1.2], [0, 0.8]], 0.2)                    # 3 x 2
    >>> bitset_distances(g, np.array([0, 0, 1, 0, 0, 0], bool), 4).tolist()
    [4, 3, -1, 2, 0, 1]
    """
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


def grid_distances(grid: Grid, blocked: np.ndarray, source: int, *, corner_cutting: bool = False,
                   connectivity: Connectivity = "full",
                   method: Literal["auto", "bitset", "frontier"] = "auto") -> np.ndarray:
    """BFS distances on the grid's own move set, by the cheaper method.

    ``method="bitset"`` (bit-parallel, cost ~ layers x moves x cells / 64
    word operations, fast on small grids), ``"frontier"`` (numpy frontier
    BFS, cost ~ cells x moves, fast on large grids), ``"auto"``: bitset up
    to :data:`BITSET_LIMIT` cells.
    """
    if method == "auto":
        method = "bitset" if grid.n_cells <= BITSET_LIMIT else "frontier"
    if method == "bitset":
        return bitset_distances(grid, blocked, source, corner_cutting=corner_cutting, connectivity=connectivity)
    legal = legal_moves(grid, blocked, corner_cutting=corner_cutting, connectivity=connectivity)
    return bfs_distances(legal, flat_offsets(grid, connectivity), source)

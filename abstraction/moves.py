"""Agent moves on the grid (the paper's Φ_2h) and the free-cell adjacency.

Moves are the 3^n - 1 neighbour offsets plus "stay".  A diagonal move is
allowed only when every cell it sweeps is free: for an offset d, each
"sub-offset" d' with d'_i ∈ {0, d_i} must land on a free cell inside X (no
corner cutting).  ``corner_cutting=True`` is the paper-literal rule: only
the destination must be free.  ``connectivity=4`` (2D) / ``6`` (3D)
restricts moves to the axis directions (used by the pursuit benchmark).

Everything here is vectorised over cells: loops run over the (at most 27)
offsets only.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from functools import lru_cache
from typing import Literal

import numpy as np
import scipy.sparse as sp

from abstraction.errors import InputError
from abstraction.grid import Grid, corner_rule

__all__ = ["MoveSet", "move_set", "legal_moves", "legal_moves_batch", "flat_offsets", "neighbour_table", "free_adjacency", "NO_CELL"]

#: Marks an illegal move in a neighbour table.
NO_CELL = -1

Connectivity = Literal["full", "axis"]


@dataclass(frozen=True, eq=False)
class MoveSet:
    """The offsets of one move set, with what each diagonal sweeps.

    Attributes
    ----------
    offsets : int64[n_moves, n]
        Row 0 is "stay" (all zeros); the rest follow ``itertools.product``
        order over {-1, 0, 1}^n.
    sweeps : tuple of tuples
        ``sweeps[m]`` lists the move ids whose destinations move m sweeps
        (its proper non-zero sub-offsets); empty for axis moves and stay.
    costs : float64[n_moves]
        Euclidean length of each offset in cells (1, √2, √3; 0 for stay).
    """

    offsets: np.ndarray
    sweeps: tuple[tuple[int, ...], ...]
    costs: np.ndarray

    @property
    def n_moves(self) -> int:
        return int(self.offsets.shape[0])


@lru_cache(maxsize=None)
def move_set(ndim: int, connectivity: Connectivity = "full") -> MoveSet:
    """The move set of an ``ndim``-dimensional grid.

    Examples
    --------
    >>> ms = move_set(2)
    >>> ms.n_moves, ms.offsets[0].tolist()
    (9, [0, 0])
    >>> [ms.offsets[m].tolist() for m in ms.sweeps[1]]  # what (-1, -1) sweeps
    [[-1, 0], [0, -1]]
    """
    if ndim not in (2, 3):
        raise InputError(f"grids are 2D or 3D, got ndim = {ndim}")
    if connectivity not in ("full", "axis"):
        raise InputError(f"connectivity must be 'full' or 'axis', got {connectivity!r}")
    offsets = [np.zeros(ndim, dtype=np.int64)]
    for off in itertools.product((-1, 0, 1), repeat=ndim):
        off = np.asarray(off, dtype=np.int64)
        if not off.any():
            continue
        if connectivity == "axis" and np.count_nonzero(off) != 1:
            continue
        offsets.append(off)
    table = np.stack(offsets)
    lookup = {tuple(o): i for i, o in enumerate(table.tolist())}
    sweeps = []
    for off in table:
        nz = np.flatnonzero(off)
        subs = []
        if nz.size > 1:
            for keep in itertools.product((0, 1), repeat=nz.size):
                if all(keep) or not any(keep):
                    continue
                sub = np.zeros(ndim, dtype=np.int64)
                sub[nz[np.asarray(keep, dtype=bool)]] = off[nz[np.asarray(keep, dtype=bool)]]
                subs.append(lookup[tuple(sub.tolist())])
        sweeps.append(tuple(sorted(subs)))
    costs = np.sqrt((table**2).sum(axis=1).astype(float))
    table.flags.writeable = False
    costs.flags.writeable = False
    return MoveSet(offsets=table, sweeps=tuple(sweeps), costs=costs)


def flat_offsets(grid: Grid, connectivity: Connectivity = "full") -> np.ndarray:
    """Flat-index change of each move (valid where the move is legal).

    Parameters
    ----------
    grid : Grid
        The workspace's grid.
    connectivity : {"full", "axis"}
        Moves: to every neighbour (diagonals included), or along the axes only.

    Returns
    -------
    int64[n_moves]
    """
    return move_set(grid.ndim, connectivity).offsets @ grid.strides


def legal_moves(
    grid: Grid,
    blocked: np.ndarray,
    *,
    corner_cutting: bool | None = None,
    connectivity: Connectivity = "full",
) -> np.ndarray:
    """Which moves are legal from which cell.

    A move is legal when its start and destination are free and inside X
    and, without corner cutting, every cell it sweeps is free ("stay" is
    legal from every free cell).  The destination of a legal move m from
    cell c is ``c + flat_offsets(grid)[m]``.

    Parameters
    ----------
    grid : Grid
        The workspace's grid.
    blocked : bool[n_cells]
        Cells the robot may not enter (static and dynamic obstacles).
    corner_cutting : bool, optional
        Default: the grid's rule (:class:`abstraction.Grid`).
    connectivity : {"full", "axis"}
        Moves: to every neighbour (diagonals included), or along the axes only.

    Returns
    -------
    bool[n_cells, n_moves]

    Raises
    ------
    InputError
        When ``blocked`` has the wrong shape.
    """
    blocked = np.asarray(blocked, dtype=bool)
    if blocked.shape != (grid.n_cells,):
        raise InputError(f"blocked must be a bool mask of shape ({grid.n_cells},), got {blocked.shape}")
    legal = legal_moves_batch(grid, blocked[None, :], corner_cutting=corner_cutting, connectivity=connectivity)[0]
    legal &= ~blocked[:, None]
    return legal


def legal_moves_batch(
    grid: Grid,
    blocked: np.ndarray,
    *,
    corner_cutting: bool | None = None,
    connectivity: Connectivity = "full",
) -> np.ndarray:
    """Legal moves under many occupancies at once, *not* requiring the start free.

    Parameters
    ----------
    grid : Grid
        The workspace's grid.
    blocked : bool[n_states, n_cells]
        One occupancy per row.
    corner_cutting : bool, optional
        Default: the grid's rule (:class:`abstraction.Grid`).
    connectivity : {"full", "axis"}
        Moves: to every neighbour (diagonals included), or along the axes only.

    Returns
    -------
    bool[n_states, n_cells, n_moves]
        Move m from cell c is legal under occupancy s when its destination
        is inside X and free and (without corner cutting) every swept cell
        is free.  "Stay" is always legal here: the caller decides where the
        agent may stand (a conservative footprint may cover its own cell).

    Notes
    -----
    One slice of a padded free-cell image per offset: no integer tables.
    """
    corner_cutting = corner_rule(grid, corner_cutting)
    blocked = np.asarray(blocked, dtype=bool)
    n_states = blocked.shape[0]
    moves = move_set(grid.ndim, connectivity)
    shape = grid.shape
    free = ~blocked.reshape((n_states,) + shape)
    padded = np.pad(free, [(0, 0)] + [(1, 1)] * grid.ndim, constant_values=False)

    def shifted(offset: np.ndarray) -> np.ndarray:
        return padded[(slice(None),) + tuple(slice(1 + o, 1 + o + n) for o, n in zip(offset, shape))]

    dest_free = [shifted(off) for off in moves.offsets]
    legal = np.empty((n_states, moves.n_moves) + shape, dtype=bool)
    legal[:, 0] = True
    for m in range(1, moves.n_moves):
        legal[:, m] = dest_free[m]
        if not corner_cutting:
            for sub in moves.sweeps[m]:
                legal[:, m] &= dest_free[sub]
    return np.ascontiguousarray(legal.reshape(n_states, moves.n_moves, -1).transpose(0, 2, 1))


def neighbour_table(
    grid: Grid,
    blocked: np.ndarray,
    *,
    corner_cutting: bool | None = None,
    connectivity: Connectivity = "full",
) -> np.ndarray:
    """Legal destination of every move from every cell.

    Parameters
    ----------
    grid : Grid
        The workspace's grid.
    blocked : bool[n_cells]
        Cells the robot may not enter (static and dynamic obstacles).
    corner_cutting : bool, optional
        Default: the grid's rule (:class:`abstraction.Grid`).  False: a
        diagonal needs every swept cell free.  True: only the destination
        (the paper's literal rule).
    connectivity : {"full", "axis"}
        All 3^n - 1 neighbours, or axis moves only.

    Returns
    -------
    int64[n_cells, n_moves]
        ``NO_CELL`` (-1) where the move leaves X, lands on a blocked cell,
        cuts a corner, or starts from a blocked cell.  Column 0 is "stay".

    Examples
    --------
    >>> grid = Grid([[0, 0.8], [0, 0.8]], 0.2)       # 2 x 2 cells
    >>> blocked = np.array([False, True, False, False])
    >>> neighbour_table(grid, blocked)[0].tolist()    # from cell 0: stay, and +x only
    [0, -1, -1, -1, -1, -1, -1, 2, -1]
    >>> neighbour_table(grid, blocked, corner_cutting=True)[0].tolist()
    [0, -1, -1, -1, -1, -1, -1, 2, 3]
    """
    legal = legal_moves(grid, blocked, corner_cutting=corner_cutting, connectivity=connectivity)
    dest = np.arange(grid.n_cells, dtype=np.int64)[:, None] + flat_offsets(grid, connectivity)[None, :]
    return np.where(legal, dest, NO_CELL)


def free_adjacency(table: np.ndarray, *, include_stay: bool = False) -> sp.csr_matrix:
    """The move graph of a neighbour table as a sparse (n_cells x n_cells) matrix.

    Entry (u, v) = 1 when v is a legal move from u.

    Parameters
    ----------
    table : int array (n_cells, n_moves)
        :func:`neighbour_table` (``NO_CELL`` where a move is illegal).
    include_stay : bool
        Keep the "stay" diagonal.

    Returns
    -------
    scipy.sparse.csr_matrix
    """
    n, k = table.shape
    start = 0 if include_stay else 1
    sub = table[:, start:]
    rows = np.repeat(np.arange(n), k - start)
    cols = sub.reshape(-1)
    keep = cols >= 0
    return sp.csr_matrix(
        (np.ones(int(keep.sum()), dtype=np.int8), (rows[keep], cols[keep])), shape=(n, n)
    )

"""The paper's wavefront (Algorithm 2): labels by breadth-first search from the goal, and their descent.

Labels: goal = 2, a free cell n moves from the goal = n + 2, obstacles = 1,
free cells that cannot reach the goal = 0.  The path descends the labels:
from a cell labelled L go to a neighbour labelled L - 1; ties go to the
neighbour whose centre is nearest the goal's, then to the lowest cell
index (DESIGN.md, "Planner P").  This is the one descent of the toolkit:
the loop's wavefront planner, the counterexample's best-effort robot and
the structural strategies' final walks all take it.

>>> from abstraction import Grid
>>> grid = Grid([[0, 1.2], [0, 0.8]], 0.2)          # 3 x 2 cells
>>> blocked = np.array([False, False, True, False, False, False])
>>> wavefront_path(grid, blocked, 0, 4).tolist()     # around cell 2
[0, 1, 3, 5, 4]
"""

from __future__ import annotations

import numpy as np

from abstraction.errors import InputError
from abstraction.grid import Grid
from abstraction.moves import flat_offsets, legal_moves, move_set
from abstraction.search import grid_distances

__all__ = ["check_plan_cells", "wavefront_labels", "descent_successors", "descend", "follow_successors", "wavefront_path",
           "LABEL_UNREACHABLE", "LABEL_OBSTACLE", "LABEL_GOAL"]

LABEL_UNREACHABLE = 0
LABEL_OBSTACLE = 1
LABEL_GOAL = 2


def check_plan_cells(grid: Grid, blocked: np.ndarray, start: int, goal: int) -> np.ndarray:
    """Validate a planner's arguments; the obstacle mask as a bool array.

    Parameters
    ----------
    grid : Grid
        The grid.
    blocked : bool[n_cells]
        The obstacles.
    start, goal : int
        Flat cells of the grid.

    Returns
    -------
    bool[n_cells]

    Raises
    ------
    InputError
        For a mask of the wrong shape or a cell outside the grid.
    """
    blocked = np.asarray(blocked, dtype=bool)
    if blocked.shape != (grid.n_cells,):
        raise InputError(f"blocked must be a bool mask of shape ({grid.n_cells},), got {blocked.shape}")
    for name, cell in (("start", start), ("goal", goal)):
        if not 0 <= int(cell) < grid.n_cells:
            raise InputError(f"{name} cell {cell} is outside the grid's {grid.n_cells} cells")
    return blocked


def wavefront_labels(grid: Grid, blocked: np.ndarray, goal: int, *, corner_cutting: bool | None = None,
                     legal: np.ndarray | None = None, offsets: np.ndarray | None = None,
                     method: str = "auto") -> np.ndarray:
    """The paper's wavefront labels L (Algorithm 2).

    Goal = 2, a free cell n moves from the goal = n + 2, obstacles = 1,
    free cells that cannot reach the goal = 0.  Breadth-first from the goal
    over the legal moves, vectorised by layers.

    Parameters
    ----------
    grid : Grid
        The workspace's grid.
    blocked : bool[n_cells]
        Cells the robot may not enter (static and dynamic obstacles).
    goal : int
        The goal's flat cell.
    corner_cutting : bool, optional
        Default: the grid's rule (:class:`abstraction.Grid`).
        Diagonals without the corner rule (the paper-literal moves).
    legal, offsets : bool[n_cells, n_moves], int64[n_moves], optional
        Another (symmetric) move set, such as the drone's
        (:func:`abstraction.drone_legal_moves`); by default the grid's.
    method : {"auto", "bitset", "frontier"}
        The BFS of :func:`abstraction.grid_distances`: "bitset" (fastest on
        small grids), "frontier" (fastest on large grids) or "auto".

    Returns
    -------
    int32[n_cells]

    Examples
    --------
    >>> grid = Grid([[0, 1.2], [0, 0.8]], 0.2)     # 3 x 2
    >>> blocked = np.array([False, False, True, False, False, False])
    >>> wavefront_labels(grid, blocked, goal=4).reshape(3, 2).T.tolist()  # rows: y = 0, y = 1
    [[6, 1, 2], [5, 4, 3]]

    No corner cutting: the diagonals past the blocked cell are not moves.
    """
    blocked = np.asarray(blocked, dtype=bool)
    if blocked[goal]:
        return np.where(blocked, LABEL_OBSTACLE, LABEL_UNREACHABLE).astype(np.int32)
    dist = grid_distances(grid, blocked, goal, corner_cutting=corner_cutting, legal=legal, offsets=offsets,
                          method=method)
    labels = np.where(dist >= 0, dist + LABEL_GOAL, LABEL_UNREACHABLE).astype(np.int32)
    labels[blocked] = LABEL_OBSTACLE
    return labels


def descent_successors(grid: Grid, labels: np.ndarray, legal: np.ndarray, goal: int,
                       offsets: np.ndarray | None = None, cells: np.ndarray | None = None) -> np.ndarray:
    """For every cell (or every one of ``cells``), the neighbour the descent moves to (-1 where none).

    From a cell labelled L > 2 go to a neighbour labelled L - 1; ties go to
    the neighbour whose centre is nearest the goal's, then to the lowest
    cell index.  Vectorised over the cells: squared distances in cell units
    are integers, so ``d2 * n + index`` orders the candidates exactly.
    """
    n = grid.n_cells
    offsets = (flat_offsets(grid) if offsets is None else np.asarray(offsets))[1:]
    cells = np.arange(n, dtype=np.int64) if cells is None else np.asarray(cells, dtype=np.int64)
    ok = legal[cells, 1:]
    dest = cells[:, None] + offsets[None, :]
    dest = np.where(ok, dest, 0)
    good = ok & (labels[dest] == (labels[cells] - 1)[:, None]) & (labels[cells] > LABEL_GOAL)[:, None]
    d2 = ((grid.unravel(dest.ravel()) - grid.unravel(goal)) ** 2).sum(axis=-1).reshape(dest.shape)
    key = np.where(good, d2 * n + dest, np.iinfo(np.int64).max)
    best = np.argmin(key, axis=1)
    successor = dest[np.arange(cells.shape[0]), best]
    return np.where(good.any(axis=1), successor, -1)


def descend(grid: Grid, labels: np.ndarray, legal: np.ndarray, start: int, goal: int) -> np.ndarray | None:
    """The descent path from ``start`` (the cells :func:`descent_successors` chains), or None if it breaks off.

    Only the cells on the path are looked at, with the same rule and ties as
    :func:`descent_successors`: a path of k cells costs k steps over the
    3^n - 1 neighbours, not a pass over the whole grid (on a 25^3 grid, a
    replan's descent goes from 9 ms to well under one).
    """
    moves = move_set(grid.ndim).offsets[1:]
    offsets = moves @ grid.strides
    n = grid.n_cells
    goal_index = np.asarray(np.unravel_index(goal, grid.shape))
    here = np.asarray(np.unravel_index(int(start), grid.shape))
    never = np.iinfo(np.int64).max
    path = [int(start)]
    cell = int(start)
    while cell != goal:
        label = labels[cell]
        ok = legal[cell, 1:]
        dest = cell + offsets
        good = ok & (labels[np.where(ok, dest, 0)] == label - 1) & (label > LABEL_GOAL)
        if not good.any() or len(path) > n:
            return None
        d2 = ((here + moves - goal_index) ** 2).sum(axis=1)
        best = int(np.argmin(np.where(good, d2 * n + dest, never)))
        cell = int(dest[best])
        here = here + moves[best]
        path.append(cell)
    return np.asarray(path, dtype=np.int64)


def follow_successors(successor: np.ndarray, start: int, goal: int) -> np.ndarray | None:
    """The path ``start -> successor[start] -> ... -> goal``, or None if it breaks off."""
    path = [int(start)]
    cell = int(start)
    limit = successor.shape[0]
    while cell != goal:
        cell = int(successor[cell])
        if cell < 0 or len(path) > limit:
            return None
        path.append(cell)
    return np.asarray(path, dtype=np.int64)


def wavefront_path(grid: Grid, blocked: np.ndarray, start: int, goal: int, *,
                   corner_cutting: bool | None = None) -> np.ndarray | None:
    """The wavefront's path from ``start`` to ``goal`` on ``blocked`` (None when there is none).

    Parameters
    ----------
    grid : Grid
        The grid.
    blocked : bool[n_cells]
        Static and dynamic obstacles.
    start, goal : int
        Flat cells.
    corner_cutting : bool, optional
        Default: the grid's rule (:class:`abstraction.Grid`).

    Returns
    -------
    int64[k] or None
        From ``start`` to ``goal`` inclusive.

    Raises
    ------
    InputError
        For a mask of the wrong shape or a cell outside the grid.
    """
    blocked = check_plan_cells(grid, blocked, start, goal)
    if blocked[start] or blocked[goal]:
        return None
    legal = legal_moves(grid, blocked, corner_cutting=corner_cutting)
    labels = wavefront_labels(grid, blocked, goal, corner_cutting=corner_cutting, legal=legal)
    if labels[start] < LABEL_GOAL:
        return None
    # The whole-grid descent is one vectorised pass (~85 ns per cell and move), the path descent ~40 us
    # per step: the cheaper of the two for this grid and this path's length (the start's label).
    if grid.n_cells * legal.shape[1] <= 400 * int(labels[start] - LABEL_GOAL):
        return follow_successors(descent_successors(grid, labels, legal, goal), start, goal)
    return descend(grid, labels, legal, start, goal)

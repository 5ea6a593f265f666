"""Planner P: the paper's wavefront (Algorithm 2) and A* behind one interface.

A planner answers ``plan(grid, blocked, start, goal) -> path or None``:
``path`` is an int64 array of flat cells from ``start`` to ``goal``
inclusive, each step a legal move (:func:`abstraction.neighbour_table`);
``None`` means no path exists on the given occupancy.  Before each plan
the loop calls ``observe(model, state, history)`` with the simulator's
environment state (the wavefront and A* ignore it; the game planner
abstracts it to its game state).
"""

from __future__ import annotations

import heapq
import itertools
from dataclasses import dataclass
from typing import Any, Protocol, Sequence, runtime_checkable

import numpy as np

from abstraction import Grid, InputError, flat_offsets, grid_distances, legal_moves, move_set, neighbour_table

__all__ = [
    "Planner",
    "WavefrontPlanner",
    "AStarPlanner",
    "wavefront_labels",
    "descent_successors",
    "follow_successors",
    "LABEL_UNREACHABLE",
    "LABEL_OBSTACLE",
    "LABEL_GOAL",
    "get_planner",
    "PLANNERS",
]

LABEL_UNREACHABLE = 0
LABEL_OBSTACLE = 1
LABEL_GOAL = 2


@runtime_checkable
class Planner(Protocol):
    """The planner plug point of the on-the-go loop: every method the loop calls."""

    name: str

    def observe(self, model: Any, state: Any, history: Sequence[int]) -> None:
        """Told the simulator's environment state before each plan.

        Parameters
        ----------
        model : CaseModel
        state : EnvState
        history : sequence of int
            Cells covered so far, the last the agent's.
        """
        ...

    def plan(self, grid: Grid, blocked: np.ndarray, start: int, goal: int) -> np.ndarray | None:
        """A path of flat cells from ``start`` to ``goal`` on ``blocked``, or None.

        Parameters
        ----------
        grid : Grid
        blocked : bool[n_cells]
        start, goal : int

        Returns
        -------
        int64[k] or None
        """
        ...

    def stats(self) -> Any:
        """What the planner adds to the trace (a PlannerStats), or None.

        Returns
        -------
        PlannerStats or None
        """
        ...


class _Oblivious(Planner):
    """Mixin of planners that plan on the occupancy alone."""

    def observe(self, model: Any, state: Any, history: Sequence[int]) -> None:
        # Ignored: this planner sees only the occupancy it is given.
        pass

    def stats(self) -> None:
        # Nothing to add to the trace.
        return None


def _check_cells(grid: Grid, blocked: np.ndarray, start: int, goal: int) -> np.ndarray:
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
    blocked : bool[n_cells]
    goal : int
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


@dataclass(frozen=True)
class WavefrontPlanner(_Oblivious):
    """Algorithm 2: label by BFS from the goal, then descend the labels.

    Examples
    --------
    >>> grid = Grid([[0, 1.2], [0, 0.8]], 0.2)
    >>> blocked = np.array([False, False, True, False, False, False])
    >>> WavefrontPlanner().plan(grid, blocked, start=0, goal=4).tolist()   # around cell 2
    [0, 1, 3, 5, 4]
    """

    corner_cutting: bool | None = None
    name: str = "wavefront"

    def labels(self, grid: Grid, blocked: np.ndarray, goal: int) -> np.ndarray:
        """The wavefront labels this planner descends (:func:`wavefront_labels`).

        Parameters
        ----------
        grid : Grid
        blocked : bool[n_cells]
        goal : int

        Returns
        -------
        int32[n_cells]
        """
        return wavefront_labels(grid, blocked, goal, corner_cutting=self.corner_cutting)

    def plan(self, grid: Grid, blocked: np.ndarray, start: int, goal: int) -> np.ndarray | None:
        # Descend the labels from ``start`` (None when the goal is unreachable).
        blocked = _check_cells(grid, blocked, start, goal)
        if blocked[start] or blocked[goal]:
            return None
        legal = legal_moves(grid, blocked, corner_cutting=self.corner_cutting)
        labels = wavefront_labels(grid, blocked, goal, corner_cutting=self.corner_cutting, legal=legal)
        if labels[start] < LABEL_GOAL:
            return None
        # The whole-grid descent is one vectorised pass (~85 ns per cell and move), the path descent ~40 us
        # per step: the cheaper of the two for this grid and this path's length (the start's label).
        if grid.n_cells * legal.shape[1] <= 400 * int(labels[start] - LABEL_GOAL):
            return follow_successors(descent_successors(grid, labels, legal, goal), start, goal)
        return descend(grid, labels, legal, start, goal)


def octile_distance(delta: np.ndarray) -> np.ndarray:
    """Cost in cells of the cheapest obstacle-free 8/26-connected path over |delta|.

    Vectorised over the leading axes.  Sorted |delta| = d1 >= d2 (>= d3):
    2D d2 √2 + (d1 - d2); 3D d3 √3 + (d2 - d3) √2 + (d1 - d2).

    >>> octile_distance(np.array([[3, 1], [0, 2]])).round(4).tolist()
    [3.4142, 2.0]
    """
    d = -np.sort(-np.abs(np.asarray(delta, dtype=float)), axis=-1)
    if d.shape[-1] == 2:
        return d[..., 1] * np.sqrt(2) + (d[..., 0] - d[..., 1])
    return d[..., 2] * np.sqrt(3) + (d[..., 1] - d[..., 2]) * np.sqrt(2) + (d[..., 0] - d[..., 1])


@dataclass(frozen=True)
class AStarPlanner(_Oblivious):
    """A* with octile costs and the octile heuristic (consistent, so optimal).

    A straight move costs 2h, a diagonal 2h √2 (3D: 2h √3).  Sequential by
    nature (a heap), so it is the reference planner, not the hot path.

    Examples
    --------
    >>> grid = Grid([[0, 1.2], [0, 0.8]], 0.2)
    >>> AStarPlanner().plan(grid, np.zeros(6, bool), start=0, goal=5).tolist()
    [0, 2, 5]
    """

    corner_cutting: bool | None = None
    name: str = "astar"

    def plan(self, grid: Grid, blocked: np.ndarray, start: int, goal: int) -> np.ndarray | None:
        # The cheapest octile path (None when the goal is unreachable).
        path, _ = self.search(grid, blocked, start, goal)
        return path

    def search(self, grid: Grid, blocked: np.ndarray, start: int, goal: int) -> tuple[np.ndarray | None, float]:
        """The cheapest path and its cost.

        Parameters
        ----------
        grid : Grid
        blocked : bool[n_cells]
        start, goal : int

        Returns
        -------
        path : int64[k] or None
        cost : float
            Metres; inf when the goal is unreachable.
        """
        blocked = _check_cells(grid, blocked, start, goal)
        if blocked[start] or blocked[goal]:
            return None, float("inf")
        table = neighbour_table(grid, blocked, corner_cutting=self.corner_cutting)
        moves = move_set(grid.ndim)
        step_cost = (moves.costs * grid.cell_width).tolist()
        index = grid.unravel(np.arange(grid.n_cells))
        heuristic_of = (octile_distance(index - index[goal]) * grid.cell_width).tolist()
        heuristic = heuristic_of.__getitem__

        g = {int(start): 0.0}
        parent = {int(start): -1}
        tie = itertools.count()
        heap = [(heuristic(start), next(tie), int(start))]
        closed = set()
        while heap:
            _, _, cell = heapq.heappop(heap)
            if cell in closed:
                continue
            if cell == goal:
                path = [cell]
                while parent[path[-1]] >= 0:
                    path.append(parent[path[-1]])
                return np.asarray(path[::-1], dtype=np.int64), g[cell]
            closed.add(cell)
            row = table[cell].tolist()
            base = g[cell]
            for m in range(1, len(row)):
                nxt = row[m]
                if nxt < 0 or nxt in closed:
                    continue
                cost = base + step_cost[m]
                if cost < g.get(nxt, float("inf")) - 1e-12:
                    g[nxt] = cost
                    parent[nxt] = cell
                    heapq.heappush(heap, (cost + heuristic(nxt), next(tie), nxt))
        return None, float("inf")


PLANNERS = {"wavefront": WavefrontPlanner, "astar": AStarPlanner}


def get_planner(name: str, *, corner_cutting: bool | None = None) -> Planner:
    """A planner by name: ``wavefront`` or ``astar``.

    The game planner needs a solved game: build it with
    :meth:`otg_games.GamePlanner.for_case`.

    Parameters
    ----------
    name : {"wavefront", "astar"}
    corner_cutting : bool, optional
        Default: the grid's rule (:class:`abstraction.Grid`).

    Returns
    -------
    Planner

    Raises
    ------
    InputError
        For another name.

    Examples
    --------
    >>> get_planner("astar").name
    'astar'
    """
    if name not in PLANNERS:
        raise InputError(f"unknown planner {name!r}; planners: {', '.join(PLANNERS)} "
                         "(the game planner is built from a solved case: GamePlanner.for_case)")
    return PLANNERS[name](corner_cutting=corner_cutting)

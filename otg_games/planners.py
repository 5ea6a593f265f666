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

from abstraction import Grid, InputError, move_set, neighbour_table
from abstraction.wavefront import check_plan_cells
from abstraction.wavefront import (
    LABEL_GOAL, LABEL_OBSTACLE, LABEL_UNREACHABLE, descend, descent_successors, follow_successors, wavefront_labels,
    wavefront_path,
)

__all__ = [
    "Planner",
    "WavefrontPlanner",
    "AStarPlanner",
    "wavefront_labels",
    "descent_successors",
    "descend",
    "follow_successors",
    "LABEL_UNREACHABLE",
    "LABEL_OBSTACLE",
    "LABEL_GOAL",
    "get_planner",
    "PLANNERS",
]

@runtime_checkable
class Planner(Protocol):
    """The planner plug point of the on-the-go loop: every method the loop calls."""

    name: str

    def start(self) -> None:
        """Told that a new simulation starts (a planner with per-run memory resets it)."""
        ...

    def observe(self, model: Any, state: Any, history: Sequence[int]) -> None:
        """Told the simulator's environment state before each plan.

        Parameters
        ----------
        model : CaseModel
            The world and case.
        state : EnvState
            An environment state.
        history : sequence of int
            Cells covered so far, the last the agent's.
        """
        ...

    def plan(self, grid: Grid, blocked: np.ndarray, start: int, goal: int) -> np.ndarray | None:
        """A path of flat cells from ``start`` to ``goal`` on ``blocked``, or None.

        Parameters
        ----------
        grid : Grid
            The workspace's grid.
        blocked : bool[n_cells]
            Cells the robot may not enter (static and dynamic obstacles).
        start, goal : int
            The robot's cell and the goal's (flat indices).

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

    def start(self) -> None:
        # Nothing to reset: this planner keeps nothing between plans.
        pass

    def observe(self, model: Any, state: Any, history: Sequence[int]) -> None:
        # Ignored: this planner sees only the occupancy it is given.
        pass

    def stats(self) -> None:
        # Nothing to add to the trace.
        return None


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
            The workspace's grid.
        blocked : bool[n_cells]
            Cells the robot may not enter (static and dynamic obstacles).
        goal : int
            The goal's flat cell.

        Returns
        -------
        int32[n_cells]
        """
        return wavefront_labels(grid, blocked, goal, corner_cutting=self.corner_cutting)

    def plan(self, grid: Grid, blocked: np.ndarray, start: int, goal: int) -> np.ndarray | None:
        # Descend the labels from ``start`` (None when the goal is unreachable).
        return wavefront_path(grid, blocked, start, goal, corner_cutting=self.corner_cutting)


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
            The workspace's grid.
        blocked : bool[n_cells]
            Cells the robot may not enter (static and dynamic obstacles).
        start, goal : int
            The robot's cell and the goal's (flat indices).

        Returns
        -------
        path : int64[k] or None
        cost : float
            Metres; inf when the goal is unreachable.
        """
        blocked = check_plan_cells(grid, blocked, start, goal)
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
        The planner.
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

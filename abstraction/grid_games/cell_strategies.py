"""Planner strategies of the structural solvers, played on the real occupancy.

A structural solver (:mod:`abstraction.grid_games.interdiction`) proves a bound on the
grid itself rather than on a product game; its strategy is then a rule the
on-the-go loop can follow directly, on the real occupancy
(:class:`abstraction.strategy.StatelessStrategy`: ``plan(view)`` returns
the moves until the environment's next change, a path shorter than the
period meaning "then wait in place", or None).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from abstraction.moves import Connectivity, flat_offsets, legal_moves
from abstraction.search import bfs_distances
from abstraction.strategy import StatelessStrategy, StrategyView

__all__ = ["ReachThenDescend", "GreedyOnValues", "DescendValues", "FollowRounds", "WaitThenDescend", "TimedRoute", "descend_first"]


def descend_first(legal: np.ndarray, offsets: np.ndarray, dist: np.ndarray, cell: int) -> list[int]:
    """Cells from ``cell`` down the distance labels ``dist`` to their source (0), first move first.

    Ties go to the first legal move in move-set order.  This is the walk
    the structural solvers' routes are built and proved with (their bounds
    are for these routes); the loop's wavefront planner descends with its
    own tie-break (nearest the goal, then lowest cell:
    :func:`abstraction.wavefront.descend`).

    Parameters
    ----------
    legal : bool[n_cells, n_moves]
        Which move is legal from which cell.
    offsets : int64[n_moves]
        The flat offset of each move.
    dist : int array
        BFS distances to the target (-1 unreachable); ``dist[cell] >= 0``.
    cell : int
        A flat cell index.

    Returns
    -------
    list of int
        Starting with ``cell``; consecutive cells are legal moves.
    """
    out = [int(cell)]
    while dist[cell] > 0:
        dest = cell + offsets
        ok = legal[cell].copy()
        ok[0] = False
        ok &= (dest >= 0) & (dest < dist.shape[0])
        cand = np.flatnonzero(ok)
        cand = cand[dist[dest[cand]] == dist[cell] - 1]
        cell = int(dest[cand[0]])
        out.append(cell)
    return out


@dataclass(frozen=True, eq=False)
class ReachThenDescend(StatelessStrategy):
    """Case 1: walk to a chosen cell before the one change, then the shortest path.

    Attributes
    ----------
    first_path : list of int
        The moves before the change (from the start to the cell the solver
        chose; empty when the goal is reached before the change).
    corner_cutting : bool, optional
        Default: the grid's rule (:class:`abstraction.Grid`).
    connectivity : {"full", "axis"}
    """

    first_path: list
    corner_cutting: bool | None = None
    connectivity: Connectivity = "full"

    def plan(self, view: StrategyView) -> np.ndarray | None:
        """The moves until the next change (see the module docstring).

        Parameters
        ----------
        view : StrategyView
            The grid, the occupancy now, the robot's cell, the goal and the changes so far.

        Returns
        -------
        int64[k] or None
        """
        grid, blocked, cell, goal, changes = view.grid, view.blocked, view.cell, view.goal, view.changes
        if changes == 0 and self.first_path and int(cell) == self.first_path[0]:
            return np.asarray(self.first_path, dtype=np.int64)
        legal = legal_moves(grid, blocked, corner_cutting=self.corner_cutting, connectivity=self.connectivity)
        offsets = flat_offsets(grid, self.connectivity)
        dist = bfs_distances(legal, offsets, goal)
        if dist[cell] < 0:
            return None
        return np.asarray(descend_first(legal, offsets, dist, cell), dtype=np.int64)


def least_value_step(legal: np.ndarray, offsets: np.ndarray, values: np.ndarray, cell: int) -> tuple[int, int] | None:
    """The legal neighbour of ``cell`` of least value (not lost), and that value; None when every move is lost.

    Parameters
    ----------
    legal : bool[n_cells, n_moves]
        The legal moves in the occupancy now.
    offsets : int64[n_moves]
        Flat offsets of the moves.
    values : int64[n_cells]
        Minimax values (-1 where lost).
    cell : int
        The robot's cell.

    Returns
    -------
    (int, int) or None

    Examples
    --------
    >>> least_value_step(np.array([[True, True]]), np.array([0, 1]), np.array([2, 1]), 0)
    (1, 1)
    """
    worst = np.iinfo(np.int64).max
    dest = cell + offsets
    ok = legal[cell]
    vals = np.where(ok, values[np.where(ok, dest, 0)], -1)
    vals = np.where(vals >= 0, vals, worst)
    m = int(np.argmin(vals))
    return None if vals[m] == worst else (int(dest[m]), int(vals[m]))


@dataclass(frozen=True, eq=False)
class GreedyOnValues(StatelessStrategy):
    """Period one: move to the neighbour of least value (the minimax moves left).

    Attributes
    ----------
    values : int64[n_cells]
        :func:`abstraction.grid_games.interdiction.period_one_values` (-1 where lost).
    corner_cutting : bool, optional
        Default: the grid's rule (:class:`abstraction.Grid`).
    connectivity : {"full", "axis"}
    """

    values: np.ndarray
    corner_cutting: bool | None = None
    connectivity: Connectivity = "full"

    def plan(self, view: StrategyView) -> np.ndarray | None:
        """One move (the period is one move), or None when every move leads to a lost cell.

        Parameters
        ----------
        view : StrategyView
            The grid, the occupancy now, the robot's cell, the goal and the changes so far.

        Returns
        -------
        int64[2] or None
        """
        legal = legal_moves(view.grid, view.blocked, corner_cutting=self.corner_cutting,
                            connectivity=self.connectivity)
        step = least_value_step(legal, flat_offsets(view.grid, self.connectivity), self.values, int(view.cell))
        return None if step is None else np.asarray([int(view.cell), step[0]], dtype=np.int64)


@dataclass(frozen=True, eq=False)
class DescendValues(StatelessStrategy):
    """Down the period-one values in the occupancy of the period, for as many moves as the period lasts.

    Case 2a's environment re-placing before *every* move is at least as
    strong as one that re-places at the changes of any schedule (it may
    place the same cells again), so the period-one values bound the moves
    left under every schedule and period: from a cell of value v, whatever
    the placement, some legal neighbour has a value at most v - 1.  The
    plan keeps taking the neighbour of least value in the occupancy it
    sees, which is the period's own (it does not change before the next
    change), down to the goal: at most v moves whatever the environment
    does at the changes.

    Attributes
    ----------
    values : int64[n_cells]
        :func:`abstraction.grid_games.interdiction.period_one_values` (-1 where lost).
    corner_cutting : bool, optional
        Default: the grid's rule (:class:`abstraction.Grid`).
    connectivity : {"full", "axis"}
        The agent's moves.
    """

    values: np.ndarray
    corner_cutting: bool | None = None
    connectivity: Connectivity = "full"

    def plan(self, view: StrategyView) -> np.ndarray | None:
        """The cells down the values to the goal in the occupancy now (None when every move is lost).

        Parameters
        ----------
        view : StrategyView
            The grid, the occupancy now, the robot's cell and the goal.

        Returns
        -------
        int64[k] or None
        """
        cell = int(view.cell)
        legal = legal_moves(view.grid, view.blocked, corner_cutting=self.corner_cutting,
                            connectivity=self.connectivity)
        offsets = flat_offsets(view.grid, self.connectivity)
        path = [cell]
        while cell != view.goal:  # a value falls by at least one a move: at most values[start] moves
            step = least_value_step(legal, offsets, self.values, cell)
            if step is None or (len(path) > 1 and step[1] >= self.values[cell]):
                return None if len(path) == 1 else np.asarray(path, dtype=np.int64)
            cell = step[0]
            path.append(cell)
        return np.asarray(path, dtype=np.int64)


@dataclass(frozen=True, eq=False)
class FollowRounds(StatelessStrategy):
    """A fresh placement at every change of a schedule: the best option of the period, as the solver proved it.

    Attributes
    ----------
    solver : ScheduledPlacements
        The solved rounds (:class:`abstraction.grid_games.interdiction.ScheduledPlacements`).
    """

    solver: object

    def plan(self, view: StrategyView) -> np.ndarray | None:
        """The moves of period ``changes + 1`` (then wait), or None when the period is lost.

        Parameters
        ----------
        view : StrategyView
            The grid, the occupancy now, the robot's cell, the goal and the changes so far.

        Returns
        -------
        int64[k] or None
        """
        blocked, cell, changes = view.blocked, view.cell, view.changes
        arena = self.solver.arena
        placement = frozenset(np.flatnonzero(blocked & ~arena.static_blocked).tolist())
        value, path = self.solver.period(changes + 1, int(cell), placement)
        if value == float("inf"):
            return None
        return np.asarray(path(), dtype=np.int64)


@dataclass(frozen=True, eq=False)
class WaitThenDescend(StatelessStrategy):
    """Accumulating obstacles that can never cut the robot off: wait until the last change, then the shortest path.

    Attributes
    ----------
    changes : int
        The change after which no obstacle appears any more (the cap).
    corner_cutting : bool, optional
        Default: the grid's rule (:class:`abstraction.Grid`).
    connectivity : {"full", "axis"}
    """

    changes: int
    corner_cutting: bool | None = None
    connectivity: Connectivity = "full"

    def plan(self, view: StrategyView) -> np.ndarray | None:
        """Wait in place until ``changes`` changes have happened; then the shortest path (None if none).

        Parameters
        ----------
        view : StrategyView
            The grid, the occupancy now, the robot's cell, the goal and the changes so far.

        Returns
        -------
        int64[k] or None
        """
        cell, changes = view.cell, view.changes
        if changes < self.changes:
            return np.asarray([int(cell)], dtype=np.int64)
        return ReachThenDescend([], self.corner_cutting, self.connectivity).plan(view)


@dataclass(frozen=True, eq=False)
class TimedRoute(StatelessStrategy):
    """A route fixed in time (waits included) that no obstacle can block: play it, whatever happens.

    Attributes
    ----------
    route : tuple of int
        ``route[t]``: the robot's cell after t moves; the last is the goal
        (:func:`abstraction.grid_games.outrun.outrun_route`).
    change_times : tuple of int
        The steps after which the environment changes, up to the route's
        end (``change_times[i]``: after change i + 1).
    """

    route: tuple
    change_times: tuple

    def plan(self, view: StrategyView) -> np.ndarray | None:
        """The route's moves until the next change, or None when the robot is not where the route has it.

        Parameters
        ----------
        view : StrategyView
            The grid, the occupancy now, the robot's cell, the goal and the changes so far.

        Returns
        -------
        int64[k] or None
        """
        cell, changes = view.cell, view.changes
        end = len(self.route) - 1
        now = 0 if changes == 0 else (self.change_times[changes - 1] if changes <= len(self.change_times) else end)
        now = min(now, end)
        if int(cell) != self.route[now]:
            return None
        until = self.change_times[changes] if changes < len(self.change_times) else end
        return np.asarray(self.route[now: min(until, end) + 1], dtype=np.int64)

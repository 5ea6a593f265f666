"""Routes that moving obstacles cannot block in time, and waits that outlast them.

Two sufficient conditions for the robot to win against obstacles that move
within a game face (:class:`abstraction.EnvModel`, case 4's movers), both
exact when they hold and both cheap where the product game would not fit:

* :func:`outrun_route` -- after k environment changes a component can be
  in any value its successor relation reaches in k steps from its initial
  value, so its obstacles lie inside the union of those values'
  occupancies, ``reachable(k)``.  A route whose every move, made while k
  changes have happened, enters (and sweeps) only cells outside
  ``reachable(k)`` is free whatever the environment does.  The earliest
  such arrival is a breadth-first search over time in which the free cells
  only shrink, so each cell is reached once, at its earliest time, and
  only the newest cells expand.  The robot's own cell is never entered by
  an obstacle (movers keep off the covered path), so it may stay or leave
  from a cell that became reachable after it arrived.
* :func:`frozen_worst_distance` -- once the environment stands still for a
  long period (the paper's schedule: 120 moves after the change at step
  34), a robot that waited at the start sees the obstacles and walks the
  shortest path among them; the worst case over every value the
  components can reach by then bounds the walk.

Both are upper bounds on the minimax number of moves (the robot might do
better by reacting earlier), never claims about the real case beyond what
the face allows: the face over-approximates the simulator.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from abstraction.env_model import EnvModel
from abstraction.grid import Grid, corner_rule
from abstraction.moves import flat_offsets, legal_moves, legal_moves_batch, move_set
from abstraction.grid_games.mover_bits import pack_cells, shift_cells
from solvers import expand_ranges

__all__ = ["ReachableOccupancy", "FrozenBound", "outrun_route", "frozen_worst_distance"]


class ReachableOccupancy:
    """The cells an environment's obstacles may occupy after k changes, for growing k.

    Parameters
    ----------
    env : EnvModel
    never : bool[n_cells], optional
        Cells no obstacle ever occupies in the real case (the goal: movers
        keep off it), removed from every occupancy.

    Examples
    --------
    >>> from abstraction import EnvComponent
    >>> occ = np.eye(3, dtype=bool)                      # value v occupies cell v
    >>> comp = EnvComponent("walker", occ, np.zeros_like(occ), np.array([0, 2, 4, 5]), np.array([0, 1, 1, 2, 2]))
    >>> reach = ReachableOccupancy(EnvModel((comp,), (0,), 3))
    >>> [reach.occupancy(k).tolist() for k in range(3)]
    [[True, False, False], [True, True, False], [True, True, True]]
    """

    def __init__(self, env: EnvModel, never: np.ndarray | None = None) -> None:
        self.env = env
        self.never = None if never is None else np.asarray(never, dtype=bool)
        start = [np.zeros(comp.n_values, dtype=bool) for comp in env.components]
        for reached, init in zip(start, env.initial):
            reached[init] = True
        self._values: list[list[np.ndarray]] = [start]  # per k: per component, bool[n_values] reached
        self._cells: list[np.ndarray] = []

    def values(self, k: int) -> list[np.ndarray]:
        """Per component, bool[n_values]: the values reachable within ``k`` changes."""
        while len(self._values) <= k:
            last = self._values[-1]
            nxt = []
            for comp, reached in zip(self.env.components, last):
                grown = reached.copy()
                grown[comp.succ_indices[expand_ranges(comp.succ_indptr, np.flatnonzero(reached))[0]]] = True
                nxt.append(grown)
            self._values.append(nxt)
        return self._values[k]

    def occupancy(self, k: int) -> np.ndarray:
        """bool[n_cells]: every cell some obstacle may occupy after ``k`` changes."""
        while len(self._cells) <= k:
            j = len(self._cells)
            cells = np.zeros(self.env.n_cells, dtype=bool)
            for comp, reached in zip(self.env.components, self.values(j)):
                cells |= comp.occupancy[reached].any(axis=0)
            if self.never is not None:
                cells &= ~self.never
            self._cells.append(cells)
        return self._cells[k]

    def saturated(self, k: int) -> bool:
        """Nothing new is reachable after ``k`` changes (every later k gives the same)."""
        return all(np.array_equal(a, b) for a, b in zip(self.values(k), self.values(k + 1)))


def outrun_route(grid: Grid, static_blocked: np.ndarray, start: int, goal: int, reach: ReachableOccupancy,
                 changes_before: Callable[[int], int], *, corner_cutting: bool | None = None
                 ) -> list[int] | None:
    """The earliest route that no reachable obstacle can block (module docstring), or None.

    Parameters
    ----------
    grid : Grid
        The workspace's grid.
    static_blocked : bool[n_cells]
        Cells blocked by static obstacles.
    start, goal : int
        The robot's cell and the goal's (flat indices).
    reach : ReachableOccupancy
        The cells the movers can reach, by time.
    changes_before : callable
        ``changes_before(j)``: how many environment changes have happened
        when the robot makes its j-th move (j = 1, 2, ...); nondecreasing.
    corner_cutting : bool, optional
        Default: the grid's rule.

    Returns
    -------
    list of int or None
        ``route[t]`` is the robot's cell after t moves (repeats are waits),
        ``route[-1] == goal``; None when no such route exists.

    Examples
    --------
    >>> from abstraction import EnvComponent
    >>> grid = Grid([[0, 2.0], [0, 0.4]], 0.2)           # a corridor of 5 cells
    >>> occ = np.zeros((2, 5), dtype=bool); occ[1, 2] = True   # the door closes (cell 2) at the first change
    >>> door = EnvComponent("door", occ, np.zeros_like(occ), np.array([0, 2, 3]), np.array([0, 1, 1]))
    >>> reach = ReachableOccupancy(EnvModel((door,), (0,), 5))
    >>> outrun_route(grid, np.zeros(5, bool), 0, 4, reach, lambda j: 0 if j <= 3 else 1)   # 3 moves of grace
    [0, 1, 2, 3, 4]
    >>> outrun_route(grid, np.zeros(5, bool), 0, 4, reach, lambda j: 0 if j <= 1 else 1) is None
    True
    """
    n = grid.n_cells
    offsets = flat_offsets(grid)
    static_blocked = np.asarray(static_blocked, dtype=bool)
    if static_blocked[start] or static_blocked[goal]:
        return None
    arrival = np.full(n, -1, dtype=np.int64)
    parent = np.full(n, -1, dtype=np.int64)
    arrival[start] = 0
    frontier = np.array([start], dtype=np.int64)
    legal_at: dict[int, np.ndarray] = {}
    j = 0
    while frontier.size and arrival[goal] < 0:
        j += 1
        k = changes_before(j)
        key = k if not reach.saturated(k) else -1  # past saturation every k gives the same table
        if key not in legal_at:
            legal_at.clear()  # k only grows: older tables are never needed again
            blocked = static_blocked | reach.occupancy(k)
            # the source need not be free (the robot stands there; no obstacle enters its cell), only the
            # destination and the swept cells: exactly what legal_moves_batch checks
            legal_at[key] = legal_moves_batch(grid, blocked[None, :], corner_cutting=corner_cutting)[0]
        rows = legal_at[key][frontier]
        new_cells = []
        for m in range(1, offsets.shape[0]):
            src = frontier[rows[:, m]]
            if not src.size:
                continue
            dst = src + offsets[m]
            fresh = arrival[dst] < 0
            dst, src = dst[fresh], src[fresh]
            first = np.unique(dst, return_index=True)[1]
            dst, src = dst[first], src[first]
            arrival[dst] = j
            parent[dst] = src
            new_cells.append(dst)
        frontier = np.concatenate(new_cells) if new_cells else np.zeros(0, dtype=np.int64)
    if arrival[goal] < 0:
        return None
    chain = [int(goal)]
    while chain[-1] != start:
        chain.append(int(parent[chain[-1]]))
    chain.reverse()
    route = [int(start)]
    for cell in chain[1:]:
        route.extend([route[-1]] * int(arrival[cell] - 1 - (len(route) - 1)))  # wait until the move's time
        route.append(cell)
    return route


@dataclass(frozen=True)
class FrozenBound:
    """What :func:`frozen_worst_distance` found: the worst distance and how many environment states it covered."""

    distance: int
    states: int


def frozen_worst_distance(grid: Grid, static_blocked: np.ndarray, start: int, goal: int, reach: ReachableOccupancy,
                          k: int, *, max_states: int = 20_000_000, corner_cutting: bool | None = None
                          ) -> FrozenBound | None:
    """The longest shortest path from ``start`` over every joint value reachable in ``k`` changes, or None.

    None when some reachable value cuts ``start`` off the goal, or when
    there are more than ``max_states`` joint values (searched all at once,
    bit-parallel: :func:`worst_distance_over_joint`).

    Parameters
    ----------
    grid : Grid
        The workspace's grid.
    static_blocked : bool[n_cells]
        Cells blocked by static obstacles.
    start, goal : int
        The robot's cell and the goal's (flat indices).
    reach : ReachableOccupancy
        The cells the movers can reach, by time.
    k : int
        Changes the movers make (the joint values reachable within them).
    max_states : int
        The most states the computation may hold (a work bound).
    corner_cutting : bool, optional
        The new move rule (default: unchanged).

    Returns
    -------
    FrozenBound or None
    """
    per_comp = [np.flatnonzero(v) for v in reach.values(k)]
    states = int(np.prod([p.shape[0] for p in per_comp], dtype=object)) if per_comp else 1
    words = -(-grid.n_cells // 64)
    if states > max_states or states * words > _MAX_JOINT_WORDS:
        return None
    never = reach.never if reach.never is not None else np.zeros(grid.n_cells, dtype=bool)
    occupancies = [comp.occupancy[values] & ~never[None, :] for comp, values in zip(reach.env.components, per_comp)]
    worst = worst_distance_over_joint(grid, static_blocked, start, goal, occupancies, corner_cutting=corner_cutting)
    return None if worst < 0 else FrozenBound(distance=worst, states=states)


#: The largest joint set (values x words of cells) the bit-parallel search keeps (about 1 GiB a set).
_MAX_JOINT_WORDS = 1 << 27


def worst_distance_over_joint(grid: Grid, static_blocked: np.ndarray, start: int, goal: int, occupancies, *,
                              corner_cutting: bool | None = None) -> int:
    """The longest shortest path from ``start`` to ``goal`` over every joint value, all at once (-1: some cut off).

    A breadth-first search over bit rows: one row of cells per joint value
    (a value of each component, any combination), every row searched
    together; the start is never blocked (no obstacle enters the robot's
    cell).

    Parameters
    ----------
    grid : Grid
        The grid.
    static_blocked : bool[n_cells]
        Static obstacles.
    start, goal : int
        Flat cells.
    occupancies : sequence of bool[n_values_i, n_cells]
        Each component's cells per value.
    corner_cutting : bool, optional
        Default: the grid's rule.

    Returns
    -------
    int

    Examples
    --------
    >>> from abstraction import Grid
    >>> grid = Grid([[0, 1.2], [0, 0.4]], 0.2)                     # 3 x 1
    >>> worst_distance_over_joint(grid, np.zeros(3, bool), 0, 2, [np.array([[0, 0, 0], [0, 1, 0]], bool)])
    -1
    """
    corner_cutting = corner_rule(grid, corner_cutting)
    ms = move_set(grid.ndim)
    offsets = ms.offsets @ grid.strides
    static_legal = legal_moves(grid, static_blocked, corner_cutting=corner_cutting)
    ok_move = [pack_cells(static_legal[:, m]) for m in range(ms.n_moves)]
    shape = tuple(o.shape[0] for o in occupancies)
    words = ok_move[0].shape[0]
    blocked = np.zeros(shape + (words,), dtype=np.uint64)
    for i, occ in enumerate(occupancies):
        view = [1] * len(shape) + [words]
        view[i] = shape[i]
        blocked = blocked | pack_cells(occ).reshape(view)
    free = ~blocked & pack_cells(~np.asarray(static_blocked, dtype=bool)[None, :])[0]
    start_bit = pack_cells(np.eye(1, grid.n_cells, start, dtype=bool))[0]
    free |= start_bit
    reached = np.broadcast_to(start_bit, free.shape).copy()
    word, bit = divmod(goal, 64)
    d = 0
    while True:
        done = (reached[..., word] >> np.uint64(bit)) & np.uint64(1)
        if done.all():
            return d
        grown = reached.copy()
        for m in range(1, ms.n_moves):
            got = shift_cells(reached & ok_move[m], -int(offsets[m])) & free
            for sub in ([] if corner_cutting else ms.sweeps[m]):
                got &= shift_cells(free, int(offsets[sub]) - int(offsets[m]))
            grown |= got
        if np.array_equal(grown, reached):
            return -1
        reached, d = grown, d + 1

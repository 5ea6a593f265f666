"""Routes chosen on the way: outrun each mover from where it is seen, one mover after the other.

A sufficient condition for the robot to win against movers that are each
confined to their own region (case 4's faces, :class:`abstraction.EnvModel`
with one component per mover), where the product game does not fit and no
single route outruns them from their start (:func:`abstraction.grid_games.outrun.outrun_route`):

* the robot walks a *prefix* from the start to a decision cell d_1 that no
  mover can ever cover;
* at d_i it sees mover i's value a (its anchor) and takes a route chosen for
  a, from d_i to the next decision cell d_(i+1) (the goal after the last);
  the route never enters a cell that another mover could ever cover, and
  against mover i it is safe: before its j-th move mover i has changed at
  most j - 1 times since a (one change per move at most, the fastest any
  period allows), so it covers only cells whose *arrival time* from a,
  the fewest changes after which a value covering the cell is reachable
  from a, is below j.  A move is safe when every cell it enters or sweeps
  has arrival time at least j.
* a route for every value a of mover i (not only the reachable ones), so
  the robot may arrive at d_i at any time, after any wait.

Then no play of the face blocks the robot, whatever the movers do, and it
reaches the goal within ``prefix + sum over i of the longest route`` moves
(an upper bound: waits at a decision cell until the period's end add at
most T - 1 each).  Arrival times come from one breadth-first search over
each mover's successor relation for all its cells at once (bit rows), and
the candidate routes through mover i's cells from four breadth-first
searches per decision cell.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from abstraction.grid_games.cell_strategies import descend_first
from abstraction.errors import MemoryCeilingExceeded
from abstraction.strategy import StrategyView
from abstraction.env_model import EnvComponent, EnvModel
from abstraction.grid import Grid
from abstraction.moves import flat_offsets, legal_moves, move_set
from abstraction.search import grid_distances

__all__ = ["DecisionPhase", "GapRoutes", "LegFollower", "LegRun", "ObservedRoutes", "gap_routes", "gap_routes_bytes", "arrival_times"]

#: Decision cells tried per mover (the nearest to its region's centre first).
_CANDIDATES = 6


@dataclass(frozen=True, eq=False)
class DecisionPhase:
    """At ``cell``, seeing component ``component`` in value v, the robot takes ``routes[choice[v]]``.

    Attributes
    ----------
    component : int
    cell : int
    routes : tuple of tuple of int
        Each from ``cell`` to the next decision cell (or the goal).
    choice : int64[n_values]
    """

    component: int
    cell: int
    routes: tuple
    choice: np.ndarray

    @property
    def longest(self) -> int:
        """Moves of the longest route any value may get."""
        return max(len(self.routes[c]) - 1 for c in set(self.choice.tolist()))


@dataclass(frozen=True, eq=False)
class GapRoutes:
    """The prefix and the decision phases of :func:`gap_routes`, with the bound on the moves."""

    prefix: tuple
    phases: tuple
    bound: int


def arrival_times(comp: EnvComponent, cells: np.ndarray) -> np.ndarray:
    """int32[n_values, len(cells)]: the fewest changes after which a value covering each cell is reachable.

    A breadth-first search over the component's successor relation for
    every cell at once: each value keeps a bit row over the cells ("a value
    covering it is reachable within k changes"), and one step ORs the rows
    of its successors (a gather and a segmented OR), so a step costs the
    successor pairs times the row's words.

    Parameters
    ----------
    comp : EnvComponent
        One component of the environment's state.
    cells : int64[k]
        Cells some value of ``comp`` covers.

    Returns
    -------
    int32[n_values, k]
        A large number where no reachable value covers the cell.

    Examples
    --------
    >>> occ = np.eye(3, dtype=bool)                         # value v covers cell v; 0 -> 1 -> 2, each may stay
    >>> comp = EnvComponent("walker", occ, np.zeros_like(occ), np.array([0, 2, 4, 5]), np.array([0, 1, 1, 2, 2]))
    >>> arrival_times(comp, np.arange(3))[0].tolist()
    [0, 1, 2]
    """
    n, k = comp.n_values, cells.shape[0]
    far = np.iinfo(np.int32).max // 2
    cover = comp.occupancy[:, cells]
    times = np.where(cover, 0, far).astype(np.int32)
    words = max(1, (k + 63) // 64)
    padded = np.zeros((n, words * 64), dtype=bool)
    padded[:, :k] = cover
    reached = np.packbits(padded, axis=1, bitorder="little").view(np.uint64)   # (values, words)
    has = np.diff(comp.succ_indptr) > 0
    starts = comp.succ_indptr[:-1][has]
    for step in range(1, n + 1):
        grown = reached.copy()
        grown[has] |= np.bitwise_or.reduceat(reached[comp.succ_indices], starts, axis=0)
        new = grown & ~reached
        if not new.any():
            break
        bits = np.unpackbits(new.view(np.uint8), axis=1, bitorder="little")[:, :k].astype(bool)
        times[bits] = step
        reached = grown
    return times


def gap_routes_bytes(env: EnvModel) -> int:
    """An upper bound on the peak memory of :func:`gap_routes` on ``env``: its largest arrival-time tables.

    Parameters
    ----------
    env : EnvModel
        The environment's game face (its states and moves).

    Returns
    -------
    int
        Per mover, the arrival times over its cells and the search's bit
        rows, for the largest mover, with the grid-sized work arrays.
    """
    worst = 0
    for comp in env.components:
        cells = int(comp.occupancy.any(axis=0).sum())
        # the arrival times (int32), a step's bit rows and their unpacked bits, the routes' safety rows
        worst = max(worst, comp.n_values * cells * 4 + 3 * comp.n_values * cells + 2 * comp.succ_indices.shape[0]
                    * ((cells + 63) // 64) * 8 + comp.n_values * 4096)
    return int(1.25 * worst) + 64 * env.n_cells * 8


def gap_routes(grid: Grid, static_blocked: np.ndarray, start: int, goal: int, env: EnvModel, *,
               corner_cutting: bool | None = None, max_bytes: int | None = None) -> GapRoutes | None:
    """Routes chosen at decision cells, one mover after the other (the module docstring), or None.

    Parameters
    ----------
    grid : Grid
        The workspace's grid.
    static_blocked : bool[n_cells]
        Cells blocked by static obstacles.
    start, goal : int
        The robot's cell and the goal's (flat indices).
    env : EnvModel
        One component per mover.
    corner_cutting : bool, optional
        The new move rule (default: unchanged).
    max_bytes : int, optional
        Memory ceiling of its tables (:func:`gap_routes_bytes`), checked
        before anything large is allocated.

    Returns
    -------
    GapRoutes or None
        None when the movers' cells cannot be met one at a time, or some
        value of some mover leaves no safe route.

    Raises
    ------
    MemoryCeilingExceeded
        Before its tables are allocated, when they would not fit in ``max_bytes``.
    """
    if max_bytes is not None and gap_routes_bytes(env) > max_bytes:
        raise MemoryCeilingExceeded("gap-routes", gap_routes_bytes(env), max_bytes)
    n = grid.n_cells
    comps = env.components
    coverable = [c.occupancy.any(axis=0) for c in comps]
    anywhere = np.logical_or.reduce(coverable) if comps else np.zeros(n, dtype=bool)
    if anywhere[start] or anywhere[goal]:
        return None
    from_start = grid_distances(grid, static_blocked, start, corner_cutting=corner_cutting)
    order = sorted(range(len(comps)), key=lambda i: _nearest(from_start, coverable[i]))
    if any(_nearest(from_start, coverable[i]) < 0 for i in order):
        return None
    offsets = flat_offsets(grid)
    sweeps = move_set(grid.ndim).sweeps
    # a quick pass first (components only): for every mover, decision cells joined to the next one's (the
    # goal after the last) without entering another mover's cells; the start joined to the first's
    candidates: dict[int, list[int]] = {}
    targets = np.array([goal])
    for i in reversed(order):
        label = _components(grid, static_blocked | (anywhere & ~coverable[i]), corner_cutting)
        near = _decision_cells(grid, static_blocked, anywhere, coverable[i])
        candidates[i] = [d for d in near if label[d] in set(label[targets].tolist())]
        if not candidates[i]:
            return None
        targets = np.array(candidates[i])
    label = _components(grid, static_blocked | anywhere, corner_cutting)
    if label[start] not in set(label[targets].tolist()):
        return None
    phases: list[DecisionPhase] = []
    target = goal
    for i in reversed(order):  # the last mover's routes end at the goal, each earlier one's at the next cell
        blocked = static_blocked | (anywhere & ~coverable[i])
        phase = None
        cells = np.flatnonzero(coverable[i] & ~static_blocked)
        times = arrival_times(comps[i], cells)
        column = np.full(n, -1, dtype=np.int64)
        column[cells] = np.arange(cells.shape[0])
        joined = grid_distances(grid, blocked, target, corner_cutting=corner_cutting) >= 0
        for d in [d for d in candidates[i] if joined[d]][:_CANDIDATES]:
            phase = _phase(grid, blocked, d, target, i, cells, times, column, offsets, sweeps, corner_cutting)
            if phase is not None:
                break
        if phase is None:
            return None
        phases.append(phase)
        target = phase.cell
    legal = legal_moves(grid, static_blocked | anywhere, corner_cutting=corner_cutting)
    to_first = grid_distances(grid, static_blocked | anywhere, target, corner_cutting=corner_cutting)
    if to_first[start] < 0:
        return None
    prefix = tuple(descend_first(legal, offsets, to_first, start))
    phases.reverse()
    return GapRoutes(prefix=prefix, phases=tuple(phases),
                     bound=len(prefix) - 1 + sum(p.longest for p in phases))


def _nearest(dist: np.ndarray, mask: np.ndarray) -> int:
    reach = dist[mask]
    reach = reach[reach >= 0]
    return int(reach.min()) if reach.size else -1


def _decision_cells(grid: Grid, static_blocked: np.ndarray, anywhere: np.ndarray, mine: np.ndarray) -> list[int]:
    """Free cells no mover covers, next to mover ``mine``'s cells, nearest to their centre first."""
    free = ~static_blocked & ~anywhere
    near = np.zeros(grid.n_cells, dtype=bool)
    legal = legal_moves(grid, static_blocked, corner_cutting=True)
    offsets = flat_offsets(grid)
    src, move = np.nonzero(legal[:, 1:] & mine[:, None])
    near[src + offsets[1:][move]] = True
    cand = np.flatnonzero(near & free)
    if not cand.size:
        return []
    centre = grid.unravel(np.flatnonzero(mine)).mean(axis=0)
    d2 = ((grid.unravel(cand) - centre) ** 2).sum(axis=1)
    return cand[np.argsort(d2, kind="stable")].tolist()


def _components(grid: Grid, blocked: np.ndarray, corner_cutting) -> np.ndarray:
    """int[n_cells]: the connected component of every cell under the robot's moves (-1 for blocked cells)."""
    legal = legal_moves(grid, blocked, corner_cutting=corner_cutting)[:, 1:]
    src, move = np.nonzero(legal)
    dst = src + flat_offsets(grid)[1:][move]
    graph = sp.csr_matrix((np.ones(src.shape[0], dtype=np.int8), (src, dst)), shape=(grid.n_cells,) * 2)
    label = connected_components(graph, directed=False)[1]
    return np.where(blocked, -1, label)


def _phase(grid: Grid, blocked: np.ndarray, d: int, target: int, component: int, cells: np.ndarray,
           times: np.ndarray, column: np.ndarray, offsets: np.ndarray, sweeps, corner_cutting) -> DecisionPhase | None:
    """Routes from ``d`` through each of the mover's cells to ``target``; a safe one for every value, or None."""
    legal = legal_moves(grid, blocked, corner_cutting=corner_cutting)
    from_d = grid_distances(grid, blocked, d, corner_cutting=corner_cutting)
    to_target = grid_distances(grid, blocked, target, corner_cutting=corner_cutting)
    through = cells[(from_d[cells] >= 0) & (to_target[cells] >= 0)]
    if not through.size:
        return None
    # the same, keeping off the mover's cells: to come up to a cell of the gap from outside, and leave it so
    mine = np.zeros(grid.n_cells, dtype=bool)
    mine[cells] = True
    outside = legal_moves(grid, blocked | mine, corner_cutting=corner_cutting)
    from_d_out = grid_distances(grid, blocked | mine, d, corner_cutting=corner_cutting)
    to_target_out = grid_distances(grid, blocked | mine, target, corner_cutting=corner_cutting)
    n_values = times.shape[0]
    best_len = np.full(n_values, np.iinfo(np.int64).max)
    choice = np.full(n_values, -1, dtype=np.int64)
    routes: list[tuple] = []
    seen: dict[tuple, int] = {}
    for route in _candidate_routes(through[np.argsort(from_d[through] + to_target[through], kind="stable")],
                                   legal, outside, offsets, from_d, to_target, from_d_out, to_target_out):
        if route in seen or len(set(route)) < len(route):  # a route visits each cell once (the player finds
            continue                                       # the robot on it by its cell)
        safe = _safe(route, legal, times, column, offsets, sweeps)
        better = safe & (len(route) - 1 < best_len)
        if better.any():
            seen[route] = len(routes)
            routes.append(route)
            choice[better] = seen[route]
            best_len[better] = len(route) - 1
    if (choice < 0).any():
        return None
    used = sorted(set(choice.tolist()))
    renumber = {old: new for new, old in enumerate(used)}
    return DecisionPhase(component=component, cell=int(d), routes=tuple(routes[k] for k in used),
                         choice=np.array([renumber[c] for c in choice.tolist()], dtype=np.int64))


def _candidate_routes(through: np.ndarray, legal: np.ndarray, outside: np.ndarray, offsets: np.ndarray,
                      from_d: np.ndarray, to_target: np.ndarray, from_d_out: np.ndarray, to_target_out: np.ndarray):
    """Routes from the decision cell to the target through each cell g of the gap, three ways.

    The shortest through g; the shortest that comes up to g from outside the
    mover's cells (to the neighbour of g nearest the decision cell among
    those cells) and then goes on shortest; and one that also leaves g to
    the neighbour outside nearest the target.
    """
    n = from_d.shape[0]
    for g in through.tolist():
        yield tuple(descend_first(legal, offsets, from_d, g)[::-1] + descend_first(legal, offsets, to_target, g)[1:])
        nbrs = g + offsets[1:]
        ok = legal[g, 1:] & (nbrs >= 0) & (nbrs < n)
        nbrs = nbrs[ok]
        before = nbrs[from_d_out[nbrs] >= 0]
        if not before.size:
            continue
        n_in = int(before[np.argmin(from_d_out[before])])
        come = descend_first(outside, offsets, from_d_out, n_in)[::-1] + [g]
        yield tuple(come + descend_first(legal, offsets, to_target, g)[1:])
        after = nbrs[to_target_out[nbrs] >= 0]
        if after.size:
            n_out = int(after[np.argmin(to_target_out[after])])
            yield tuple(come + descend_first(outside, offsets, to_target_out, n_out))


def _safe(route: tuple, legal: np.ndarray, times: np.ndarray, column: np.ndarray, offsets: np.ndarray,
          sweeps) -> np.ndarray:
    """bool[n_values]: the route's j-th move enters and sweeps only cells of arrival time >= j from the value."""
    path = np.asarray(route, dtype=np.int64)
    if path.shape[0] < 2:
        return np.ones(times.shape[0], dtype=bool)
    steps = path[1:] - path[:-1]
    # the legal move of each step (two moves may share a flat offset along an axis one cell long)
    move_of = np.argmax((offsets[None, :] == steps[:, None]) & legal[path[:-1]], axis=1)
    touched, when = [path[1:]], [np.arange(1, path.shape[0])]
    for j, m in enumerate(move_of.tolist(), start=1):
        if sweeps[m]:
            touched.append(path[j - 1] + offsets[list(sweeps[m])])
            when.append(np.full(len(sweeps[m]), j))
    touched, when = np.concatenate(touched), np.concatenate(when)
    col = column[touched]
    mine = col >= 0
    if not mine.any():
        return np.ones(times.shape[0], dtype=bool)
    return (times[:, col[mine]] >= when[mine][None, :]).all(axis=1)


class LegFollower:
    """A structural strategy that sees the movers: it follows a route, and at its end takes the next leg.

    Its view's observation is each component's value on the face
    ``self.env`` (:class:`abstraction.strategy.StrategyView`); a run
    (:meth:`new_run`) remembers the current route and leg.  Each plan is
    the rest of the current route; at its end (a decision cell)
    :meth:`next_leg` chooses the next route from what the movers do then.
    Subclasses give :meth:`next_leg` (and a ``routes`` with its ``prefix``).
    """

    def new_run(self) -> "LegRun":
        """A fresh run: no route taken yet.

        Returns
        -------
        LegRun
        """
        return LegRun(self)

    def first_route(self) -> tuple:
        """The route from the start to the first decision cell: ``self.routes.prefix``.

        Returns
        -------
        tuple of int
        """
        return self.routes.prefix

    def next_leg(self, leg: int, cell: int, values: np.ndarray) -> tuple | None:
        """The route of leg ``leg`` (0 after the first route) from ``cell``, for the movers' ``values``.

        Parameters
        ----------
        leg : int
            Legs taken so far after the first route.
        cell : int
            The decision cell the robot is on.
        values : int64[n_components]
            The movers' values on the face now.

        Returns
        -------
        tuple of int or None
            ``()`` when there is no further leg (the route ends at the
            goal); None when ``cell`` is not where the leg starts.

        Raises
        ------
        NotImplementedError
            In the base class.
        """
        raise NotImplementedError


class LegRun:
    """One run of a :class:`LegFollower`: the current route, where on it, and the leg.

    Parameters
    ----------
    follower : LegFollower
        The strategy.
    """

    def __init__(self, follower: LegFollower) -> None:
        self.follower = follower
        self.route: tuple | None = None
        self.at = 0
        self.leg = 0

    def plan(self, view: StrategyView) -> np.ndarray | None:
        """The moves of the current route from the robot's cell on, or None when the robot is not on it.

        Parameters
        ----------
        view : StrategyView
            Its observation: the movers' values on the follower's face.

        Returns
        -------
        int64[k] or None
        """
        values = view.observation
        if values is None:
            return None
        cell = int(view.cell)
        if self.route is None:
            first = self.follower.first_route()
            if cell != first[0]:
                return None
            self.route, self.at, self.leg = first, 0, 0
        route, at = self.route, self.at
        if cell not in route[at:]:
            return None
        at = route.index(cell, at)
        if at == len(route) - 1:
            nxt = self.follower.next_leg(self.leg, cell, values)
            if nxt is None:
                return None
            if nxt:
                route, at = nxt, 0
                self.leg += 1
        self.route, self.at = route, at
        return np.asarray(route[at:], dtype=np.int64)


@dataclass(frozen=True, eq=False)
class ObservedRoutes(LegFollower):
    """Play :class:`GapRoutes`: the prefix, then at each decision cell the route for the mover's value.

    Attributes
    ----------
    routes : GapRoutes
    env : EnvModel
        The face whose values the choices are for.
    """

    routes: GapRoutes
    env: EnvModel

    def next_leg(self, leg: int, cell: int, values: np.ndarray) -> tuple | None:
        """At decision cell ``leg``, the route chosen for its mover's value.

        Parameters
        ----------
        leg : int
            Which leg of the route.
        cell : int
            A flat cell index.
        values : int64[n_components]
            One value per component.

        Returns
        -------
        tuple of int or None
        """
        if leg >= len(self.routes.phases):
            return ()
        phase = self.routes.phases[leg]
        if cell != phase.cell:
            return None
        return phase.routes[int(phase.choice[int(values[phase.component])])]

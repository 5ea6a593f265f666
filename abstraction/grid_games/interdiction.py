"""Obstacle placement as interdiction on the grid: exact structural game solvers.

In the cases whose obstacles *appear* (DESIGN.md, cases 1 and 2a), the
environment's move is a placement P of at most ``count`` cells of a set of
*cuttable* cells (the region R, less the start, the goal and the agent's
cell), and between changes the world is static.  Two questions then have
exact answers on the grid itself, without the product game:

* :meth:`CellArena.most_vital` -- the largest distance to the goal that a
  placement can force from a cell ("most vital nodes" of a shortest path;
  infinite when a placement cuts the cell off).  Exact by branching: a
  placement that lengthens the current shortest path must take one of the
  cells whose blocking breaks it (its cells and, under the corner rule,
  the cells its diagonals sweep), so depth ``count`` over those cells
  covers every optimal placement (Ball, Golden, Vohra, Oper. Res. Lett. 8,
  1989, for the k most vital arcs).
* :func:`separating_cut` -- the fewest cells of an eligible set that cut a
  cell off the goal (a minimum vertex cut, by max-flow); the accumulating
  cases' counterexample when the environment can finish it before the
  robot gets there.
* :func:`period_one_values` -- the minimax number of agent moves of the
  game "the environment re-places its obstacles before every agent move"
  (case 2a with T = 1), for every cell at once: a Dijkstra-like sweep in
  which a cell joins level k when no placement around it kills every move
  into level k - 1.  Placements act on a cell only through its 3^n - 1
  neighbour slots, so every slot subset of size <= ``count`` and the moves
  it kills are tabulated once, the same for every cell.

Distances count agent moves ("stay" is a move; obstacles never take the
agent's cell).  Everything is vectorised over cells; the loops run over
BFS layers, value levels and branching nodes (at most ``count`` deep).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from abstraction.grid import Grid, corner_rule
from abstraction.moves import Connectivity, flat_offsets, legal_moves, move_set
from abstraction.search import grid_distances

__all__ = ["CellArena", "ScheduledPlacements", "SearchBudgetExceeded", "disjoint_walks", "period_one_values",
           "separating_cut",
           "UNREACHABLE", "INFINITE", "DEFAULT_SEARCH_BUDGET"]

#: Distance label of a cell the goal cannot be reached from.
UNREACHABLE = -1
#: Value of a position the planner cannot win from (Python-level arithmetic).
INFINITE = math.inf
#: Placements a search may evaluate before it gives up (each is one BFS).
DEFAULT_SEARCH_BUDGET = 200_000


class SearchBudgetExceeded(RuntimeError):
    """A structural search evaluated more placements than its budget allows (the answer is then unknown)."""


def _spend(counter: list, budget: int, seconds: float | None) -> None:
    """Count one evaluation; stop the search past ``budget`` of them (or ``seconds``, only when asked for)."""
    import time

    if counter[0] == 0:
        counter.append(time.perf_counter())
    counter[0] += 1
    if counter[0] > budget:
        raise SearchBudgetExceeded(f"the placement search passed its budget of {budget:,} evaluations")
    if seconds is not None and counter[0] % 64 == 0 and time.perf_counter() - counter[1] > seconds:
        raise SearchBudgetExceeded(f"the placement search passed the time limit of {seconds:g} s that was asked "
                                   f"for ({counter[0]:,} evaluations)")


@dataclass(eq=False)
class CellArena:
    """The grid, its static obstacles, the goal and where obstacles may appear.

    Attributes
    ----------
    grid : Grid
    static_blocked : bool[n_cells]
    goal : int
        Flat goal cell.
    cuttable : bool[n_cells]
        Cells a placement may take (start, goal and static cells excluded by
        the caller).
    corner_cutting : bool, optional
        Default: the grid's rule (:class:`abstraction.Grid`).
    connectivity : {"full", "axis"}

    budget : int
        Placements all searches on this arena may evaluate together
        (:class:`SearchBudgetExceeded` past it): counted, so the same on
        every machine.
    seconds : float or None
        Wall seconds they may take together, only when asked for (None:
        no clock).

    Examples
    --------
    A 5 x 1 corridor, one cuttable cell in the middle: one obstacle cuts it.

    >>> grid = Grid([[0, 2.0], [0, 0.4]], 0.2)
    >>> cut = np.zeros(5, bool); cut[2] = True
    >>> arena = CellArena(grid, np.zeros(5, bool), 4, cut)
    >>> arena.most_vital(0, 1)
    (inf, frozenset({2}))
    """

    grid: Grid
    static_blocked: np.ndarray
    goal: int
    cuttable: np.ndarray
    corner_cutting: bool | None = None
    connectivity: Connectivity = "full"
    budget: int = DEFAULT_SEARCH_BUDGET
    seconds: float | None = None
    _cache: dict = field(default_factory=dict, repr=False)
    _spent: list = field(default_factory=lambda: [0], repr=False)

    def __post_init__(self) -> None:
        self.corner_cutting = corner_rule(self.grid, self.corner_cutting)

    @property
    def spent(self) -> int:
        """Placements evaluated so far by every search on this arena."""
        return int(self._spent[0])

    @cached_property
    def offsets(self) -> np.ndarray:
        """Flat offset of every move (row 0: stay)."""
        return flat_offsets(self.grid, self.connectivity)

    @cached_property
    def sweeps(self) -> tuple[tuple[int, ...], ...]:
        """For each move, the moves whose destinations it sweeps (corner rule)."""
        ms = move_set(self.grid.ndim, self.connectivity)
        return tuple(() for _ in ms.sweeps) if self.corner_cutting else ms.sweeps

    def blocked(self, placement: frozenset) -> np.ndarray:
        """Static obstacles plus the placement.

        Parameters
        ----------
        placement : frozenset of int
            The cells the environment has placed.

        Returns
        -------
        bool[n_cells]
        """
        b = self.static_blocked.copy()
        if placement:
            b[np.fromiter(placement, dtype=np.int64)] = True
        return b

    def legal(self, placement: frozenset) -> np.ndarray:
        """The legal moves with the placement in place (cached).

        Parameters
        ----------
        placement : frozenset of int
            The cells the environment has placed.

        Returns
        -------
        bool[n_cells, n_moves]
        """
        key = ("legal", placement)
        if key not in self._cache:
            if len(self._cache) > 4096:
                self._cache.clear()
            self._cache[key] = legal_moves(self.grid, self.blocked(placement), corner_cutting=self.corner_cutting,
                                           connectivity=self.connectivity)
        return self._cache[key]

    def distances(self, placement: frozenset, source: int | None = None) -> np.ndarray:
        """BFS moves to ``source`` with the placement in place (cached).

        Parameters
        ----------
        placement : frozenset of int
            The cells the environment has placed.
        source : int, optional
            Flat cell (default: the goal).

        Returns
        -------
        int32[n_cells]
            -1 where unreachable.
        """
        source = self.goal if source is None else int(source)
        key = ("dist", placement, source)
        if key not in self._cache:
            if len(self._cache) > 8192:
                self._cache.clear()
            self._cache[key] = grid_distances(self.grid, self.blocked(placement), source,
                                              corner_cutting=self.corner_cutting, connectivity=self.connectivity)
        return self._cache[key]

    @cached_property
    def _inside(self) -> np.ndarray:
        """bool[n_cells, n_moves]: the move stays inside X."""
        return legal_moves(self.grid, np.zeros(self.grid.n_cells, dtype=bool), corner_cutting=True,
                           connectivity=self.connectivity)

    @cached_property
    def _sweep_matrix(self) -> np.ndarray:
        """bool[n_moves, n_moves]: move m sweeps the destination of move s."""
        n_moves = self.offsets.shape[0]
        out = np.zeros((n_moves, n_moves), dtype=bool)
        for m, subs in enumerate(self.sweeps):
            out[m, list(subs)] = True
        return out

    def moves_from(self, cell: int, blocked: np.ndarray) -> np.ndarray:
        """The legal moves from one cell (stay included).

        Parameters
        ----------
        cell : int
            A flat cell index.
        blocked : bool[n_cells]
            Cells the robot may not enter (static and dynamic obstacles).

        Returns
        -------
        bool[n_moves]
        """
        inside = self._inside[cell]
        dest = np.where(inside, cell + self.offsets, cell)
        ok = inside & ~blocked[dest]
        return ok & ~(self._sweep_matrix & ~ok[None, :]).any(axis=1)

    def path(self, placement: frozenset, source: int, dist: np.ndarray) -> list[int]:
        """A shortest path from ``source`` down the labels ``dist`` (to their source).

        Among the equally short next cells, it prefers the move whose
        blocking needs the fewest cuttable cells (so the branching of
        :meth:`most_vital` stays narrow).

        Parameters
        ----------
        placement : frozenset of int
            The cells the environment has placed.
        source : int
            Where the path starts.
        dist : int array
            BFS distances to the path's end (:meth:`distances`).

        Returns
        -------
        list of int
        """
        blocked = self.blocked(placement)
        out = [int(source)]
        cell = int(source)
        sweep = self._sweep_matrix.astype(np.int64)
        while dist[cell] > 0:
            ok = self.moves_from(cell, blocked)
            ok[0] = False
            dest = np.where(ok, cell + self.offsets, cell)
            ok &= dist[dest] == dist[cell] - 1
            cut = self.cuttable[dest].astype(np.int64)
            weight = np.where(ok, cut + sweep @ cut, np.iinfo(np.int64).max)
            cell = int(dest[int(np.argmin(weight))])
            out.append(cell)
        return out

    def _move_killers(self, cell: int, move: int) -> list[int]:
        """Cuttable cells whose blocking makes the move illegal (its destination and swept cells)."""
        cells = [cell + int(self.offsets[move])] + [cell + int(self.offsets[s]) for s in self.sweeps[move]]
        return [c for c in cells if self.cuttable[c]]

    def killers_of_moves(self, cell: int, moves) -> list[int]:
        """Cuttable cells whose blocking makes any of ``moves`` from ``cell`` illegal.

        Parameters
        ----------
        cell : int
            A flat cell index.
        moves : iterable of int
            Move ids, legal from ``cell``.

        Returns
        -------
        list of int
        """
        return [c for m in moves for c in self._move_killers(int(cell), int(m))]

    def killers(self, path: list[int]) -> list[int]:
        """Cuttable cells whose blocking breaks the path (in path order, distinct).

        Parameters
        ----------
        path : list of int
            Consecutive cells, each a legal move from the one before.

        Returns
        -------
        list of int
        """
        out: dict[int, None] = {}
        if len(path) < 2:
            return []
        coords = self.grid.unravel(np.asarray(path, dtype=np.int64))
        steps = coords[1:] - coords[:-1]  # flat offsets can coincide on thin grids: use the index offsets
        for a, step in zip(path[:-1], steps):
            if not step.any():
                continue
            move = self._move_of[tuple(int(x) for x in step)]
            for c in self._move_killers(a, move):
                out[c] = None
        return list(out)

    @cached_property
    def _move_of(self) -> dict[tuple[int, ...], int]:
        """Move id of every index offset."""
        ms = move_set(self.grid.ndim, self.connectivity)
        return {tuple(int(x) for x in off): m for m, off in enumerate(ms.offsets)}

    def most_vital(self, source: int, budget: int, *, base: frozenset = frozenset(), exclude=(),
                   cutoff: float = INFINITE) -> tuple[float, frozenset]:
        """The largest distance from ``source`` to the goal that a placement can force.

        Parameters
        ----------
        source : int
            Flat cell (the agent's, at the change).
        budget : int
            Cells the placement may add to ``base``.
        base : frozenset of int
            Cells already placed.
        exclude : iterable of int
            Cells the placement may not take (the agent's cell).
        cutoff : float
            Stop as soon as the value reaches it (the caller only needs to
            know that it does): the result is then a lower bound >= cutoff.

        Returns
        -------
        value : float
            Moves (``inf`` when a placement cuts ``source`` off the goal);
            exact when below ``cutoff``.
        placement : frozenset of int
            A placement that forces it.

        Raises
        ------
        SearchBudgetExceeded
            Past the arena's budget of evaluations or seconds.
        """
        exclude = set(int(c) for c in exclude)
        best = [-1.0, base]
        seen: set[frozenset] = {base}

        def value_of(p: frozenset) -> float:
            _spend(self._spent, self.budget, self.seconds)
            d = int(self.distances(p)[source])
            return INFINITE if d < 0 else float(d)

        def search(p: frozenset, left: int) -> None:
            v = value_of(p)
            if v > best[0]:
                best[0], best[1] = v, p
            if v >= cutoff or v == INFINITE or left == 0:
                return
            for z in self.killers(self.path(p, source, self.distances(p))):
                if z in p or z in exclude:
                    continue
                q = p | {z}
                if q in seen:
                    continue
                seen.add(q)
                search(q, left - 1)
                if best[0] >= cutoff or best[0] == INFINITE:
                    return

        search(base, budget)
        return best[0], best[1]


def separating_cut(grid: Grid, static_blocked: np.ndarray, source: int, target: int, eligible: np.ndarray, *,
                   corner_cutting: bool | None = None, connectivity: Connectivity = "full") -> np.ndarray | None:
    """A minimum set of ``eligible`` cells whose blocking cuts ``source`` off ``target``.

    Parameters
    ----------
    grid : Grid
        The workspace's grid.
    static_blocked : bool[n_cells]
        Cells blocked by static obstacles.
    source, target : int
        Flat cells (never in the cut).
    eligible : bool[n_cells]
        Cells the cut may take.
    corner_cutting : bool, optional
        Default: the grid's rule (:class:`abstraction.Grid`).
        With the corner rule (False) a diagonal needs its swept cells free,
        so the axis moves alone decide whether a cut separates (every legal
        diagonal is also an axis path through cells it needs free): the
        flow runs on the axis graph, and its cuts are exact for the full
        move set.  With corner cutting the flow runs on every move.
    connectivity : {"full", "axis"}
        Moves: to every neighbour (diagonals included), or along the axes only.

    Returns
    -------
    int64[k] or None
        The cut's cells, or None when no cut of eligible cells exists
        (``source`` and ``target`` joined through ineligible cells).

    Notes
    -----
    Node splitting (cell in -> cell out, capacity 1 for an eligible cell,
    unbounded otherwise) and :func:`scipy.sparse.csgraph.maximum_flow`;
    the cut is the set of cells whose in-node the residual graph reaches
    from the source and whose out-node it does not.

    Examples
    --------
    >>> grid = Grid([[0, 2.0], [0, 0.4]], 0.2)                      # a 5 x 1 corridor
    >>> separating_cut(grid, np.zeros(5, bool), 0, 4, np.ones(5, bool)).tolist()
    [1]
    """
    from scipy.sparse.csgraph import breadth_first_order

    n = grid.n_cells
    graph, flow, big = _cell_flow(grid, static_blocked, source, target, eligible, corner_cutting, connectivity)
    if flow.flow_value >= big:
        return None
    residual = graph - flow.flow
    residual.data = np.maximum(residual.data, 0)
    residual.eliminate_zeros()
    # reverse residual arcs (flow can be pushed back) complete the residual graph
    back = flow.flow.copy()
    back.data = np.maximum(back.data, 0)
    back.eliminate_zeros()
    reach_graph = (residual + back.T).tocsr()
    reached = np.zeros(2 * n, dtype=bool)
    reached[breadth_first_order(reach_graph, n + source, directed=True, return_predecessors=False)] = True
    cut = np.flatnonzero(reached[:n] & ~reached[n:])
    return cut.astype(np.int64)


def _cell_flow(grid: Grid, static_blocked: np.ndarray, source: int, target: int, eligible: np.ndarray,
               corner_cutting: bool | None, connectivity: Connectivity):
    """The node-split cell network (in(v) = v, out(v) = n + v) and its maximum flow out(source) -> in(target).

    An eligible cell's in -> out arc has capacity 1, every other arc
    ``big`` = n + 1 (a flow of ``big`` or more means no cut of eligible
    cells exists).  With the corner rule the network uses the axis moves
    (see :func:`separating_cut`).
    """
    import scipy.sparse as sp
    from scipy.sparse.csgraph import maximum_flow

    n = grid.n_cells
    conn = connectivity if corner_rule(grid, corner_cutting) else "axis"
    legal = legal_moves(grid, static_blocked, corner_cutting=True, connectivity=conn)
    offsets = flat_offsets(grid, conn)
    big = n + 1
    cap_cell = np.where(eligible & ~static_blocked, 1, big).astype(np.int32)
    cap_cell[[source, target]] = big
    src_rows, moves = np.nonzero(legal[:, 1:])
    dst = src_rows + offsets[1:][moves]
    rows = np.concatenate([np.arange(n), n + src_rows])
    cols = np.concatenate([n + np.arange(n), dst])
    caps = np.concatenate([cap_cell, np.full(src_rows.shape[0], big, dtype=np.int32)])
    graph = sp.csr_matrix((caps, (rows, cols)), shape=(2 * n, 2 * n))
    return graph, maximum_flow(graph, n + source, target), big


def disjoint_walks(grid: Grid, static_blocked: np.ndarray, source: int, target: int, eligible: np.ndarray, *,
                   corner_cutting: bool | None = None, connectivity: Connectivity = "full",
                   limit: int | None = None) -> np.ndarray | None:
    """Moves of walks from ``source`` to ``target`` that share no ``eligible`` cell: a maximum family.

    By Menger's theorem there are as many as the smallest cut of eligible
    cells (:func:`separating_cut`); blocking ``k`` eligible cells leaves at
    least one of any ``k + 1`` of them whole.  The walks come from
    decomposing the maximum flow of the node-split network into unit paths
    (a walk may wind; its length still bounds the shortest path it holds).

    Parameters
    ----------
    grid : Grid
        The workspace's grid.
    static_blocked : bool[n_cells]
        Cells blocked by static obstacles.
    source, target : int
        The start and the end (flat cells).
    eligible : bool[n_cells]
        The cells that may be chosen.
    corner_cutting : bool, optional
        Default: the grid's rule.
    connectivity : {"full", "axis"}
        Moves: to every neighbour (diagonals included), or along the axes only.
    limit : int, optional
        Decompose at most this many walks (a family needs only as many as
        it must survive; the decomposition walks each one step by step).

    Returns
    -------
    int64[k] or None
        Each walk's number of moves, sorted (k is the flow's value, or
        ``limit`` when smaller); None when ``source`` and
        ``target`` are joined through ineligible cells alone (no family is
        needed: :func:`separating_cut` has no cut either).

    Examples
    --------
    >>> grid = Grid([[0, 1.2], [0, 1.2]], 0.2)                   # 3 x 3, corner to corner
    >>> disjoint_walks(grid, np.zeros(9, bool), 0, 8, np.ones(9, bool), connectivity="axis").tolist()
    [4, 4]
    """
    n = grid.n_cells
    graph, flow, big = _cell_flow(grid, static_blocked, source, target, eligible, corner_cutting, connectivity)
    if flow.flow_value >= big:
        return None
    positive = flow.flow.tocsr()
    positive.data = np.maximum(positive.data, 0)
    positive.eliminate_zeros()
    indptr, indices, left = positive.indptr, positive.indices, positive.data.astype(np.int64)
    cursor = indptr[:-1].copy()
    lengths = []
    walks = int(flow.flow_value) if limit is None else min(int(flow.flow_value), int(limit))
    for _ in range(walks):  # one unit path per unit of flow: short walks, not the graph
        node, cells = n + source, 0
        while node != target:
            while left[cursor[node]] == 0:
                cursor[node] += 1
            arc = cursor[node]
            left[arc] -= 1
            node = int(indices[arc])
            if node < n:  # entering a cell
                cells += 1
        lengths.append(cells)
    return np.sort(np.asarray(lengths, dtype=np.int64))


def _slot_tables(ndim: int, connectivity: Connectivity, corner_cutting: bool, count: int):
    """Every subset of at most ``count`` neighbour slots and the moves it kills (bit masks)."""
    ms = move_set(ndim, connectivity)
    n_moves = ms.n_moves
    sweeps = tuple(() for _ in ms.sweeps) if corner_cutting else ms.sweeps
    kills_of_slot = np.zeros(n_moves, dtype=np.int64)  # slot s -> moves that need slot s free
    for m in range(1, n_moves):
        for s in (m,) + tuple(sweeps[m]):
            kills_of_slot[s] |= 1 << m
    subsets = [()]
    for size in range(1, count + 1):
        subsets.extend(itertools.combinations(range(1, n_moves), size))
    slot_bits = np.array([sum(1 << s for s in sub) for sub in subsets], dtype=np.int64)
    kill_bits = np.array([np.bitwise_or.reduce(kills_of_slot[list(sub)]) if sub else 0 for sub in subsets],
                         dtype=np.int64)
    return slot_bits, kill_bits


def period_one_values(arena: CellArena, count: int) -> np.ndarray:
    """Minimax agent moves to the goal when a fresh placement precedes every move.

    The game: the agent stands in cell c; the environment places at most
    ``count`` cuttable cells (never c); the agent moves (or stays) in the
    world with that placement; repeat.  ``value[c]`` is the least number of
    moves the agent can guarantee from c at the environment's turn (0 at
    the goal, -1 where the environment keeps it away forever).

    Parameters
    ----------
    arena : CellArena
        The grid, its placeable cells and the robot's moves.
    count : int
        Cells per placement.

    Returns
    -------
    int64[n_cells]

    Notes
    -----
    Level k holds the cells of value k.  A cell joins level k when, for
    every slot subset the environment may fill around it, some move it does
    not kill leads into a level below k; each level tests only the cells
    next to the previous one, against the tabulated subsets (vectorised).

    Examples
    --------
    A 5 x 1 corridor whose middle cell is cuttable: one obstacle before each
    move keeps the agent out for good.

    >>> grid = Grid([[0, 2.0], [0, 0.4]], 0.2)
    >>> cut = np.zeros(5, bool); cut[2] = True
    >>> period_one_values(CellArena(grid, np.zeros(5, bool), 4, cut), 1).tolist()
    [-1, -1, 2, 1, 0]
    """
    grid = arena.grid
    n = grid.n_cells
    offsets = arena.offsets
    legal = legal_moves(grid, arena.static_blocked, corner_cutting=arena.corner_cutting,
                        connectivity=arena.connectivity)
    n_moves = offsets.shape[0]
    dest = np.arange(n)[:, None] + offsets[None, :]
    dest = np.where(legal, dest, 0)
    # which neighbour slots of every cell are cuttable (slot m: the cell c + offsets[m])
    inside = legal_moves(grid, np.zeros(n, dtype=bool), corner_cutting=True, connectivity=arena.connectivity)
    slot_cells = np.where(inside, np.arange(n)[:, None] + offsets[None, :], 0)
    cut_slots = inside & arena.cuttable[slot_cells]
    cut_slots[:, 0] = False
    weights = (np.int64(1) << np.arange(n_moves, dtype=np.int64))
    cut_bits = (cut_slots.astype(np.int64) * weights[None, :]).sum(axis=1)
    slot_bits, kill_bits = _slot_tables(grid.ndim, arena.connectivity, arena.corner_cutting, count)
    value = np.full(n, -1, dtype=np.int64)
    value[arena.goal] = 0
    joined = np.zeros(n, dtype=bool)
    joined[arena.goal] = True
    free = ~arena.static_blocked
    level = 0
    new = np.array([arena.goal], dtype=np.int64)
    while new.shape[0]:
        level += 1
        # candidates: free cells not yet joined with a legal move into the last level
        cand = np.unique((new[:, None] - offsets[None, 1:]).reshape(-1))
        cand = cand[(cand >= 0) & (cand < n)]
        cand = cand[free[cand] & ~joined[cand]]
        if cand.shape[0] == 0:
            break
        good = legal[cand] & joined[dest[cand]]
        good[:, 0] = False  # staying in a cell not yet joined leads nowhere lower
        good_bits = (good.astype(np.int64) * weights[None, :]).sum(axis=1)
        has = good_bits != 0
        cand, good_bits = cand[has], good_bits[has]
        ok = np.ones(cand.shape[0], dtype=bool)
        hit = cut_bits[cand] != 0
        if hit.any():
            ci = np.flatnonzero(hit)
            chunk = max(1, int(4e6 // max(1, slot_bits.shape[0])))
            for lo in range(0, ci.shape[0], chunk):
                rows = ci[lo : lo + chunk]
                allowed = (slot_bits[None, :] & ~cut_bits[cand[rows]][:, None]) == 0
                killed_all = (good_bits[rows][:, None] & ~kill_bits[None, :]) == 0
                ok[rows] = ~(allowed & killed_all).any(axis=1)
        new = cand[ok]
        value[new] = level
        joined[new] = True
    return value


class ScheduledPlacements:
    """Exact minimax agent moves when a fresh placement comes at given change times (case 2a, any schedule).

    Periods: the agent makes ``lengths[0]`` moves in the world as it starts
    (``initial`` placed), then the environment re-places its obstacles
    (at most ``count`` cuttable cells, never the agent's cell), the agent
    makes ``lengths[1]`` moves, and so on.  After the last listed change
    the placement stays for good: exact when the period after it is at
    least the longest finite distance on the grid and the environment may
    keep its placement at every later change (case 2a may), since the agent
    then either reaches the goal within that period or is cut off for ever.

    The values follow the rounds backwards, searched top-down from the
    start with bounds: ``U(k, c)``, the environment's turn at change k with
    the agent in c, is a maximum over placements (branching, as in
    :meth:`CellArena.most_vital`, on the cells that break the agent's best
    option); ``W(k, c, P)``, the agent's period k, is a minimum over
    reaching the goal within the period or ending it in a cell x of the
    ball, ``L_k + U(k, x)``, with x tried in order of its static distance
    to the goal (a lower bound of ``U``).

    Parameters
    ----------
    arena : CellArena
    count : int
    lengths : list of int
        L_1 .. L_{K+1}: the moves of each period; the last period follows
        the last change (K changes).
    initial : frozenset of int
        The placement before the first change.
    """

    def __init__(self, arena: CellArena, count: int, lengths: list[int], initial: frozenset = frozenset()) -> None:
        self.arena = arena
        self.count = int(count)
        self.lengths = [int(x) for x in lengths]
        self.changes = len(self.lengths) - 1
        self.initial = initial
        self._memo: dict[tuple[int, int], tuple[float, bool, frozenset]] = {}
        self.static_to_goal = arena.distances(frozenset())

    def _lower(self, cells: np.ndarray) -> np.ndarray:
        d = self.static_to_goal[cells].astype(float)
        return np.where(d >= 0, d, INFINITE)

    def period(self, k: int, cell: int, placement: frozenset, alpha: float = -1.0) -> tuple[float, list[int]]:
        """W(k, c, P): the agent's best over period k (1-based), and the path that achieves it.

        Parameters
        ----------
        k : int
            The period (k - 1 changes so far).
        cell : int
            A flat cell index.
        placement : frozenset of int
            The cells the environment has placed.
        alpha : float
            Stop as soon as an option at most ``alpha`` is found.

        Returns
        -------
        value : float
            Exact when above ``alpha``.
        path : callable
            Returns the moves of the best option found (to the goal, or to
            the cell where the period ends), computed on demand.
        """
        arena = self.arena
        to_goal = arena.distances(placement)
        d = int(to_goal[cell])
        if k > self.changes:  # the last placement stays: the distance, or cut off for good
            if d < 0:
                return INFINITE, lambda: [cell]
            return float(d), lambda: arena.path(placement, cell, to_goal)
        length = self.lengths[k - 1]
        best, witness = INFINITE, None
        if 0 <= d <= length:
            best, witness = float(d), "goal"
        if best > alpha:
            from_cell = arena.distances(placement, source=cell)
            ball = np.flatnonzero((from_cell >= 0) & (from_cell <= length))
            lower = self._lower(ball)
            for i in np.argsort(lower, kind="stable").tolist():
                if length + lower[i] >= best:
                    break
                x = int(ball[i])
                u, _ = self.env_turn(k, x, beta=best - length)
                if length + u < best:
                    best, witness = length + u, x
                    if best <= alpha:
                        break
        if witness is None:
            return INFINITE, lambda: [cell]
        if witness == "goal":
            return best, lambda: arena.path(placement, cell, to_goal)
        end = witness
        return best, lambda: arena.path(placement, end, arena.distances(placement, source=cell))[::-1]

    def env_turn(self, k: int, cell: int, beta: float = INFINITE) -> tuple[float, frozenset]:
        """U(k, c): the environment's best placement at change k, and its value.

        Parameters
        ----------
        k : int
            The change (1-based).
        cell : int
            The agent's cell.
        beta : float
            Stop as soon as the value reaches it.

        Returns
        -------
        value : float
            Exact when below ``beta``.
        placement : frozenset of int

        Raises
        ------
        SearchBudgetExceeded
            Past the arena's budget of evaluations or seconds.
        """
        key = (k, int(cell))
        if key in self._memo:
            value, exact, placement = self._memo[key]
            if exact or value >= beta:
                return value, placement
        best = [-1.0, frozenset()]
        seen = {frozenset()}

        def search(p: frozenset, left: int) -> None:
            _spend(self.arena._spent, self.arena.budget, self.arena.seconds)
            v, path = self.period(k + 1, cell, p, alpha=best[0])
            if v > best[0]:
                best[0], best[1] = v, p
            if best[0] >= beta or v == INFINITE or left == 0:
                return
            for z in self.arena.killers(path()):
                if z == cell or z in p:
                    continue
                q = p | {z}
                if q in seen:
                    continue
                seen.add(q)
                search(q, left - 1)
                if best[0] >= beta or best[0] == INFINITE:
                    return

        search(frozenset(), self.count)
        self._memo[key] = (best[0], best[0] < beta, best[1])
        return best[0], best[1]

    def value(self, start: int) -> tuple[float, list[int]]:
        """The minimax agent moves from ``start`` (before any change), and the first period's moves.

        Parameters
        ----------
        start : int
            The start cell.

        Returns
        -------
        value : float
            ``inf`` when the environment wins.
        path : list of int
        """
        value, path = self.period(1, start, self.initial)
        return value, path()

"""The explicit game of a scenario, explored forward from its initial state under the real rule.

Where :func:`abstraction.build_product_game` enumerates every (agent cell,
environment state, counter) of a game *face* (an over-approximation that
fits a product of components), this module builds the game the simulator
really plays, state by state, from the initial one:

* a **planner vertex** is (agent cell, phase, environment words, covered
  bits): the phase is the schedule's position (:mod:`abstraction.phases`:
  the change index and the moves since the last change, both schedules);
  the environment words are whatever the case's rule needs to know
  (obstacle cells as bits, mover positions as classes, ...); the covered
  bits say which of the cells that matter the robot has covered so far
  (cases whose environment keeps off the covered path);
* an **environment vertex** is (agent cell, the period type that just
  ended, environment words, covered bits, stage): at a change the
  environment picks its next words among the moves its rule allows, in
  ``n_stages`` consecutive choices (one per mover: |D| k edges instead of
  |D|^k);
* only vertices reachable from the initial one are built.

The rule is an :class:`ExplicitRule`: arrays in, arrays out, vectorised
over a batch of states.  Exploration is a breadth-first search over the
game's vertices, one batch per layer (no Python loop over vertices), with
a :class:`abstraction.rowtable.RowTable` as its visited set.  Its work is
counted in vertices: past ``max_states`` it stops (:class:`ExplorationBudgetExceeded`),
so the same input gives the same answer on any machine.

The result (:class:`ExploredGame`) is a :class:`solvers.GameGraph` with its
target (the agent on the goal), the cost of every vertex for the minimax
number of agent moves (a planner move costs 1, a compressed period's wait
its delay) and the rows that say what every vertex is.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from abstraction.errors import InputError
from abstraction.grid import Grid, corner_rule
from abstraction.moves import Connectivity, legal_moves, move_set
from abstraction.phases import PhaseTable
from abstraction.rowtable import RowTable, hash_rows
from abstraction.strategy import StatelessStrategy, StrategyView
from solvers import GameGraph

__all__ = ["ExplicitRule", "ExploredGame", "GameExplorer", "ExplorationBudgetExceeded", "ExplorationTimeExceeded",
           "ExploredStrategy", "explore_game",
           "exploration_bytes", "pack_bits", "unpack_bits", "VERTEX_PLANNER", "VERTEX_ENVIRONMENT"]

VERTEX_PLANNER, VERTEX_ENVIRONMENT = 0, 1

# head word of a row: kind (1 bit) | stage (7 bits) | phase or ended type (24 bits) | cell (32 bits)
_CELL_BITS, _PHASE_BITS, _STAGE_BITS = 32, 24, 7
_CELL_MASK = np.uint64((1 << _CELL_BITS) - 1)
_PHASE_MASK = np.uint64((1 << _PHASE_BITS) - 1)
_STAGE_MASK = np.uint64((1 << _STAGE_BITS) - 1)
# bytes per explored vertex while exploring and solving: the row table (row, hash, id, merges), the edge
# lists, the CSR with its reverse, the attractor's and minimax's arrays (measured in the tests)
_BYTES_PER_VERTEX_BASE = 160
_BYTES_PER_EDGE = 56


def pack_bits(mask: np.ndarray) -> np.ndarray:
    """bool[m, n] -> uint64[m, ceil(n / 64)] (bit j of word w is column 64 w + j).

    Parameters
    ----------
    mask : bool[m, n]
        Rows of bits.

    Returns
    -------
    uint64[m, words]

    Examples
    --------
    >>> pack_bits(np.array([[True, False, True]])).tolist()
    [[5]]
    """
    mask = np.asarray(mask, dtype=bool)
    m, n = mask.shape
    words = max(1, -(-n // 64))
    padded = np.zeros((m, words * 64), dtype=bool)
    padded[:, :n] = mask
    return np.packbits(padded.reshape(m, words, 64), axis=2, bitorder="little").view(np.uint64).reshape(m, words)


def unpack_bits(words: np.ndarray, n: int) -> np.ndarray:
    """The inverse of :func:`pack_bits`.

    Parameters
    ----------
    words : uint64[m, w]
        Packed rows.
    n : int
        Columns to keep.

    Returns
    -------
    bool[m, n]

    Examples
    --------
    >>> unpack_bits(np.array([[5]], dtype=np.uint64), 3).tolist()
    [[True, False, True]]
    """
    words = np.ascontiguousarray(words, dtype=np.uint64)
    m = words.shape[0]
    bits = np.unpackbits(words.view(np.uint8).reshape(m, -1), axis=1, bitorder="little")
    return bits[:, :n].astype(bool)


class ExplicitRule(Protocol):
    """What :func:`explore_game` asks of a case's real rule (arrays in, arrays out).

    Attributes
    ----------
    n_words : int
        uint64 words of an environment state.
    n_stages : int
        The environment's consecutive choices at a change (1, or one per mover).
    memoryless : bool
        The environment's moves do not depend on its old words (case 2a's
        fresh draws): one environment vertex per agent cell serves them all.
    covered_cells : bool[n_cells] or None
        The cells whose being covered by the robot changes what the
        environment may do (None: the covered path never matters).
    max_branching : int
        The most choices one stage of a change offers (sizes the batches).
    occupancy_blocks_robot : bool, optional
        Read with ``getattr`` (default True): the robot never moves onto or
        across an obstacle's cell.  A rule whose obstacles chase the robot
        (they may move onto it) sets False: the robot may step where an
        obstacle stands now, and a mission's ``hit`` atom judges the step.
    covered_layout : {"cells", "kept"}, optional
        Read with ``getattr`` (default ``"cells"``): how ``env_moves`` gets
        the covered path.  ``"cells"``: packed over every cell of the grid;
        ``"kept"``: packed over the ``covered_cells`` only, in flat order
        (bit i is the i-th kept cell), as the vertices store it, which
        spares unpacking and packing a grid's worth of bits per child.
    """

    n_words: int
    n_stages: int
    memoryless: bool
    covered_cells: np.ndarray | None
    max_branching: int

    def initial_words(self) -> np.ndarray:
        """uint64[n_words]: the environment's initial state."""
        ...

    def occupancy(self, words: np.ndarray) -> np.ndarray:
        """bool[m, n_cells]: the cells blocked in each of ``m`` states (uint64[m, n_words])."""
        ...

    def settled(self, words: np.ndarray) -> np.ndarray:
        """bool[m]: states from which the environment can never change again."""
        ...

    def env_moves(self, stage: int, cells: np.ndarray, words: np.ndarray,
                  covered: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        """The environment's legal choices at ``stage`` of a change.

        ``cells`` (int64[m]) are the agent's cells, ``words`` (uint64[m,
        n_words]) the states so far, ``covered`` (uint64[m, ceil(n_cells /
        64)], the bits of :func:`pack_bits`, or over the kept cells only
        when ``covered_layout`` is ``"kept"``; None when the rule keeps no
        covered cells) the covered path, the agent's cell included.  Returns ``parent``
        (int64[e], the row each choice belongs to) and the new words
        (uint64[e, n_words]).
        """
        ...


class ExplorationBudgetExceeded(RuntimeError):
    """The exploration passed its budget of vertices (the game is larger than asked for).

    Parameters
    ----------
    explored : int
        Vertices found when it stopped.
    max_states : int
        The budget.
    """

    def __init__(self, explored: int, max_states: int) -> None:
        super().__init__(f"the explicit game passed its budget of {max_states:,} vertices "
                         f"({explored:,} found so far)")
        self.explored = explored
        self.max_states = max_states


class ExplorationTimeExceeded(RuntimeError):
    """The exploration passed the time limit its caller asked for.

    Parameters
    ----------
    explored : int
        Vertices found when it stopped.
    seconds : float
        The limit.
    """

    def __init__(self, explored: int, seconds: float) -> None:
        super().__init__(f"the explicit game passed its time limit of {seconds:g} s ({explored:,} vertices found)")
        self.explored = explored
        self.seconds = seconds


@dataclass(frozen=True, eq=False)
class ExploredGame:
    """The explored game (see the module docstring).

    Attributes
    ----------
    game : GameGraph
        Owner 0 the planner, 1 the environment.
    rows : uint64[n, width]
        What each vertex is: a head word (kind, stage, phase, cell), the
        environment words, then the covered bits.
    target : bool[n]
        Planner vertices with the agent on the goal.
    cost : int64[n]
        The agent moves charged for leaving each vertex (planner: 1; the
        environment's first stage: the delay of the period that ended).
    initial : int
        The initial vertex.
    phases : PhaseTable
    n_words : int
        Environment words per row.
    covered_index : int64[n_cells]
        The bit of each cell among the covered bits (-1: not kept).
    table : RowTable
        Finds the vertex of a row.
    """

    game: GameGraph
    rows: np.ndarray = field(repr=False)
    target: np.ndarray = field(repr=False)
    cost: np.ndarray = field(repr=False)
    initial: int
    phases: PhaseTable
    n_words: int
    covered_index: np.ndarray = field(repr=False)
    table: RowTable = field(repr=False)

    @property
    def n_vertices(self) -> int:
        """Vertices explored."""
        return self.game.n_vertices

    def kind(self, vertices: np.ndarray) -> np.ndarray:
        """int64: 0 for planner vertices, 1 for environment ones.

        Parameters
        ----------
        vertices : int array
            Vertex ids.

        Returns
        -------
        int64 array
        """
        return (self.rows[np.asarray(vertices), 0] >> np.uint64(63)).astype(np.int64)

    def cell(self, vertices: np.ndarray) -> np.ndarray:
        """int64: the agent's cell at each vertex.

        Parameters
        ----------
        vertices : int array
            Vertex ids.

        Returns
        -------
        int64 array
        """
        return (self.rows[np.asarray(vertices), 0] & _CELL_MASK).astype(np.int64)

    def phase(self, vertices: np.ndarray) -> np.ndarray:
        """int64: the phase (planner vertices) or the ended period type (environment ones).

        Parameters
        ----------
        vertices : int array
            Vertex ids.

        Returns
        -------
        int64 array
        """
        return ((self.rows[np.asarray(vertices), 0] >> np.uint64(_CELL_BITS)) & _PHASE_MASK).astype(np.int64)

    def stage(self, vertices: np.ndarray) -> np.ndarray:
        """int64: the environment's stage at each vertex (0 for planner vertices).

        Parameters
        ----------
        vertices : int array
            Vertex ids.

        Returns
        -------
        int64 array
        """
        shift = np.uint64(_CELL_BITS + _PHASE_BITS)
        return ((self.rows[np.asarray(vertices), 0] >> shift) & _STAGE_MASK).astype(np.int64)

    def words(self, vertices: np.ndarray) -> np.ndarray:
        """uint64[k, n_words]: the environment words of each vertex.

        Parameters
        ----------
        vertices : int array
            Vertex ids.

        Returns
        -------
        uint64[k, n_words]
        """
        return self.rows[np.asarray(vertices), 1 : 1 + self.n_words]

    def planner_vertex(self, cell: int, phase: int, words: np.ndarray, covered: np.ndarray | None) -> int:
        """The planner vertex of a state (-1 when the exploration never reached it).

        Parameters
        ----------
        cell : int
            The agent's cell.
        phase : int
            The schedule's phase (:meth:`abstraction.phases.PhaseTable.phase_at`).
        words : uint64[n_words]
            The environment's words.
        covered : bool[n_cells] or None
            The covered path (its bits that are kept are read).

        Returns
        -------
        int
        """
        row = np.zeros((1, self.rows.shape[1]), dtype=np.uint64)
        row[0, 0] = _head(np.array([VERTEX_PLANNER]), np.array([0]), np.array([phase]), np.array([cell]))[0]
        row[0, 1 : 1 + self.n_words] = words
        kept = self.covered_index >= 0
        if kept.any() and covered is not None and phase != self.phases.settled:
            bits = np.zeros(int(kept.sum()), dtype=bool)
            cells = np.flatnonzero(np.asarray(covered, dtype=bool) & kept)
            bits[self.covered_index[cells]] = True
            row[0, 1 + self.n_words :] = pack_bits(bits[None, :])[0]
        found = int(self.table.find(row)[0])
        # the table may be shared with an explorer that grew on after this game was taken (on-the-fly solving)
        return found if found < self.n_vertices else -1


def _head(kind: np.ndarray, stage: np.ndarray, phase: np.ndarray, cell: np.ndarray) -> np.ndarray:
    return ((np.asarray(kind, dtype=np.uint64) << np.uint64(63))
            | (np.asarray(stage, dtype=np.uint64) << np.uint64(_CELL_BITS + _PHASE_BITS))
            | (np.asarray(phase, dtype=np.uint64) << np.uint64(_CELL_BITS))
            | np.asarray(cell, dtype=np.uint64))


def exploration_bytes(n_vertices: int, n_edges: int, width: int) -> int:
    """An upper bound of the peak memory of exploring and solving a game of this size.

    Parameters
    ----------
    n_vertices, n_edges : int
        The game's size.
    width : int
        uint64 words per row.

    Returns
    -------
    int
    """
    return int(n_vertices) * (_BYTES_PER_VERTEX_BASE + 24 * int(width)) + int(n_edges) * _BYTES_PER_EDGE


def explore_game(rule: ExplicitRule, grid: Grid, static_blocked: np.ndarray, start: int, goal: int | None,
                 phases: PhaseTable, *, max_states: int, max_bytes: int | None = None,
                 corner_cutting: bool | None = None, connectivity: Connectivity = "full",
                 chunk: int = 1 << 16, seconds: float | None = None) -> ExploredGame:
    """Explore the game of ``rule`` on the grid from the initial state (see the module docstring).

    Parameters
    ----------
    rule : ExplicitRule
        The case's real rule, vectorised.
    grid : Grid
        The grid.
    static_blocked : bool[n_cells]
        Static obstacles.
    start : int
        Flat cell.
    goal : int or None
        Flat cell; None: no goal, every play is infinite (a mission's game).
    phases : PhaseTable
        The schedule.
    max_states : int
        Budget of vertices (counted: the same answer on every machine).
    max_bytes : int, optional
        Memory ceiling: the exploration stops as over budget once its
        vertices and edges would need more.
    corner_cutting : bool, optional
        Default: the grid's rule.
    connectivity : {"full", "axis"}
        The agent's moves.
    chunk : int
        Vertices expanded at once (bounds the temporaries).
    seconds : float, optional
        A wall-clock limit, only when the caller asks for one (checked
        between layers of the exploration).

    Returns
    -------
    ExploredGame

    Raises
    ------
    ExplorationBudgetExceeded
        Past ``max_states`` vertices (or the memory ceiling).
    ExplorationTimeExceeded
        Past ``seconds``.
    InputError
        For a start or goal on a static obstacle.
    """
    deadline = None if seconds is None else time.perf_counter() + seconds
    explorer = GameExplorer(rule, grid, static_blocked, start, goal, phases, max_states=max_states,
                            max_bytes=max_bytes, corner_cutting=corner_cutting, connectivity=connectivity, chunk=chunk)
    frontier = np.zeros(1, dtype=np.int64)
    while frontier.shape[0]:
        if deadline is not None and time.perf_counter() > deadline:
            raise ExplorationTimeExceeded(explorer.n_vertices, seconds)
        frontier = explorer.expand(frontier)
    return explorer.game()


class GameExplorer:
    """The explicit game of a rule, grown on demand: :func:`explore_game` one step at a time.

    Vertex 0 is the initial one.  :meth:`expand` adds the children of
    chosen vertices (each vertex is expanded at most once) and returns the
    ids of the vertices it created; :meth:`game` is the game built so far,
    in which a vertex never expanded has no moves (:attr:`expanded` says
    which).  An on-the-fly solver (:mod:`abstraction.local_solving`) uses
    this to explore only what can still change its answer.

    Parameters
    ----------
    rule, grid, static_blocked, start, goal, phases, max_states, max_bytes, corner_cutting, connectivity, chunk
        As for :func:`explore_game`.

    Raises
    ------
    InputError
        For a start or goal on a static obstacle.

    Examples
    --------
    >>> from abstraction import Grid
    >>> from abstraction.phases import build_phases
    >>> class Still:  # an environment that never changes
    ...     n_words, n_stages, memoryless, exact, covered_cells = 1, 1, False, True, None
    ...     def initial_words(self): return np.zeros(1, np.uint64)
    ...     def occupancy(self, words): return np.zeros((len(words), 3), bool)
    ...     def settled(self, words): return np.ones(len(words), bool)
    ...     def env_moves(self, stage, cells, words, covered): return np.arange(len(words)), words
    >>> explorer = GameExplorer(Still(), Grid([[0, 3], [0, 1]], 0.5), np.zeros(3, bool), 0, 2,
    ...                         build_phases(2, "constant", 4), max_states=100)
    >>> explorer.expand(np.array([0])).tolist()  # stay, or step right
    [1]
    >>> explorer.game().n_vertices
    2
    """

    def __init__(self, rule: ExplicitRule, grid: Grid, static_blocked: np.ndarray, start: int, goal: int | None,
                 phases: PhaseTable, *, max_states: int, max_bytes: int | None = None,
                 corner_cutting: bool | None = None, connectivity: Connectivity = "full",
                 chunk: int = 1 << 16) -> None:
        static_blocked = np.asarray(static_blocked, dtype=bool)
        if goal is None:
            goal = -1  # no cell is the goal: the game never ends (a mission's)
        if static_blocked[start] or (goal >= 0 and static_blocked[goal]):
            raise InputError("the start and the goal must be free of static obstacles")
        corner_cutting = corner_rule(grid, corner_cutting)
        moves = move_set(grid.ndim, connectivity)
        self.rule, self.goal, self.phases, self.chunk = rule, goal, phases, chunk
        self.max_states, self.max_bytes = max_states, max_bytes
        self.offsets = moves.offsets @ grid.strides
        self.static_legal = legal_moves(grid, static_blocked, corner_cutting=corner_cutting,
                                        connectivity=connectivity)
        self.sweeps = [list(moves.sweeps[m]) if not corner_cutting else [] for m in range(moves.n_moves)]
        self.n_words = n_words = int(rule.n_words)
        cov_mask = None if rule.covered_cells is None else np.asarray(rule.covered_cells, dtype=bool).copy()
        if cov_mask is not None and not cov_mask.any():
            cov_mask = None
        covered_index = np.full(grid.n_cells, -1, dtype=np.int64)
        n_cov = 0
        if cov_mask is not None:
            n_cov = int(cov_mask.sum())
            covered_index[cov_mask] = np.arange(n_cov)
        self.covered_index = covered_index
        self.cov_words = cov_words = 0 if n_cov == 0 else -(-n_cov // 64)
        self.width = width = 1 + n_words + cov_words
        self.cov_bit_word = np.where(covered_index >= 0, covered_index // 64, 0).astype(np.int64)
        self.cov_bit_value = np.where(covered_index >= 0,
                                      np.left_shift(np.uint64(1), (np.maximum(covered_index, 0) % 64)
                                                    .astype(np.uint64)), np.uint64(0)).astype(np.uint64)
        self.table = RowTable(width)
        self._src: list[np.ndarray] = []
        self._dst: list[np.ndarray] = []
        self.n_edges = 0
        self._expanded = np.zeros(16, dtype=bool)
        init_words = np.asarray(rule.initial_words(), dtype=np.uint64).reshape(1, n_words)
        init_settled = bool(rule.settled(init_words)[0])
        first = np.zeros((1, width), dtype=np.uint64)
        phase0 = phases.settled if init_settled or start == goal else phases.first_phase(0)
        first[0, 0] = _head([VERTEX_PLANNER], [0], [phase0], [start])[0]
        if start != goal:  # the goal's one target vertex carries nothing else
            first[0, 1 : 1 + n_words] = init_words[0]
            if cov_words and not init_settled and covered_index[start] >= 0:
                first[0, 1 + n_words + self.cov_bit_word[start]] |= self.cov_bit_value[start]
        self.table.add(first)

    @property
    def n_vertices(self) -> int:
        """Vertices created so far (expanded or not)."""
        return len(self.table)

    @property
    def expanded(self) -> np.ndarray:
        """bool[n_vertices]: which vertices have their moves."""
        return self._expanded[: len(self.table)].copy()

    def _over_budget(self) -> bool:
        if len(self.table) > self.max_states:
            return True
        return self.max_bytes is not None and exploration_bytes(len(self.table), self.n_edges,
                                                                self.width) > self.max_bytes

    def _batch(self, kind: int) -> int:
        """Vertices of one kind expanded at once: their children stay within about two million rows, and an
        environment batch's temporaries (a mask of the covered path over every cell per child) within 256 MiB."""
        if kind == VERTEX_PLANNER:
            return max(1, (1 << 21) // 27)
        branching = max(1, int(getattr(self.rule, "max_branching", 64)))
        full_words = -(-self.covered_index.shape[0] // 64) if self.cov_words else 0
        per_child = 8 * (self.width + full_words) + 16
        return max(1, min((1 << 21) // branching, (1 << 28) // (branching * per_child)))

    def expand(self, ids: np.ndarray) -> np.ndarray:
        """Add the moves of the vertices ``ids`` (those not yet expanded); the ids of the new vertices.

        Parameters
        ----------
        ids : int array
            Vertices to expand.

        Returns
        -------
        int64 array
            The vertices this call created, in id order (not expanded yet).

        Raises
        ------
        ExplorationBudgetExceeded
            Past ``max_states`` vertices or the memory ceiling.
        """
        ids = np.asarray(ids, dtype=np.int64)
        ids = np.unique(ids[~self._expanded[ids]])
        known = len(self.table)  # ids are given in order: the vertices added from here on are new
        rule, table, n_words = self.rule, self.table, self.n_words
        for lo in range(0, ids.shape[0], self.chunk):
            chunk_ids = ids[lo : lo + self.chunk]
            rows = table.rows[chunk_ids]
            kind = (rows[:, 0] >> np.uint64(63)).astype(np.int64)
            for k, children_of in ((VERTEX_PLANNER, _planner_children), (VERTEX_ENVIRONMENT, _env_children)):
                sel = np.flatnonzero(kind == k)
                per = self._batch(k)
                for s0 in range(0, sel.shape[0], per):
                    part = sel[s0 : s0 + per]
                    parent, children = children_of(rule, rows[part], self.goal, self.phases, self.static_legal,
                                                   self.offsets, self.sweeps, n_words, self.covered_index,
                                                   self.cov_bit_word, self.cov_bit_value, self.cov_words)
                    child_ids = table.add(children)
                    self._src.append(chunk_ids[part][parent])
                    self._dst.append(child_ids)
                    self.n_edges += child_ids.shape[0]
                    if self._over_budget():
                        raise ExplorationBudgetExceeded(len(table), self.max_states)
            if self._expanded.shape[0] < len(table):
                grown = np.zeros(max(len(table), 2 * self._expanded.shape[0]), dtype=bool)
                grown[: self._expanded.shape[0]] = self._expanded
                self._expanded = grown
            self._expanded[chunk_ids] = True
        if self._expanded.shape[0] < len(table):
            grown = np.zeros(max(len(table), 2 * self._expanded.shape[0]), dtype=bool)
            grown[: self._expanded.shape[0]] = self._expanded
            self._expanded = grown
        return np.arange(known, len(table), dtype=np.int64)

    def game(self) -> ExploredGame:
        """The game explored so far (a vertex never expanded has no moves).

        Returns
        -------
        ExploredGame
        """
        phases, goal = self.phases, self.goal
        rows = self.table.rows.copy()
        src = np.concatenate(self._src) if self._src else np.zeros(0, np.int64)
        dst = np.concatenate(self._dst) if self._dst else np.zeros(0, np.int64)
        if len(self._src) > 1:  # one list again, so that the next snapshot does not concatenate it all anew
            self._src, self._dst = [src], [dst]
        kind = (rows[:, 0] >> np.uint64(63)).astype(np.int8)
        game = _csr(kind, src, dst)
        cell = (rows[:, 0] & _CELL_MASK).astype(np.int64)
        target = (kind == VERTEX_PLANNER) & (cell == goal)
        phase_or_type = ((rows[:, 0] >> np.uint64(_CELL_BITS)) & _PHASE_MASK).astype(np.int64)
        stage = ((rows[:, 0] >> np.uint64(_CELL_BITS + _PHASE_BITS)) & _STAGE_MASK).astype(np.int64)
        cost = np.where(kind == VERTEX_PLANNER, 1, 0).astype(np.int64)
        first_stage = (kind == VERTEX_ENVIRONMENT) & (stage == 0)
        cost[first_stage] = phases.delay[phase_or_type[first_stage]]
        return ExploredGame(game=game, rows=rows, target=target, cost=cost, initial=0, phases=phases,
                            n_words=self.n_words, covered_index=self.covered_index, table=self.table)


def _csr(owner: np.ndarray, src: np.ndarray, dst: np.ndarray) -> GameGraph:
    """The game of the explored edges, whose every source's edges lie together (one expansion each).

    No sort of the edges: the blocks of equal sources are put in vertex
    order (a sort of the blocks, one per vertex), and the edges are
    gathered once.  Every edge is distinct (a move or a draw leads to one
    child), so nothing is merged.
    """
    n, e = owner.shape[0], src.shape[0]
    if e == 0:
        return GameGraph(owner, np.zeros(n + 1, dtype=np.int64), np.zeros(0, dtype=np.int32))
    change = np.ones(e, dtype=bool)
    change[1:] = src[1:] != src[:-1]
    starts = np.flatnonzero(change)
    lengths = np.diff(np.append(starts, e))
    heads = src[starts]
    perm = np.argsort(heads, kind="stable")
    if heads.shape[0] > 1 and (heads[perm][1:] == heads[perm][:-1]).any():  # a vertex expanded twice: not expected
        return GameGraph.from_edges(owner, src, dst)
    starts, lengths, heads = starts[perm], lengths[perm], heads[perm]
    shift = starts - (np.cumsum(lengths) - lengths)
    positions = np.arange(e, dtype=np.int64) + np.repeat(shift, lengths)
    degree = np.zeros(n, dtype=np.int64)
    degree[heads] = lengths
    indptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(degree, out=indptr[1:])
    return GameGraph(owner, indptr, dst[positions].astype(np.int32))


def _unique_rows(words: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distinct rows and the index of each row's one (by hash, checked exactly)."""
    if words.shape[0] == 0:
        return words, np.zeros(0, dtype=np.int64)
    h = hash_rows(words)
    uh, first, inverse = np.unique(h, return_index=True, return_inverse=True)
    uniq = words[first]
    if not (uniq[inverse.reshape(-1)] == words).all():  # two different rows share a hash: compare exactly
        uniq, inverse = np.unique(words, axis=0, return_inverse=True)
    return uniq, inverse.reshape(-1)


def _planner_children(rule, rows, goal, phases, static_legal, offsets, sweeps, n_words, covered_index, cov_bit_word,
                      cov_bit_value, cov_words):
    """Every planner move from planner rows (none from the goal): the children's rows and parents."""
    cell = (rows[:, 0] & _CELL_MASK).astype(np.int64)
    phase = ((rows[:, 0] >> np.uint64(_CELL_BITS)) & _PHASE_MASK).astype(np.int64)
    live = np.flatnonzero(cell != goal)
    width = rows.shape[1]
    if not live.shape[0]:
        return np.zeros(0, np.int64), np.zeros((0, width), np.uint64)
    rows, cell, phase = rows[live], cell[live], phase[live]
    words = rows[:, 1 : 1 + n_words]
    uniq, which = _unique_rows(words)
    occ = np.asarray(rule.occupancy(uniq), dtype=bool)
    n_moves = offsets.shape[0]
    legal = static_legal[cell].copy()
    if getattr(rule, "occupancy_blocks_robot", True):
        dest = cell[:, None] + offsets[None, :]
        safe_dest = np.where(legal, dest, 0)
        legal &= ~occ[which[:, None], safe_dest]
        for m in range(1, n_moves):
            for sub in sweeps[m]:
                swept = np.where(legal[:, m], cell + offsets[sub], 0)
                legal[:, m] &= ~occ[which, swept]
    # staying is always a move: the environment never takes the agent's cell (or, for a rule whose obstacles
    # may, the mission judges the collision)
    legal[:, 0] = True
    if phases.stay_only is not None:  # a waiting phase: standing still is the robot's one move
        legal[phases.stay_only[phase], 1:] = False
    parent_l, move = np.nonzero(legal)
    new_cell = cell[parent_l] + offsets[move]
    old_phase = phase[parent_l]
    children = rows[parent_l].copy()
    settled_phase = old_phase == phases.settled
    if cov_words:
        keep = (covered_index[new_cell] >= 0) & ~settled_phase
        col = 1 + n_words + cov_bit_word[new_cell[keep]]
        children[np.flatnonzero(keep), col] |= cov_bit_value[new_cell[keep]]
    at_goal = new_cell == goal
    if phases.may_end is not None:
        # a free period: every move may also end it (the robot's choice), a second child that is the change
        optional = np.flatnonzero(~settled_phase & phases.may_end[old_phase] & ~at_goal)
        if optional.shape[0]:
            parent_l = np.concatenate([parent_l, parent_l[optional]])
            new_cell = np.concatenate([new_cell, new_cell[optional]])
            old_phase = np.concatenate([old_phase, old_phase[optional]])
            children = np.concatenate([children, children[optional]])
            settled_phase = np.concatenate([settled_phase, settled_phase[optional]])
            at_goal = np.concatenate([at_goal, at_goal[optional]])
        ending = phases.ends_period[old_phase].copy()
        ending[ending.shape[0] - optional.shape[0]:] = True
        ends = ~settled_phase & ending & ~at_goal
    else:
        ends = ~settled_phase & phases.ends_period[old_phase] & ~at_goal
    next_phase = np.where(settled_phase, phases.settled, phases.next_phase[old_phase])  # -1 where the period ends
    period_type = np.where(settled_phase, 0, phases.phase_type[old_phase])
    kind = np.where(ends, VERTEX_ENVIRONMENT, VERTEX_PLANNER)
    phase_field = np.where(ends, period_type, next_phase)
    phase_field[at_goal] = phases.settled
    children[:, 0] = _head(kind, np.zeros_like(kind), phase_field, new_cell)
    # the game ends on the goal: one target vertex, whatever the environment and the covered path
    children[at_goal, 1:] = 0
    if rule.memoryless:
        children[np.flatnonzero(ends), 1 : 1 + n_words] = 0  # the next draw does not read the old state
    return live[parent_l], children


def _env_children(rule, rows, goal, phases, static_legal, offsets, sweeps, n_words, covered_index, cov_bit_word,
                  cov_bit_value, cov_words):
    """Every environment choice from environment rows: the children's rows and parents."""
    cell = (rows[:, 0] & _CELL_MASK).astype(np.int64)
    ended = ((rows[:, 0] >> np.uint64(_CELL_BITS)) & _PHASE_MASK).astype(np.int64)
    stage = ((rows[:, 0] >> np.uint64(_CELL_BITS + _PHASE_BITS)) & _STAGE_MASK).astype(np.int64)
    width = rows.shape[1]
    parents, kids = [], []
    n_cells = covered_index.shape[0]
    kept_layout = getattr(rule, "covered_layout", "cells") == "kept"
    for s in np.unique(stage).tolist():
        sel = np.flatnonzero(stage == s)
        covered = None
        if cov_words and kept_layout:  # the stored bits, with the agent's cell's bit where it is kept
            covered = rows[sel, 1 + n_words :].copy()
            here = cell[sel]
            kept = covered_index[here] >= 0
            rows_kept = np.flatnonzero(kept)
            covered[rows_kept, cov_bit_word[here[kept]]] |= cov_bit_value[here[kept]]
        elif cov_words:  # the covered path over every cell, packed (the agent's cell included)
            kept_cells = np.flatnonzero(covered_index >= 0)
            bits = unpack_bits(rows[sel, 1 + n_words :], kept_cells.shape[0])
            full = np.zeros((sel.shape[0], n_cells), dtype=bool)
            full[:, kept_cells] = bits
            full[np.arange(sel.shape[0]), cell[sel]] = True
            covered = pack_bits(full)
        parent, words = rule.env_moves(int(s), cell[sel], rows[sel, 1 : 1 + n_words], covered)
        parent = np.asarray(parent, dtype=np.int64)
        words = np.asarray(words, dtype=np.uint64).reshape(-1, n_words)
        child = rows[sel][parent].copy()
        child[:, 1 : 1 + n_words] = words
        if s + 1 < rule.n_stages:
            child[:, 0] = _head(np.full(parent.shape, VERTEX_ENVIRONMENT), np.full(parent.shape, s + 1),
                                ended[sel][parent], cell[sel][parent])
        else:
            settled = np.asarray(rule.settled(words), dtype=bool)
            phase = np.where(settled, phases.settled, phases.offset[phases.next_type[ended[sel][parent]]])
            child[:, 0] = _head(np.full(parent.shape, VERTEX_PLANNER), np.zeros(parent.shape, np.int64), phase,
                                cell[sel][parent])
            if cov_words:
                child[settled, 1 + n_words :] = 0  # a settled environment no longer reads the covered path
        parents.append(sel[parent])
        kids.append(child)
    if not parents:
        return np.zeros(0, np.int64), np.zeros((0, width), np.uint64)
    return np.concatenate(parents), np.concatenate(kids)


@dataclass(frozen=True, eq=False)
class ExploredStrategy(StatelessStrategy):
    """The planner's minimax strategy of an explored game, played period by period.

    Its view's observation is ``(words, settled, covered)``: the exact
    environment words of the simulator's state, whether that state can no
    longer change, and the covered path (bool[n_cells]).  At a period's
    start the strategy finds its planner vertex and follows its moves until
    the environment's turn (a compressed period's remaining moves are
    waits: the plan is shorter than the period).

    Attributes
    ----------
    game : ExploredGame
        The explored game.
    moves : int array
        A value-decreasing successor of every winning planner vertex
        (:attr:`solvers.MinimaxMoves.strategy`).
    """

    game: ExploredGame
    moves: np.ndarray = field(repr=False)

    def plan(self, view: StrategyView) -> np.ndarray | None:
        """The moves until the environment's next turn, or None outside the explored winning region.

        Parameters
        ----------
        view : StrategyView
            Its observation: ``(words, settled, covered)``.

        Returns
        -------
        int64[k] or None
        """
        if view.observation is None:
            return None
        words, settled, covered = view.observation
        game = self.game
        phase = game.phases.settled if settled else game.phases.phase_at(view.changes, 0)
        v = game.planner_vertex(int(view.cell), phase, words, covered)
        if v < 0:
            return None
        path = [int(view.cell)]
        while not game.target[v]:
            nxt = int(self.moves[v])
            if nxt < 0:
                return None
            path.append(int(game.cell([nxt])[0]))
            if int(game.kind([nxt])[0]) != VERTEX_PLANNER:
                break
            v = nxt
        return np.asarray(path, dtype=np.int64)

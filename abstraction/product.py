"""Scenario + grid -> the product game graph, by vectorised index arithmetic.

Vertices (DESIGN.md, "Game graph"):

* planner vertex (a, s, c): agent in free cell a, environment state s,
  c < T agent steps since the last change (a *settled* state, one that can
  no longer change, keeps only c = 0);
* environment vertex (a, s, j): after the agent's T-th move, component j
  of the environment picks its next value (components with one possible
  move are skipped; a lone memoryless component shares one vertex per
  agent cell for every state);
* with ``collision="lose"``, one planner-owned sink that the environment
  reaches by moving onto the agent (the pursuit benchmark's rule).

Planner moves go to free neighbours of a (not blocked by static obstacles
or the footprint of s; "stay" is always a move); the target is a = goal.

Layout of vertex ids::

    [ planner: state-major, then counter, then cell ]
    [ stage 0: states that have it, then cell ] ... [ stage k-1 ] [ sink ]
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from abstraction.env_model import EnvModel
from abstraction.errors import GameTooLargeError, InputError
from abstraction.grid import Grid, corner_rule
from abstraction.validation import check_whole_number
from abstraction.moves import Connectivity, flat_offsets, legal_moves_batch, move_set
from solvers import GameGraph

__all__ = ["GameEncoding", "GameSize", "build_product_game", "estimate_product_size",
           "DEFAULT_MAX_BYTES", "KIND_PLANNER", "KIND_ENVIRONMENT", "KIND_SINK"]

DEFAULT_MAX_BYTES = 4 * 1024**3
KIND_PLANNER, KIND_ENVIRONMENT, KIND_SINK = 0, 1, 2
Collision = Literal["forbid", "lose"]

# Bytes per edge and per vertex while building and solving: forward and
# reverse indices, build temporaries and the solver's scratch arrays.  An
# environment edge costs more to build than a planner edge: every candidate
# (successor value x agent cell) passes through int64 destination, rank and
# position arrays at once -- but the components are built one after the
# other, so those temporaries are paid for the largest component only, the
# kept blocks and the solver for all.  Measured peaks
# (tests/abstraction/test_size_guard.py) stay below these across the case kinds.
_BYTES_PER_PLANNER_EDGE = 40
_BYTES_PER_ENV_EDGE = 48
_BYTES_PER_ENV_EDGE_BUILDING = 56
_BYTES_PER_VERTEX = 96  # the attractor's and the minimax moves' per-vertex arrays, both strategies


@dataclass(frozen=True)
class GameSize:
    """Vertices, edges and bytes of a game, known before it is built."""

    vertices: int
    edges: int
    env_states: int
    env_edges: int = 0
    model_bytes: int = 0
    env_edges_max: int = -1   # edges of the largest environment component (-1: all in one)

    @property
    def bytes(self) -> int:
        """An upper bound on the peak memory of building and solving the game (tested by measurement)."""
        planner_edges = self.edges - self.env_edges
        largest = self.env_edges if self.env_edges_max < 0 else self.env_edges_max
        return (_BYTES_PER_PLANNER_EDGE * planner_edges + _BYTES_PER_ENV_EDGE * self.env_edges
                + _BYTES_PER_ENV_EDGE_BUILDING * largest + _BYTES_PER_VERTEX * self.vertices + self.model_bytes)

    def describe(self) -> str:
        """One line: vertices, edges, environment states and the memory estimate.

        Returns
        -------
        str
        """
        return (f"{self.vertices:,} vertices, {self.edges:,} edges, {self.env_states:,} environment states, "
                f"about {self.bytes / 1024**3:.2f} GiB")


@dataclass(frozen=True, eq=False)
class GameEncoding:
    """What every vertex id of a product game means."""

    env: EnvModel
    grid: Grid
    free_cells: np.ndarray          # compact free index -> flat cell
    free_index: np.ndarray          # flat cell -> compact index (-1 for static obstacles)
    period: int
    planner_offset: np.ndarray      # first planner vertex of each state
    planner_slots: np.ndarray       # counters kept per state (T, or 1 when settled)
    n_planner: int
    stage_index: np.ndarray         # [k, S]: rank of the state among those with stage j (-1 none)
    stage_offset: np.ndarray        # [k]: first vertex of stage j's block
    stage_shared: bool              # one vertex per cell serves every state (lone memoryless component)
    first_stage: np.ndarray         # [S]: the first stage after the agent's T-th move (k = none)
    sink: int                       # the collision sink, or -1
    n_vertices: int
    start_cell: int
    goal_cell: int
    collision: str
    connectivity: str
    corner_cutting: bool
    target: np.ndarray = field(repr=False)

    @property
    def n_free(self) -> int:
        return int(self.free_cells.shape[0])

    @property
    def n_stages(self) -> int:
        return int(self.stage_offset.shape[0])

    def planner_vertex(self, cell, state, counter=0) -> np.ndarray:
        """Vertex id(s) of planner vertices (flat cell, state, counter).

        Parameters
        ----------
        cell : int or int array
            Flat cells free of static obstacles.
        state : int or int array
            Environment states.
        counter : int or int array
            Steps since the last change (settled states keep only 0).

        Returns
        -------
        int64 array

        Raises
        ------
        InputError
            When a cell is a static obstacle.
        """
        cell = np.asarray(cell, dtype=np.int64)
        state = np.asarray(state, dtype=np.int64)
        counter = np.minimum(np.asarray(counter, dtype=np.int64), self.planner_slots[state] - 1)
        a = self.free_index[cell]
        if np.any(a < 0):
            raise InputError("a planner vertex needs a cell free of static obstacles")
        return self.planner_offset[state] + counter * self.n_free + a

    @property
    def initial_vertex(self) -> int:
        return int(self.planner_vertex(self.start_cell, self.env.initial_state, 0))

    def decode(self, vertices) -> dict[str, np.ndarray]:
        """What vertex ids mean.

        Parameters
        ----------
        vertices : int array
            Vertex ids.

        Returns
        -------
        dict of str to int64 arrays
            ``kind`` (0 planner, 1 environment, 2 sink), ``cell`` (flat),
            ``state``, ``counter`` (planner vertices) and ``stage``
            (environment vertices); -1 where a field does not apply.
        """
        v = np.asarray(vertices, dtype=np.int64).reshape(-1)
        n_f = self.n_free
        kind = np.full(v.shape, KIND_SINK, dtype=np.int8)
        cell = np.full(v.shape, -1, dtype=np.int64)
        state = np.full(v.shape, -1, dtype=np.int64)
        counter = np.full(v.shape, -1, dtype=np.int64)
        stage = np.full(v.shape, -1, dtype=np.int64)
        is_p = v < self.n_planner
        if is_p.any():
            vp = v[is_p]
            s = np.searchsorted(self.planner_offset, vp, side="right") - 1
            rest = vp - self.planner_offset[s]
            kind[is_p] = KIND_PLANNER
            state[is_p] = s
            counter[is_p] = rest // n_f
            cell[is_p] = self.free_cells[rest % n_f]
        for j in range(self.n_stages):
            lo = self.stage_offset[j]
            hi = self.stage_offset[j + 1] if j + 1 < self.n_stages else (self.sink if self.sink >= 0 else self.n_vertices)
            m = (v >= lo) & (v < hi)
            if not m.any():
                continue
            rest = v[m] - lo
            kind[m] = KIND_ENVIRONMENT
            stage[m] = j
            cell[m] = self.free_cells[rest % n_f]
            if self.stage_shared:
                state[m] = -1  # shared by every state
            else:
                which = rest // n_f
                states_with = np.flatnonzero(self.stage_index[j] >= 0)
                state[m] = states_with[which]
        return {"kind": kind, "cell": cell, "state": state, "counter": counter, "stage": stage}


#: An environment stage is laid out padded while padding at most multiplies its edges by this (else ranked rows):
#: a padded slot costs about 10 bytes while building, a ranked edge over 30 (both within the size estimate).
_PAD_LIMIT = 2.0


def _within_rows(x: np.ndarray, deg: np.ndarray, first: np.ndarray) -> np.ndarray:
    """Inclusive cumulative sum of ``x`` down its rows, restarting at each block.

    The rows of ``x`` come in consecutive blocks of ``deg[r]`` rows (block r
    starts at row ``first[r]``): the successor moves of one environment
    vertex per column.
    """
    # int32: a column's sum is at most the number of rows (environment moves of one stage), far below 2**31
    c = np.cumsum(x, axis=0, dtype=np.int32)
    c -= np.repeat(c[first] - x[first], deg, axis=0)
    return c


@dataclass(frozen=True, eq=False)
class ProductLayout:
    """Where every block of vertices lies: everything the sizes depend on.

    Attributes
    ----------
    values : int64[S, k]
        Component values of every environment state.
    present : bool[k, S]
        Component j makes a real choice in state s (an environment stage).
    settled : bool[S]
        No component can change any more (one planner slot, no stage).
    slots : int64[S]
        Planner counters kept per state (T, or 1 when settled).
    planner_offset : int64[S]
        First planner vertex of each state.
    n_planner : int
    shared : bool
        A lone memoryless component: one stage vertex per cell serves every state.
    stage_index : int64[k, S]
        Rank of the state among those with stage j (-1 none).
    stage_sizes, stage_offset : int64[k]
        Size and first vertex of each stage's block.
    first_stage : int64[S]
        The first stage after the agent's T-th move (k = none).
    n_free : int
    """

    values: np.ndarray
    present: np.ndarray
    settled: np.ndarray
    slots: np.ndarray
    planner_offset: np.ndarray
    n_planner: int
    shared: bool
    stage_index: np.ndarray
    stage_sizes: np.ndarray
    stage_offset: np.ndarray
    first_stage: np.ndarray
    n_free: int

    @property
    def n_stage_vertices(self) -> int:
        """Environment vertices in all stages."""
        return int(self.stage_sizes.sum())


def _layout(env: EnvModel, n_free: int, period: int) -> ProductLayout:
    """State flags, planner offsets, stages: everything sizes depend on."""
    n_states = env.n_states
    k = len(env.components)
    values = env.decode(np.arange(n_states)) if k else np.zeros((1, 0), np.int64)
    present = np.zeros((k, n_states), dtype=bool)
    for j, comp in enumerate(env.components):
        present[j] = ~comp.settled[values[:, j]]
    settled = ~present.any(axis=0) if k else np.ones(n_states, dtype=bool)
    slots = np.where(settled, 1, period).astype(np.int64)
    offset = np.concatenate([[0], np.cumsum(slots * n_free)[:-1]]).astype(np.int64)
    n_planner = int((slots * n_free).sum())
    shared = k == 1 and env.components[0].memoryless
    stage_index = np.where(present, np.cumsum(present, axis=1) - 1, -1)
    stage_sizes = np.array([n_free if shared else int(present[j].sum()) * n_free for j in range(k)], dtype=np.int64)
    stage_offset = n_planner + np.concatenate([[0], np.cumsum(stage_sizes)[:-1]]).astype(np.int64)
    first_stage = np.where(present.any(axis=0), np.argmax(present, axis=0), k) if k else np.zeros(1, np.int64)
    return ProductLayout(values=values, present=present, settled=settled, slots=slots, planner_offset=offset,
                         n_planner=n_planner, shared=shared, stage_index=stage_index, stage_sizes=stage_sizes,
                         stage_offset=stage_offset, first_stage=first_stage, n_free=n_free)


def estimate_product_size(env: EnvModel, grid: Grid, static_blocked: np.ndarray, period: int,
                          connectivity: Connectivity = "full") -> GameSize:
    """Vertices and edges of the product game, without building it.

    Edges are an upper bound: every move of every free cell counted
    (obstacles only remove moves) and every successor of the environment.

    Parameters
    ----------
    env : EnvModel
        The environment's game face (its states and moves).
    grid : Grid
        The workspace's grid.
    static_blocked : bool[n_cells]
        Cells blocked by static obstacles.
    period : int
        T, robot moves between environment changes.
    connectivity : {"full", "axis"}
        Moves: to every neighbour (diagonals included), or along the axes only.

    Returns
    -------
    GameSize
    """
    n_free = int((~static_blocked).sum())
    m = move_set(grid.ndim, connectivity).n_moves
    layout = _layout(env, n_free, period)
    planner_edges = layout.n_planner * m
    vertices = layout.n_planner + layout.n_stage_vertices + 1
    env_edges = 0
    largest = 0
    model_bytes = 0
    for j, comp in enumerate(env.components):
        deg = np.diff(comp.succ_indptr)
        model_bytes += comp.occupancy.nbytes + comp.core.nbytes + comp.succ_indices.nbytes
        if layout.shared:
            edges_j = n_free * int(deg[0])
        else:
            present = layout.present[j]
            values = env.decode(np.flatnonzero(present))[:, j] if present.any() else np.zeros(0, np.int64)
            edges_j = n_free * int(deg[values].sum())
        env_edges += edges_j
        largest = max(largest, edges_j)
    return GameSize(vertices=vertices, edges=int(planner_edges + env_edges), env_states=env.n_states,
                    env_edges=int(env_edges), model_bytes=int(model_bytes), env_edges_max=int(largest))


def check_size(size: GameSize, max_bytes: int, hint: str = "") -> None:
    """Refuse a game over the memory ceiling, before anything is allocated."""
    if size.bytes > max_bytes or size.vertices >= np.iinfo(np.int32).max - 1:
        raise GameTooLargeError(
            f"the game would have {size.describe()}, over the ceiling of {max_bytes / 1024**3:.2f} GiB; "
            f"reduce it: {hint or 'a coarser h, a smaller region, fewer or smaller obstacles'}"
        )


def build_product_game(
    env: EnvModel,
    grid: Grid,
    static_blocked: np.ndarray,
    start_cell: int,
    goal_cell: int,
    period: int = 1,
    *,
    collision: Collision = "forbid",
    connectivity: Connectivity = "full",
    corner_cutting: bool | None = None,
    max_bytes: int = DEFAULT_MAX_BYTES,
    size_hint: str = "",
) -> tuple[GameGraph, GameEncoding]:
    """Build the product game of an environment model on a grid.

    Parameters
    ----------
    env : EnvModel
        The environment's game face (its states and moves).
    grid : Grid
        The workspace's grid.
    static_blocked : bool[n_cells]
        The world's static obstacle cells.
    start_cell, goal_cell : int
        Flat cells.
    period : int
        T, agent moves between environment changes.
    collision : {"forbid", "lose"}
        "forbid": the environment may not move onto the agent (the paper's
        cases).  "lose": it may, and the planner then loses.
    connectivity : {"full", "axis"}
        The agent's moves.
    corner_cutting : bool, optional
        Default: the grid's rule (:class:`abstraction.Grid`).
        Diagonals without the corner rule.
    max_bytes : int
        Memory ceiling; :class:`GameTooLargeError` is raised before
        allocating when the estimate exceeds it.
    size_hint : str
        What to reduce, for the size guard's message.

    Returns
    -------
    game : GameGraph
    encoding : GameEncoding

    Raises
    ------
    InputError
        For a bad collision rule or period, or a start or goal on a static
        obstacle.
    GameTooLargeError
        Before allocating, when the estimate is over ``max_bytes``.
    AssertionError
        Only on an internal inconsistency (a bug), never for user input.

    Notes
    -----
    O(|V| + |E|) array work; loops run over chunks of environment states
    and over the (at most k) environment components, never over vertices
    or edges.  The pieces: :class:`ProductLayout` (where every block of
    vertices lies), then the planner's edges and each component's edges.
    """
    if collision not in ("forbid", "lose"):
        raise InputError(f"collision must be 'forbid' or 'lose', got {collision!r}")
    period = check_whole_number(period, "period")
    corner_cutting = corner_rule(grid, corner_cutting)
    static_blocked = np.asarray(static_blocked, dtype=bool)
    size = estimate_product_size(env, grid, static_blocked, period, connectivity)
    check_size(size, max_bytes, size_hint)

    free_cells = np.flatnonzero(~static_blocked).astype(np.int64)
    n_free = free_cells.shape[0]
    free_index = np.full(grid.n_cells, -1, dtype=np.int64)
    free_index[free_cells] = np.arange(n_free)
    layout = _layout(env, n_free, period)
    k = len(env.components)
    sink = int(layout.stage_offset[-1] + layout.stage_sizes[-1]) if (collision == "lose" and k) else -1
    n_vertices = layout.n_planner + layout.n_stage_vertices + (1 if sink >= 0 else 0)
    goal_c = int(free_index[goal_cell])
    if goal_c < 0 or free_index[start_cell] < 0:
        raise InputError("start and goal must be free of static obstacles")
    cells = _FreeCells(free_cells, free_index, goal_c)
    counts, indices = _planner_edges(env, grid, static_blocked, cells, layout, connectivity, corner_cutting)
    counts, indices = [counts], [indices]
    for j, comp in enumerate(env.components):
        block = _environment_edges(env, j, comp, cells, layout, collision, sink)
        if block is not None:
            counts.append(block[0])
            indices.append(block[1])
    if sink >= 0:
        counts.append(np.zeros(1, dtype=np.int64))
    count = np.concatenate(counts)
    if count.shape[0] != n_vertices:
        raise AssertionError(f"internal: {count.shape[0]} rows for {n_vertices} vertices")
    indptr = np.zeros(n_vertices + 1, dtype=np.int64)
    np.cumsum(count, out=indptr[1:])
    owner = np.zeros(n_vertices, dtype=np.int8)
    owner[layout.n_planner : layout.n_planner + layout.n_stage_vertices] = 1
    game = GameGraph(owner, indptr, np.concatenate(indices).astype(np.int32, copy=False))
    encoding = GameEncoding(
        env=env, grid=grid, free_cells=free_cells, free_index=free_index, period=int(period),
        planner_offset=layout.planner_offset, planner_slots=layout.slots, n_planner=layout.n_planner,
        stage_index=layout.stage_index, stage_offset=layout.stage_offset, stage_shared=layout.shared,
        first_stage=layout.first_stage, sink=sink, n_vertices=n_vertices, start_cell=int(start_cell),
        goal_cell=int(goal_cell), collision=collision, connectivity=connectivity, corner_cutting=corner_cutting,
        target=_target(layout, n_vertices, goal_c),
    )
    return game, encoding


@dataclass(frozen=True)
class _FreeCells:
    """The compact numbering of the cells free of static obstacles."""

    cells: np.ndarray        # compact index -> flat cell
    index: np.ndarray        # flat cell -> compact index (-1 for static obstacles)
    goal: int                # compact index of the goal


def _planner_edges(env: EnvModel, grid: Grid, static_blocked: np.ndarray, free: _FreeCells, layout: ProductLayout,
                   connectivity: Connectivity, corner_cutting: bool) -> tuple[np.ndarray, np.ndarray]:
    """Out-degrees and successors of every planner vertex, in vertex order.

    A move from (a, s, c) goes to (a', s, c + 1), or after the T-th move to
    the first environment stage of s (to (a', s, 0) when s is settled).
    Loops over chunks of environment states only.
    """
    n_free, n_states = layout.n_free, env.n_states
    slots, offset, k = layout.slots, layout.planner_offset, len(env.components)
    offsets = flat_offsets(grid, connectivity)
    dest_cell = free.index[np.clip(free.cells[:, None] + offsets[None, :], 0, grid.n_cells - 1)]
    counts: list[np.ndarray] = []
    indices: list[np.ndarray] = []
    chunk = max(1, int(2e7 // max(1, grid.n_cells * offsets.shape[0])))
    for lo in range(0, n_states, chunk):
        states = np.arange(lo, min(n_states, lo + chunk))
        occ = env.occupancy(states) | static_blocked[None, :]
        legal = legal_moves_batch(grid, occ, corner_cutting=corner_cutting, connectivity=connectivity)
        legal = legal[:, free.cells, :]
        legal[:, free.goal, :] = False  # the target is absorbing
        # the next vertex after a move, per (state, counter): a planner slot or the first stage
        rows_state = np.repeat(states, slots[states])
        rows_counter = np.arange(rows_state.shape[0]) - np.repeat(np.cumsum(slots[states]) - slots[states],
                                                                   slots[states])
        nxt_counter = rows_counter + 1
        base = np.empty(rows_state.shape[0], dtype=np.int64)
        stay_planner = nxt_counter < slots[rows_state]
        base[stay_planner] = offset[rows_state[stay_planner]] + nxt_counter[stay_planner] * n_free
        wrap = ~stay_planner
        rs = rows_state[wrap]
        fs = layout.first_stage[rs]
        to_planner = fs >= k
        b = np.empty(rs.shape[0], dtype=np.int64)
        b[to_planner] = offset[rs[to_planner]]
        if (~to_planner).any():
            j = fs[~to_planner]
            idx = 0 if layout.shared else layout.stage_index[j, rs[~to_planner]]
            b[~to_planner] = layout.stage_offset[j] + idx * n_free
        base[wrap] = b
        row_legal = np.repeat(legal, slots[states], axis=0)  # (rows, n_free, m)
        counts.append(row_legal.sum(axis=2).reshape(-1))
        # int32 vertex ids: check_size keeps every id below 2**31 - 1
        dst = base.astype(np.int32)[:, None, None] + dest_cell.astype(np.int32)[None, :, :]
        indices.append(dst[row_legal])
    return np.concatenate(counts), np.concatenate(indices)


def _environment_edges(env: EnvModel, j: int, comp, free: _FreeCells, layout: ProductLayout, collision: Collision,
                       sink: int) -> tuple[np.ndarray, np.ndarray] | None:
    """Out-degrees and successors of stage j's vertices (None when the stage is empty).

    Vertex (a, s, j) picks component j's next value; the play goes on to
    the next stage with a real choice, or to the planner's (a, s', 0).  A
    value whose core holds the agent is not a move ("forbid") or leads to
    the sink ("lose", one sink edge per vertex).
    """
    n_free, k, radix = layout.n_free, len(env.components), env.radix
    states_j = np.zeros(1, np.int64) if layout.shared else np.flatnonzero(layout.present[j])
    if states_j.shape[0] == 0:
        return None
    vj = np.zeros(1, np.int64) if layout.shared else layout.values[states_j, j]
    row = np.zeros_like(vj) if comp.memoryless else vj
    starts = comp.succ_indptr[row]
    deg = comp.succ_indptr[row + 1] - starts
    pair_state = np.repeat(np.arange(states_j.shape[0]), deg)   # which row of states_j
    first = np.cumsum(deg) - deg
    new_value = comp.succ_indices[np.arange(deg.sum()) - np.repeat(first - starts, deg)]
    if layout.shared:
        s_next = new_value * radix[j]  # the lone component: state = value
    else:
        s_next = states_j[pair_state] + (new_value - vj[pair_state]) * radix[j]
    # where the play goes next: the next stage with a real choice, or the planner
    later = layout.present[j + 1 :, :][:, s_next] if j + 1 < k else np.zeros((0, s_next.shape[0]), bool)
    nxt_stage = np.where(later.any(axis=0), j + 1 + np.argmax(later, axis=0), k) if later.shape[0] else np.full(
        s_next.shape[0], k)
    dest_base = np.where(nxt_stage >= k, layout.planner_offset[s_next], 0)
    if (nxt_stage < k).any():
        m_ = nxt_stage < k
        dest_base[m_] = layout.stage_offset[nxt_stage[m_]] + layout.stage_index[nxt_stage[m_], s_next[m_]] * n_free
    width = max(int(deg.max()), 1)
    if states_j.shape[0] * width <= _PAD_LIMIT * max(int(deg.sum()), 1):
        return _padded_edges(comp, free, deg, first, new_value, dest_base, width, collision, sink)
    return _ragged_edges(comp, free, deg, first, pair_state, new_value, dest_base, collision, sink)


def _padded_edges(comp, free: _FreeCells, deg: np.ndarray, first: np.ndarray, new_value: np.ndarray,
                  dest_base: np.ndarray, width: int, collision: Collision, sink: int) -> tuple[np.ndarray, np.ndarray]:
    """A stage's edges for nearly equal degrees: every row padded to ``width`` successors.

    Laid out (state, agent cell, successor), the order of the edges (vertex
    (state, cell), then its moves), the mask is the edge order itself: no
    running sums, no positions.
    """
    n_free, n_rows = free.cells.shape[0], deg.shape[0]
    slot = np.arange(width)
    valid = slot[None, :] < deg[:, None]                                   # (rows, width): a pad slot is no edge
    pair = np.minimum(first[:, None] + slot[None, :], max(int(deg.sum()) - 1, 0))
    # may the environment take this move with the agent at that cell?  (the value's core holds the agent)
    core_free = comp.core[:, free.cells]
    on_agent = np.ascontiguousarray(core_free[new_value[pair]].transpose(0, 2, 1)) if deg.sum() else \
        np.zeros((n_rows, n_free, width), dtype=bool)
    on_agent &= valid[:, None, :]
    allowed = ~on_agent
    allowed &= valid[:, None, :]
    if collision == "lose":
        # one sink edge per vertex: its first move onto the agent
        allowed |= on_agent & (np.cumsum(on_agent, axis=2, dtype=np.int8 if width < 127 else np.int32) == 1)
    allowed[:, free.goal, :] = False  # the target is absorbing
    # int32 vertex ids: check_size keeps every id below 2**31 - 1
    dst = dest_base.astype(np.int32)[pair][:, None, :] + np.arange(n_free, dtype=np.int32)[None, :, None]
    if collision == "lose":
        dst[on_agent] = sink
    block = dst[allowed]
    vcount = allowed.sum(axis=2, dtype=np.int64)
    return vcount.reshape(-1), block


def _ragged_edges(comp, free: _FreeCells, deg: np.ndarray, first: np.ndarray, pair_state: np.ndarray,
                  new_value: np.ndarray, dest_base: np.ndarray, collision: Collision,
                  sink: int) -> tuple[np.ndarray, np.ndarray]:
    """A stage's edges for unequal degrees (padding would waste): (move, cell) rows ranked within each vertex."""
    n_free, n_rows = free.cells.shape[0], deg.shape[0]
    safe_first = np.minimum(first, max(int(deg.sum()) - 1, 0))  # rows without moves repeat 0 times
    on_agent = comp.core[new_value][:, free.cells]
    dst = dest_base.astype(np.int32)[:, None] + np.arange(n_free, dtype=np.int32)[None, :]  # ids below 2**31
    if collision == "lose":
        dst = np.where(on_agent, sink, dst)
        # one sink edge per vertex: keep the first move onto the agent of each vertex
        allowed = ~on_agent | (_within_rows(on_agent, deg, safe_first) == 1)
    else:
        allowed = ~on_agent
    allowed[:, free.goal] = False  # the target is absorbing
    # edges of vertex (row r, cell a) in successor order: their rank within the vertex
    within = _within_rows(allowed, deg, safe_first)
    rank = within - 1
    vcount = np.zeros((n_rows, n_free), dtype=np.int64)
    nz = deg > 0
    vcount[nz] = within[(first + deg - 1)[nz]]
    vstart = np.concatenate([[0], np.cumsum(vcount.reshape(-1))[:-1]]).reshape(vcount.shape)
    pos = vstart[pair_state] + rank
    block = np.empty(int(vcount.sum()), dtype=np.int32)
    block[pos[allowed]] = dst[allowed]
    return vcount.reshape(-1), block


def _target(layout: ProductLayout, n_vertices: int, goal: int) -> np.ndarray:
    """bool[n_vertices]: vertices whose agent cell is the goal."""
    target = np.zeros(n_vertices, dtype=bool)
    n_free, n_planner = layout.n_free, layout.n_planner
    target[:n_planner] = (np.arange(n_planner) - np.repeat(layout.planner_offset, layout.slots * n_free)) % n_free == goal
    for j in range(layout.stage_offset.shape[0]):
        lo, size_j = int(layout.stage_offset[j]), int(layout.stage_sizes[j])
        target[lo : lo + size_j] = (np.arange(size_j) % n_free) == goal
    return target

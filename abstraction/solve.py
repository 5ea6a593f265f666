"""The game-solving entry point of a product game: ``method="auto" | "explicit" | "bitset"``.

* ``explicit`` builds the CSR product game (:func:`build_product_game`)
  and runs :func:`solvers.solve_reachability`: both players' regions,
  ranks and strategies.  The reference for every other method; every
  environment model, every move set.
* ``bitset`` runs :func:`abstraction.grid_games.bitset_attractor.mover_game_attractor`,
  which stores no edge: vertex sets are bit rows over (mover cell, agent
  cell), agent moves are shifts.  It applies to 2D games against one
  one-cell mover that stays or steps to a neighbour inside its zone, with
  T = 1 and no corner rule on diagonals (:func:`bitset_applies` says why
  not otherwise).  Same regions and ranks as ``explicit`` (tested).
* ``auto`` picks ``bitset`` where it applies, else ``explicit``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from abstraction.grid_games.bitset_attractor import MoverGameAttractor, mover_game_attractor
from abstraction.env_model import EnvModel
from abstraction.errors import InputError
from abstraction.grid import Grid, corner_rule
from abstraction.moves import Connectivity, flat_offsets, legal_moves
from abstraction.product import DEFAULT_MAX_BYTES, Collision, GameEncoding, build_product_game
from abstraction.strategy import StatelessStrategy, StrategyView
from abstraction.validation import check_whole_number
from solvers import Attractor, GameGraph, MinimaxMoves, Solution, attractor, minimax_moves, solve_reachability

__all__ = ["ProductSolution", "ProductStrategy", "solve_product_game", "bitset_applies", "SOLVE_METHODS"]

SolveMethod = Literal["auto", "explicit", "bitset"]
#: The methods of :func:`solve_product_game`.
SOLVE_METHODS: tuple[str, ...] = ("auto", "explicit", "bitset")


@dataclass(frozen=True, eq=False)
class ProductSolution:
    """Who wins a product game, and the witness the method produced.

    Attributes
    ----------
    method : str
        The method that ran: ``explicit``, ``bitset``, or a case kind's
        structural method (``most-vital``, ``period-one``, ...).
    winnable : bool or None
        The planner wins from the initial vertex; None when the method
        could not decide (``reason`` says why).
    start_rank : int
        Attractor rank of the initial vertex (-1 when not winnable).
    vertices : int
    edges : int or None
        None for ``bitset`` (no edge is stored).
    build_seconds, solve_seconds : float
    game, encoding : GameGraph, GameEncoding or None
        ``explicit`` only: the game and what its vertices mean.
    solution : Solution or None
        ``explicit`` with ``witness="both"``: both players' regions and strategies.
    attractor : Attractor or None
        ``explicit`` with ``witness="planner"``: the planner's region, ranks
        and strategy only (cheaper: no counter-strategy).
    bitset : MoverGameAttractor or None
        ``bitset`` only: ranks of every (mover cell, agent cell).
    moves : MinimaxMoves or None
        ``explicit`` only: the minimax number of agent moves from every
        vertex (planner moves cost 1, environment moves 0) and a strategy
        that achieves it.  Computed on first use (a property over
        ``game`` and ``encoding``; ``solve_seconds`` does not include it),
        since a verdict that is not winnable needs it only for the game
        planner.
    reason : str
        A note on how the answer was reached.
    refinement : object or None
        The case kind's refinement of its game face this game was built on
        (None: its coarse face); counterexample-guided refinement goes on
        from there.
    """

    method: str
    winnable: bool | None
    start_rank: int
    vertices: int
    edges: int | None
    build_seconds: float
    solve_seconds: float
    game: GameGraph | None = field(default=None, repr=False)
    encoding: GameEncoding | None = field(default=None, repr=False)
    solution: Solution | None = field(default=None, repr=False)
    attractor: Attractor | None = field(default=None, repr=False)
    bitset: MoverGameAttractor | None = field(default=None, repr=False)
    reason: str = ""
    refinement: object = None

    @property
    def moves(self) -> MinimaxMoves | None:
        """The minimax moves of an explicit game, computed once on first use (None for other methods)."""
        if self.method != "explicit" or self.game is None or self.encoding is None:
            return None
        cached = self.__dict__.get("_minimax")
        if cached is None:
            agent_moves = np.zeros(self.game.n_vertices, dtype=bool)
            agent_moves[: self.encoding.n_planner] = True
            cached = minimax_moves(self.game, self.encoding.target, 0, counted=agent_moves)
            object.__setattr__(self, "_minimax", cached)  # a cache beside the frozen fields
        return cached

    def strategy_object(self) -> "ProductStrategy | None":
        """The planner's minimax strategy as a :class:`abstraction.strategy.Strategy` (explicit games; else None).

        Returns
        -------
        ProductStrategy or None
        """
        if self.moves is None:
            return None
        return ProductStrategy(self.encoding, self.moves)

    def observer(self, kind):
        """``observe(model, state, history) -> game state`` for :meth:`strategy_object`.

        Parameters
        ----------
        kind : CaseKind
            The kind whose abstraction maps a simulator state to a face state.

        Returns
        -------
        callable or None
        """
        if self.encoding is None:
            return None
        env = self.encoding.env
        return lambda model, state, history: int(kind.abstract_state(model, env, state))

    @property
    def start_moves(self) -> int | None:
        """The minimax number of agent moves from the initial vertex (None when not winnable)."""
        if not self.winnable:
            return None
        if self.moves is not None:
            return int(self.moves.value[self.encoding.initial_vertex])
        # bitset: strict alternation (T = 1, one mover), rank 2 * moves - 1 at a planner vertex
        return (self.start_rank + 1) // 2


def _mover_zone(env: EnvModel, grid: Grid, static_blocked: np.ndarray, connectivity: Connectivity
                ) -> tuple[np.ndarray | None, str]:
    """The one-cell mover's zone, or None and why the bitset method does not apply."""
    if len(env.components) != 1:
        return None, f"it needs exactly one mover, the model has {len(env.components)} components"
    comp = env.components[0]
    occ = comp.occupancy
    if comp.memoryless or not np.array_equal(occ.sum(axis=1), np.ones(comp.n_values)) \
            or not np.array_equal(comp.core, occ):
        return None, "its mover must occupy exactly one cell in every value"
    cell_of = np.argmax(occ, axis=1)
    if np.unique(cell_of).shape[0] != cell_of.shape[0] or static_blocked[cell_of].any():
        return None, "its mover's values must be distinct free cells"
    zone = np.zeros(grid.n_cells, dtype=bool)
    zone[cell_of] = True
    value_of = np.full(grid.n_cells, -1, dtype=np.int64)
    value_of[cell_of] = np.arange(comp.n_values)
    legal = legal_moves(grid, ~zone, corner_cutting=True, connectivity=connectivity)[cell_of]
    dest = value_of[np.where(legal, cell_of[:, None] + flat_offsets(grid, connectivity)[None, :], 0)]
    expected = np.sort(np.where(legal, dest, -1), axis=1)
    deg = np.diff(comp.succ_indptr)
    if not np.array_equal(deg, legal.sum(axis=1)):
        return None, "its mover must stay or step to every neighbour inside its zone"
    actual = np.full(expected.shape, -1, dtype=np.int64)
    rows = np.repeat(np.arange(comp.n_values), deg)
    actual[rows, np.arange(deg.sum()) - np.repeat(comp.succ_indptr[:-1], deg)] = comp.succ_indices
    if not np.array_equal(np.sort(actual, axis=1), expected):
        return None, "its mover must stay or step to every neighbour inside its zone"
    return zone, ""


def bitset_applies(env: EnvModel, grid: Grid, static_blocked: np.ndarray, period: int, *,
                   connectivity: Connectivity = "full", corner_cutting: bool | None = None) -> str:
    """Why the bitset method cannot solve this game ("" when it can).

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
    corner_cutting : bool, optional
        Default: the grid's rule (:class:`abstraction.Grid`).

    Returns
    -------
    str
        Empty when it applies, else the reason.

    Examples
    --------
    >>> grid = Grid([[0, 2], [0, 2]], 0.5)
    >>> env = EnvModel((), (), grid.n_cells)
    >>> bitset_applies(env, grid, np.zeros(4, bool), 1, connectivity="axis")
    'the bitset method does not apply: it needs exactly one mover, the model has 0 components'
    """
    return _bitset_check(env, grid, static_blocked, period, connectivity, corner_rule(grid, corner_cutting))[1]


def _bitset_check(env: EnvModel, grid: Grid, static_blocked: np.ndarray, period: int, connectivity: Connectivity,
                  corner_cutting: bool) -> tuple[np.ndarray | None, str]:
    """The mover's zone and "" when the bitset method applies, else None and every reason it does not."""
    reasons = []
    if grid.ndim != 2:
        reasons.append("it handles 2D grids")
    if period != 1:
        reasons.append("it handles T = 1")
    if connectivity == "full" and not corner_cutting:
        reasons.append("its diagonals have no corner rule (corner_cutting=True)")
    zone = None
    if grid.ndim == 2:
        zone, why = _mover_zone(env, grid, np.asarray(static_blocked, dtype=bool), connectivity)
        if why:
            reasons.append(why)
    if reasons:
        return None, "the bitset method does not apply: " + "; ".join(reasons)
    return zone, ""


def solve_product_game(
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
    method: SolveMethod = "auto",
    witness: Literal["both", "planner"] = "both",
    max_bytes: int = DEFAULT_MAX_BYTES,
    size_hint: str = "",
) -> ProductSolution:
    """Decide "the planner can always reach the goal" on the product game.

    Parameters
    ----------
    env : EnvModel
        The environment's game face (its states and moves).
    grid : Grid
        The workspace's grid.
    static_blocked : bool[n_cells]
        Cells blocked by static obstacles.
    start_cell, goal_cell : int
        Flat cells.
    period : int
        T, agent moves between environment changes.
    collision : {"forbid", "lose"}
        See :func:`build_product_game`.
    connectivity : {"full", "axis"}
        The agent's moves.
    corner_cutting : bool, optional
        Default: the grid's rule (:class:`abstraction.Grid`).
        Diagonals without the corner rule.
    method : {"auto", "explicit", "bitset"}
        See the module docstring; ``auto`` picks ``bitset`` where it applies.
    witness : {"both", "planner"}
        ``explicit``: both players' strategies (a verdict's witness and
        counterexample), or the planner's attractor only (a verdict alone).
    max_bytes : int
        Memory ceiling of the explicit game (checked before allocating).
    size_hint : str
        What to reduce, for the size guard's message.

    Returns
    -------
    ProductSolution

    Raises
    ------
    InputError
        For an unknown method or witness, or ``bitset`` where it does not
        apply (the message says why).
    GameTooLargeError
        When the explicit game would not fit in ``max_bytes``.

    Examples
    --------
    >>> from abstraction import EnvComponent
    >>> grid = Grid([[0, 3], [0, 1]], 0.5)                    # 3 x 1 cells, no obstacles
    >>> still = EnvComponent("nothing", np.zeros((1, 3), bool), np.zeros((1, 3), bool),
    ...                      np.array([0, 1]), np.array([0]))
    >>> sol = solve_product_game(EnvModel((still,), (0,), 3), grid, np.zeros(3, bool), 0, 2)
    >>> sol.method, sol.winnable, sol.start_rank
    ('explicit', True, 2)
    """
    if method not in SOLVE_METHODS:
        raise InputError(f"method must be one of {', '.join(SOLVE_METHODS)}, got {method!r}")
    if witness not in ("both", "planner"):
        raise InputError(f"witness must be 'both' or 'planner', got {witness!r}")
    period = check_whole_number(period, "period")
    static_blocked = np.asarray(static_blocked, dtype=bool)
    if method != "explicit":
        zone, why = _bitset_check(env, grid, static_blocked, period, connectivity, corner_rule(grid, corner_cutting))
        if not why:
            return _solve_bitset(env, grid, static_blocked, zone, start_cell, goal_cell, collision, connectivity)
        if method == "bitset":
            raise InputError(f"{why}; use method='explicit'")
    t0 = time.perf_counter()
    game, enc = build_product_game(env, grid, static_blocked, start_cell, goal_cell, period, collision=collision,
                                   connectivity=connectivity, corner_cutting=corner_cutting, max_bytes=max_bytes,
                                   size_hint=size_hint)
    t1 = time.perf_counter()
    start = enc.initial_vertex
    if witness == "planner":
        attr = attractor(game, enc.target, 0)
        t2 = time.perf_counter()
        return ProductSolution(method="explicit", winnable=bool(attr.region[start]), start_rank=int(attr.rank[start]),
                               vertices=game.n_vertices, edges=game.n_edges, build_seconds=t1 - t0,
                               solve_seconds=t2 - t1, game=game, encoding=enc, attractor=attr)
    solution = solve_reachability(game, enc.target, player=0)
    t2 = time.perf_counter()
    return ProductSolution(method="explicit", winnable=bool(solution.winner[start] == 0),
                           start_rank=int(solution.rank[start]), vertices=game.n_vertices, edges=game.n_edges,
                           build_seconds=t1 - t0, solve_seconds=t2 - t1, game=game, encoding=enc, solution=solution)


def _solve_bitset(env, grid, static_blocked, zone, start_cell, goal_cell, collision, connectivity) -> ProductSolution:
    t0 = time.perf_counter()
    sol = mover_game_attractor(grid, static_blocked, zone, goal_cell, collision=collision, connectivity=connectivity)
    t1 = time.perf_counter()
    comp = env.components[0]
    mover_start = int(np.argmax(comp.occupancy[env.initial[0]]))
    rank = int(sol.planner_rank(mover_start, start_cell))
    n_pairs = int(zone.sum()) * int((~static_blocked).sum())
    return ProductSolution(method="bitset", winnable=rank >= 0, start_rank=rank, vertices=2 * n_pairs, edges=None,
                           build_seconds=0.0, solve_seconds=t1 - t0, bitset=sol)


@dataclass(frozen=True, eq=False)
class ProductStrategy(StatelessStrategy):
    """The planner's minimax strategy of a product game on a face, played period by period.

    Its view's observation is the face state of the simulator's state (the
    kind's :meth:`cases.CaseKind.abstract_state`).  From the planner vertex
    (cell, state, 0) it follows the value-decreasing moves until the
    environment's turn, waiting in place where that is what wins.

    Attributes
    ----------
    encoding : GameEncoding
        What the vertices mean.
    moves : MinimaxMoves
        The minimax moves and their strategy.
    """

    encoding: GameEncoding
    moves: MinimaxMoves

    def plan(self, view: StrategyView) -> np.ndarray | None:
        """The moves until the environment's next turn, or None outside the winning region.

        Parameters
        ----------
        view : StrategyView
            Its observation: the face state.

        Returns
        -------
        int64[k] or None
        """
        enc = self.encoding
        if view.observation is None:
            return None
        v = int(enc.planner_vertex(int(view.cell), int(view.observation), 0))
        if self.moves.value[v] < 0:
            return None
        path = [int(view.cell)]
        strategy = self.moves.strategy
        while v < enc.n_planner and not enc.target[v]:
            v = int(strategy[v])
            path.append(int(enc.decode([v])["cell"][0]))
        return np.asarray(path, dtype=np.int64)

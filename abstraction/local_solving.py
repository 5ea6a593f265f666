"""On-the-fly solving of the explicit game: explore from the start only what can still change the answer.

The explicit method (:func:`abstraction.explore_game`) builds every vertex
reachable from the initial one before it solves.  Where that game is too
large, most of it often does not matter: the robot wins or loses long
before the far corners of the covered path's combinations are met.  This
module grows the same game (:class:`abstraction.exploration.GameExplorer`,
the same rule, the same vertices) and, every time it has grown by a
factor, solves what it has twice, with the vertices not yet expanded (the
*frontier*) read both ways:

* **pessimistic** -- a frontier vertex is lost for the robot.  The robot's
  minimax there (:func:`solvers.minimax_moves`) is an *upper* bound of
  the real one at every vertex, and a finite value is a real win: its
  strategy only passes expanded vertices, all of whose moves are known;
* **optimistic** -- a frontier vertex is worth a lower bound of what is
  left from it: the static shortest path from its cell (obstacles only
  lengthen a path).  Its minimax is a *lower* bound at every vertex; a
  vertex that cannot reach the goal even so is a real loss (the
  environment's strategy keeps the play among expanded vertices).

A vertex is *settled* when it is a real loss or its two bounds meet: no
further exploration below it can change anything.  Only frontier vertices
reachable from the start through unsettled ones are expanded next (the
local fixpoint of Liu and Smolka, 1998, in breadth-first batches; the
on-the-fly algorithm of UPPAAL-TIGA, Cassez et al., 2005, prunes the same
way).  It stops when the start is settled (the verdict and the exact
minimax), or when the work budget is spent: then it answers with what the
last solve proved (a verdict with two bounds, or nothing).

Work is counted in vertices, as for the explicit game, so the same input
gives the same answer on any machine.  After the verdict the search goes on
tightening the bounds for at most :data:`REFINE_FACTOR` times the vertices
it took to reach it (a win with bounds is returned then, the exact value if
they met).

Examples
--------
>>> from abstraction import Grid
>>> from abstraction.phases import build_phases
>>> class Still:  # an environment that never changes
...     n_words, n_stages, memoryless, exact, covered_cells = 1, 1, False, True, None
...     def initial_words(self): return np.zeros(1, np.uint64)
...     def occupancy(self, words): return np.zeros((len(words), 4), bool)
...     def settled(self, words): return np.ones(len(words), bool)
...     def env_moves(self, stage, cells, words, covered): return np.arange(len(words)), words
>>> sol = solve_on_the_fly(Still(), Grid([[0, 4], [0, 1]], 0.5), np.zeros(4, bool), 0, 3,
...                        build_phases(2, "constant", 5), max_states=1000)
>>> sol.winnable, sol.steps_lower, sol.steps_upper
(True, 3, 3)
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

from abstraction.exploration import ExplicitRule, ExplorationBudgetExceeded, ExploredGame, GameExplorer
from abstraction.grid import Grid
from abstraction.moves import Connectivity
from abstraction.phases import PhaseTable
from abstraction.search import grid_distances
from solvers import GameGraph, minimax_moves, solve_reachability

__all__ = ["LocalSolution", "solve_on_the_fly", "GROWTH", "REFINE_FACTOR", "MEMORY_SHARE"]

#: The game is solved again each time it has grown by this factor (a few solves of the whole: linear work).
GROWTH = 1.5
#: After the verdict, the bounds are tightened for at most this many times the vertices it took.
REFINE_FACTOR = 4
#: The explorer gets this fraction (1 / it) of the memory ceiling: beside its table and edge lists (what
#: :func:`abstraction.exploration_bytes` bounds for one explore-and-solve) the solver holds the game of the last
#: solve (rows, CSR and its reverse, two minimax results) while it explores on, and builds the next one beside it.
MEMORY_SHARE = 3


@dataclass(frozen=True, eq=False)
class LocalSolution:
    """What :func:`solve_on_the_fly` proved.

    Attributes
    ----------
    winnable : bool or None
        None: the budget ran out before a verdict.
    steps_lower, steps_upper : int or None
        Bounds of the minimax number of agent moves from the start (the
        upper one only for a win); they meet when exact.
    game : ExploredGame or None
        The game explored at the last solve (vertices never expanded have
        no moves); what the strategies index.
    planner_strategy : int32[n] or None
        For a win: the pessimistic minimax strategy (a move at every
        planner vertex of finite value).
    environment_strategy : int32[n] or None
        For a loss: the environment's strategy keeping the play off the
        goal among expanded vertices.
    explored : int
        Vertices created (the work counted).
    expanded : int
        Vertices expanded at the last solve.
    solves : int
        Times the game was solved.
    budget_spent : bool
        Whether the search stopped at ``max_states`` (or the memory ceiling).
    timed_out : bool
        Whether it stopped at the time limit the caller asked for.
    """

    winnable: bool | None
    steps_lower: int | None
    steps_upper: int | None
    game: ExploredGame | None
    planner_strategy: np.ndarray | None
    environment_strategy: np.ndarray | None
    explored: int
    expanded: int
    solves: int
    budget_spent: bool
    timed_out: bool = False

    @property
    def exact(self) -> bool:
        """Whether the bounds meet (the minimax is known)."""
        return self.winnable is True and self.steps_lower is not None and self.steps_lower == self.steps_upper


@dataclass(frozen=True)
class _Bounds:
    """One solve of the partial game."""

    game: ExploredGame
    upper: np.ndarray  # int64[n], -1: not a win in the pessimistic game
    lower: np.ndarray  # int64[n], -1: lost even in the optimistic game
    planner_strategy: np.ndarray
    frontier: np.ndarray  # bool[n]
    graph: GameGraph  # the frontier made the robot's dead ends

    def settled(self) -> np.ndarray:
        return (self.lower < 0) | ((self.upper >= 0) & (self.upper == self.lower))


def solve_on_the_fly(rule: ExplicitRule, grid: Grid, static_blocked: np.ndarray, start: int, goal: int,
                     phases: PhaseTable, *, max_states: int, max_bytes: int | None = None,
                     corner_cutting: bool | None = None, connectivity: Connectivity = "full",
                     seconds: float | None = None) -> LocalSolution:
    """Decide the explicit game of ``rule`` exploring only what can change the answer (module docstring).

    Parameters
    ----------
    rule : ExplicitRule
        The case's rule, vectorised.
    grid : Grid
        The grid.
    static_blocked : bool[n_cells]
        Static obstacles.
    start, goal : int
        Flat cells.
    phases : PhaseTable
        The schedule.
    max_states : int
        Budget of vertices created (counted work).
    max_bytes : int, optional
        Memory ceiling of the whole (the explorer gets :data:`MEMORY_SHARE`'s part of it).
    corner_cutting : bool, optional
        Default: the grid's rule.
    connectivity : {"full", "axis"}
        The agent's moves.
    seconds : float, optional
        A wall-clock limit, only when the caller asks for one (checked between
        expansions; the answer then depends on the machine, and
        :attr:`LocalSolution.timed_out` says so).

    Returns
    -------
    LocalSolution

    Raises
    ------
    InputError
        For a start or goal on a static obstacle.
    """
    explorer = GameExplorer(rule, grid, static_blocked, start, goal, phases, max_states=max_states,
                            max_bytes=None if max_bytes is None else max(1, max_bytes // MEMORY_SHARE),
                            corner_cutting=corner_cutting, connectivity=connectivity)
    distance = grid_distances(grid, static_blocked, goal, corner_cutting=corner_cutting, connectivity=connectivity)
    refine_until: int | None = None
    last: _Bounds | None = None
    solves = 0
    frontier = np.zeros(1, dtype=np.int64)
    next_solve = 1
    spent = timed_out = False
    deadline = None if seconds is None else time.perf_counter() + seconds
    while True:
        if deadline is not None and time.perf_counter() > deadline:
            timed_out = True
            break
        if frontier.shape[0]:
            try:
                created = explorer.expand(frontier)
            except ExplorationBudgetExceeded:
                spent = True
                break
        else:
            created = frontier
        if explorer.n_vertices < next_solve and created.shape[0]:
            frontier = created
            continue
        last = _solve_partial(explorer, distance)
        solves += 1
        next_solve = max(explorer.n_vertices + 1, int(GROWTH * explorer.n_vertices))
        settled = last.settled()
        if settled[0]:
            break
        if refine_until is None and (last.upper[0] >= 0):
            refine_until = REFINE_FACTOR * explorer.n_vertices
        if refine_until is not None and explorer.n_vertices >= refine_until:
            break
        frontier = _open_frontier(last, settled)
        if not frontier.shape[0]:  # nothing left to expand: the bounds are what they are (they meet)
            break
    return replace(_solution(last, explorer, solves, spent), timed_out=timed_out)


def _solve_partial(explorer: GameExplorer, distance: np.ndarray) -> _Bounds:
    """Both readings of the frontier (module docstring)."""
    game = explorer.game()
    g = game.game
    n = g.n_vertices
    frontier = ~explorer.expanded & ~game.target
    # pessimistic: a frontier vertex is the robot's, with no move (a dead end the robot loses)
    owner = g.owner.copy()
    owner[frontier] = 0
    pessimistic = GameGraph(owner, g.indptr, g.indices)
    low = minimax_moves(pessimistic, game.target, 0, cost=game.cost)
    # optimistic: a frontier vertex is a target worth the static distance from its cell (0 where the static
    # world walls it off: the robot cannot be there, and the environment's counter-strategy must avoid it)
    left = distance[game.cell(np.arange(n))]
    worth = np.where(frontier, np.maximum(left, 0), 0).astype(np.int64)
    high = minimax_moves(pessimistic, game.target | frontier, 0, cost=game.cost, target_value=worth)
    return _Bounds(game=game, upper=low.value, lower=high.value, planner_strategy=low.strategy, frontier=frontier,
                   graph=pessimistic)


def _open_frontier(bounds: _Bounds, settled: np.ndarray) -> np.ndarray:
    """Frontier vertices reachable from the start through unsettled vertices (what to expand next)."""
    g = bounds.game.game
    seen = np.zeros(g.n_vertices, dtype=bool)
    seen[0] = True
    layer = np.zeros(1, dtype=np.int64)
    while layer.shape[0]:
        layer = layer[~settled[layer] & ~bounds.frontier[layer]]
        if not layer.shape[0]:
            break
        starts, ends = g.indptr[layer], g.indptr[layer + 1]
        lengths = ends - starts
        positions = np.repeat(ends - np.cumsum(lengths), lengths) + np.arange(int(lengths.sum()))
        nxt = np.unique(g.indices[positions].astype(np.int64))
        nxt = nxt[~seen[nxt]]
        seen[nxt] = True
        layer = nxt
    return np.flatnonzero(seen & bounds.frontier & ~settled)


def _solution(last: _Bounds | None, explorer: GameExplorer, solves: int, spent: bool) -> LocalSolution:
    """The verdict and bounds of the last solve."""
    if last is None:
        return LocalSolution(None, None, None, None, None, None, explorer.n_vertices, 0, solves, spent)
    upper, lower = int(last.upper[0]), int(last.lower[0])
    expanded = int((~last.frontier).sum())
    if lower < 0:  # lost even with every frontier vertex hopeful: the environment's strategy avoids them all
        env = solve_reachability(last.graph, last.frontier | last.game.target, player=0).strategy[1]
        return LocalSolution(False, None, None, last.game, None, env, explorer.n_vertices, expanded, solves, spent)
    if upper >= 0:
        return LocalSolution(True, lower, upper, last.game, last.planner_strategy, None, explorer.n_vertices,
                             expanded, solves, spent)
    return LocalSolution(None, lower, None, last.game, None, None, explorer.n_vertices, expanded, solves, spent)

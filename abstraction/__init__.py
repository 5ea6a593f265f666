"""From the continuous world to grids and game graphs.

Grids and validation

* :class:`Grid` — X = [lo, hi] cut into cells of half-width ``h``;
  points <-> cells, boxes -> blocked-cell masks (positive-overlap rule);
  :data:`MAX_CELLS` caps its size; :func:`c_strides` is the flat-index rule.
* :func:`check_box`, :func:`check_point`, :func:`check_whole_number`, :func:`check_seed` —
  the validators every entry point uses; :class:`InputError` (a
  ``ValueError``) and :class:`GameTooLargeError` are the errors.

Moves and search

* :func:`move_set` (:class:`MoveSet`), :func:`flat_offsets`,
  :func:`legal_moves`, :func:`legal_moves_batch`, :func:`neighbour_table`
  (:data:`NO_CELL` where a move is illegal), :func:`free_adjacency` — the
  agent's moves with or without corner cutting.
* :class:`ManoeuvreTable`, :func:`build_manoeuvre_abstraction`
  (:class:`ManoeuvreAbstraction`, :class:`ManoeuvreController`) — a body
  whose motion does not depend on where it is, as cells × modes with
  manoeuvres as cell offsets; reach controllers on it, one mask per occupancy.
* :func:`drone_moves`, :func:`drone_legal_moves` — the moves the paper's
  drone can fly.
* :func:`grid_distances` — breadth-first distances, ``method="auto" |
  "bitset" | "frontier"`` (:func:`bfs_distances`, :func:`bitset_distances`).

Games

* :class:`EnvComponent`, :class:`EnvModel` — an environment's game face.
* :func:`build_product_game`, :func:`estimate_product_size` — the product
  game (:class:`GameEncoding` says what each vertex means,
  :class:`GameSize` what it costs, :data:`DEFAULT_MAX_BYTES` the ceiling;
  :data:`KIND_PLANNER`, :data:`KIND_ENVIRONMENT`, :data:`KIND_SINK` the
  vertex kinds).
* :func:`solve_product_game` — the game-solving entry point,
  ``method="auto" | "explicit" | "bitset"`` (:data:`SOLVE_METHODS`,
  :func:`bitset_applies`), answering a :class:`ProductSolution`.

Structural solvers (no product game)

* :class:`CellArena` — placements as interdiction on the grid
  (:meth:`CellArena.most_vital`); :func:`period_one_values` — the minimax
  moves when a fresh placement precedes every move; their strategies
  :class:`ReachThenDescend` and :class:`GreedyOnValues` (:func:`descend_first`);
  :func:`weakest_cut` (:class:`WeakestCut`) — the fewest cells of a set
  that cut any of many cells off the goal.

>>> grid = Grid([[0, 10], [0, 8]], 0.2)
>>> grid.shape
(25, 20)
"""

from abstraction.drone_moves import drone_legal_moves, drone_moves
from abstraction.grid_games.connectivity import WeakestCut, weakest_cut
from abstraction.env_model import EnvComponent, EnvModel
from abstraction.errors import GameTooLargeError, InputError, MemoryCeilingExceeded, UnsupportedParameterError
from abstraction.grid import MAX_CELLS, OBSTACLE_RULES, Grid, c_strides, corner_rule
from abstraction.manoeuvres import (
    ManoeuvreAbstraction, ManoeuvreController, ManoeuvreTable, build_manoeuvre_abstraction, estimate_manoeuvre_bytes,
)
from abstraction.moves import (
    NO_CELL, MoveSet, flat_offsets, free_adjacency, legal_moves, legal_moves_batch, move_set, neighbour_table,
)
from abstraction.product import (
    DEFAULT_MAX_BYTES, KIND_ENVIRONMENT, KIND_PLANNER, KIND_SINK, GameEncoding, GameSize, build_product_game,
    estimate_product_size,
)
from abstraction.grid_games.cell_strategies import DescendValues, FollowRounds, GreedyOnValues, ReachThenDescend, descend_first
from abstraction.grid_games.interdiction import (
    CellArena, ScheduledPlacements, SearchBudgetExceeded, period_one_values, separating_cut,
)
from abstraction.search import BFS_METHODS, bfs_distances, bitset_distances, grid_distances
from abstraction.solve import SOLVE_METHODS, ProductSolution, bitset_applies, solve_product_game
from abstraction.validation import check_box, check_point, check_seed, check_whole_number

__all__ = [
    "ManoeuvreAbstraction",
    "ManoeuvreController",
    "ManoeuvreTable",
    "build_manoeuvre_abstraction",
    "estimate_manoeuvre_bytes",
    "OBSTACLE_RULES",
    "corner_rule",
    "SearchBudgetExceeded",
    "FollowRounds",
    "ScheduledPlacements",
    "separating_cut",
    "WeakestCut",
    "weakest_cut",
    "UnsupportedParameterError",
    "MemoryCeilingExceeded",
    "CellArena",
    "period_one_values",
    "GreedyOnValues", "DescendValues",
    "ReachThenDescend",
    "descend_first",
    "Grid",
    "c_strides",
    "MAX_CELLS",
    "check_box",
    "check_point",
    "check_whole_number",
    "check_seed",
    "InputError",
    "GameTooLargeError",
    "MoveSet",
    "move_set",
    "neighbour_table",
    "legal_moves",
    "legal_moves_batch",
    "flat_offsets",
    "free_adjacency",
    "NO_CELL",
    "drone_moves",
    "drone_legal_moves",
    "grid_distances",
    "bfs_distances",
    "bitset_distances",
    "BFS_METHODS",
    "EnvComponent",
    "EnvModel",
    "GameEncoding",
    "GameSize",
    "build_product_game",
    "estimate_product_size",
    "DEFAULT_MAX_BYTES",
    "KIND_PLANNER",
    "KIND_ENVIRONMENT",
    "KIND_SINK",
    "solve_product_game",
    "ProductSolution",
    "bitset_applies",
    "SOLVE_METHODS",
]

"""From the continuous world to grids and game graphs.

* :class:`Grid` — X = [lo, hi] cut into cells of half-width ``h``;
  points <-> cells, boxes -> blocked-cell masks (positive-overlap rule).
* :func:`neighbour_table` — the legal moves of every cell (with or without
  corner cutting), and :func:`free_adjacency` as a scipy sparse matrix.

>>> grid = Grid([[0, 10], [0, 8]], 0.2)
>>> grid.shape
(25, 20)
"""

from abstraction.env_model import EnvComponent, EnvModel
from abstraction.errors import GameTooLargeError, InputError
from abstraction.grid import MAX_CELLS, Grid, check_box, check_point
from abstraction.moves import (
    NO_CELL, MoveSet, flat_offsets, free_adjacency, legal_moves, legal_moves_batch, move_set, neighbour_table,
)
from abstraction.product import (
    DEFAULT_MAX_BYTES, KIND_ENVIRONMENT, KIND_PLANNER, KIND_SINK, GameEncoding, GameSize, build_product_game,
    estimate_product_size,
)

__all__ = [
    "Grid",
    "check_box",
    "check_point",
    "MAX_CELLS",
    "MoveSet",
    "move_set",
    "neighbour_table",
    "legal_moves",
    "flat_offsets",
    "free_adjacency",
    "NO_CELL",
    "legal_moves_batch",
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
    "InputError",
    "GameTooLargeError",
]

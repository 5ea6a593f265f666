"""From the continuous world to grids and game graphs.

* :class:`Grid` — X = [lo, hi] cut into cells of half-width ``h``;
  points <-> cells, boxes -> blocked-cell masks (positive-overlap rule).
* :func:`neighbour_table` — the legal moves of every cell (with or without
  corner cutting), and :func:`free_adjacency` as a scipy sparse matrix.

>>> grid = Grid([[0, 10], [0, 8]], 0.2)
>>> grid.shape
(25, 20)
"""

from abstraction.errors import GameTooLargeError, InputError
from abstraction.grid import MAX_CELLS, Grid, check_box, check_point
from abstraction.moves import NO_CELL, MoveSet, flat_offsets, free_adjacency, legal_moves, move_set, neighbour_table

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
    "InputError",
    "GameTooLargeError",
]

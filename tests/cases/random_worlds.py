"""Random small worlds for checking structural solvers against the explicit product game."""

from __future__ import annotations

import numpy as np

from cases import build_case_spec, build_world

CELL = 0.4  # h = 0.2


def random_world(rng: np.random.Generator, *, max_x: int = 6, max_y: int = 4, name: str = "random",
                 min_side: int = 2):
    """A 2D world of ``min_side``..max_x x ``min_side``..max_y cells with random wall cells, start and goal.

    Returns None when the draw leaves fewer than two free cells.
    """
    nx, ny = int(rng.integers(min_side, max_x + 1)), int(rng.integers(min_side, max_y + 1))
    walls = rng.random((nx, ny)) < 0.2
    free = np.argwhere(~walls)
    if free.shape[0] < 2:
        return None
    start, goal = free[rng.choice(free.shape[0], size=2, replace=False)]
    obstacles = [[[i * CELL, (i + 1) * CELL], [j * CELL, (j + 1) * CELL]] for i, j in np.argwhere(walls)]
    centre = lambda ij: [(ij[0] + 0.5) * CELL, (ij[1] + 0.5) * CELL]  # noqa: E731
    return build_world([[0, nx * CELL], [0, ny * CELL]], 0.2, centre(start), centre(goal), obstacles, name=name)


def with_start(world, cell: int):
    """The same world started from another free cell."""
    centre = world.grid.flat_centre(cell).tolist()
    boxes = [b.tolist() for b in world.obstacles]
    return build_world(world.grid.bounds.tolist(), 0.2, centre, world.grid.flat_centre(world.goal_cell).tolist(),
                       boxes, name=world.name)


def random_region(rng: np.random.Generator, world):
    """A random box of whole cells inside X (at least one cell)."""
    nx, ny = world.grid.shape
    x0, y0 = int(rng.integers(0, nx)), int(rng.integers(0, ny))
    x1, y1 = int(rng.integers(x0 + 1, nx + 1)), int(rng.integers(y0 + 1, ny + 1))
    return [[x0 * CELL, x1 * CELL], [y0 * CELL, y1 * CELL]]


def random_spec(rng: np.random.Generator, world, kind: str, **fixed):
    """A case of ``kind`` with a random region, count and period (``fixed`` overrides)."""
    params = dict(region=random_region(rng, world), count=int(rng.integers(1, 3)), period=int(rng.integers(1, 4)))
    params.update(fixed)
    return build_case_spec(world, kind, **params)

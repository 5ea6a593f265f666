"""The pursuit game of shared/BENCHMARKS.md section 1: a benchmark fixture built with the project's game builder.

Not part of the public API: the pursuit game is one scenario of
:func:`abstraction.solve_product_game` (a one-cell mover, ``collision="lose"``),
used by ``bench_games.py`` and the tests of the bitset method.


An N x M grid (row r = axis 0, column c = axis 1, unit cells); a wall fills
column w = M // 2 but for its doorway(s): ``1door`` one doorway at row
N // 2, ``2door`` a second at row N - 1, ``free`` one doorway and an
obstacle that roams every free cell.  The agent starts at (0, 0), the goal
is (N - 1, M - 1).  One obstacle starts in the doorway (N // 2, w) and
roams the free cells of the square of radius R = max(1, min(N, M) // 4)
around it (``free``: everywhere).  Each round the agent moves first (stay
or a neighbour), then the obstacle (stay or a neighbour).  The obstacle
*may* move onto the agent, which loses (``collision="lose"``); the agent
wins as soon as its own move lands on the goal while the obstacle is not
there.  Expected: ``1door`` not winnable, ``2door`` winnable, ``free`` not.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Literal

import numpy as np

from abstraction import (
    EnvComponent, EnvModel, GameEncoding, InputError, build_product_game, flat_offsets, legal_moves, solve_product_game,
)
from cases import World, build_world
from solvers import GameGraph

__all__ = ["pursuit_world", "pursuit_zone", "cell_mover", "pursuit_env", "build_pursuit_game", "solve_pursuit",
           "PursuitResult", "LAYOUTS"]

LAYOUTS = ("1door", "2door", "free", "clutter")
Layout = Literal["1door", "2door", "free", "clutter"]
#: Fraction of extra random walls in the ``clutter`` layout (2door + 10 %), seeded.
CLUTTER = 0.10


def pursuit_world(n_rows: int, n_cols: int, layout: Layout = "1door", seed: int = 0) -> World:
    """The static part: bounds, wall with doorway(s), start and goal.

    ``clutter`` is ``2door`` plus ``CLUTTER`` random one-cell walls (seeded),
    never on the start, the goal or the doorways.
    """
    if layout not in LAYOUTS:
        raise InputError(f"layout must be one of {', '.join(LAYOUTS)}, got {layout!r}")
    if n_rows < 3 or n_cols < 3:
        raise InputError(f"the pursuit grid needs at least 3 x 3 cells, got {n_rows} x {n_cols}")
    w = n_cols // 2
    doors = [n_rows // 2] + ([n_rows - 1] if layout in ("2door", "clutter") else [])
    walls = []
    row = 0
    for door in sorted(doors):
        if door > row:
            walls.append([[row, door], [w, w + 1]])
        row = door + 1
    if row < n_rows:
        walls.append([[row, n_rows], [w, w + 1]])
    if layout == "clutter":
        doors = [n_rows // 2, n_rows - 1]
        keep = {(0, 0), (n_rows - 1, n_cols - 1), (n_rows // 2, w)} | {(d, w) for d in doors}
        rng = np.random.default_rng(seed)
        cells = [(r, c) for r in range(n_rows) for c in range(n_cols)
                 if c != w and (r, c) not in keep and rng.random() < CLUTTER]
        walls += [[[r, r + 1], [c, c + 1]] for r, c in cells]
    return build_world([[0, n_rows], [0, n_cols]], 0.5, [0.5, 0.5], [n_rows - 0.5, n_cols - 0.5], walls,
                       name=f"pursuit-{layout}-{n_rows}x{n_cols}")


def cell_mover(world: World, zone: np.ndarray, start_cell: int, connectivity: str = "axis",
                name: str = "mover", corner_cutting: bool = False) -> tuple[EnvComponent, int]:
    """A one-cell obstacle that stays or steps to a neighbour inside ``zone``.

    Returns the component and the value of ``start_cell``.  Occupancy and
    core are the cell itself (a discrete obstacle).
    """
    cells = np.flatnonzero(zone & ~world.static_blocked)
    index = np.full(world.grid.n_cells, -1, dtype=np.int64)
    index[cells] = np.arange(cells.shape[0])
    blocked = ~zone | world.static_blocked
    legal = legal_moves(world.grid, blocked, connectivity=connectivity, corner_cutting=corner_cutting)[cells]
    dest = cells[:, None] + flat_offsets(world.grid, connectivity)[None, :]
    succ = index[np.where(legal, dest, 0)]
    indptr = np.concatenate([[0], np.cumsum(legal.sum(axis=1))]).astype(np.int64)
    occ = np.zeros((cells.shape[0], world.grid.n_cells), dtype=bool)
    occ[np.arange(cells.shape[0]), cells] = True
    comp = EnvComponent(name=name, occupancy=occ, core=occ.copy(), succ_indptr=indptr,
                        succ_indices=succ[legal].astype(np.int64), labels=cells.tolist())
    if index[start_cell] < 0:
        raise InputError("the mover's start cell is not in its zone")
    return comp, int(index[start_cell])


def pursuit_zone(world: World, layout: Layout) -> tuple[np.ndarray, int]:
    """The obstacle's zone (bool[n_cells]) and its start cell, the doorway."""
    grid = world.grid
    n_rows, n_cols = grid.shape
    door = (n_rows // 2, n_cols // 2)
    if layout == "free":
        return np.ones(grid.n_cells, dtype=bool), int(grid.ravel(door))
    radius = max(1, min(n_rows, n_cols) // 4)
    idx = grid.unravel(np.arange(grid.n_cells))
    return np.all(np.abs(idx - np.asarray(door)) <= radius, axis=1), int(grid.ravel(door))


def pursuit_env(world: World, layout: Layout, connectivity: str = "axis") -> EnvModel:
    """The pursuit obstacle as an environment model: one cell mover in its zone."""
    zone, start = pursuit_zone(world, layout)
    mover, value = cell_mover(world, zone, start, connectivity, corner_cutting=connectivity == "full")
    return EnvModel((mover,), (value,), world.grid.n_cells)


def build_pursuit_game(n_rows: int, n_cols: int, layout: Layout = "1door", connectivity: str = "axis"
                       ) -> tuple[GameGraph, GameEncoding, World]:
    """The pursuit game built by :func:`abstraction.build_product_game`.

    ``connectivity="full"`` is the 8-connected variant: diagonals for both
    players, with no corner rule (as in BENCHMARKS.md).

    Examples
    --------
    >>> from solvers import attractor
    >>> game, enc, world = build_pursuit_game(10, 10, "2door")
    >>> bool(attractor(game, enc.target, 0).region[enc.initial_vertex])
    True
    """
    world = pursuit_world(n_rows, n_cols, layout)
    env = pursuit_env(world, layout, connectivity)
    game, enc = build_product_game(env, world.grid, world.static_blocked, world.start_cell, world.goal_cell, 1,
                                   collision="lose", connectivity=connectivity, corner_cutting=connectivity == "full")
    return game, enc, world


@dataclass(frozen=True)
class PursuitResult:
    """Verdict and timings of one pursuit game."""

    layout: str
    shape: tuple[int, int]
    method: str
    winnable: bool
    vertices: int
    edges: int | None            # None: the bitset method stores no edges
    build_seconds: float
    solve_seconds: float
    start_rank: int

    @property
    def seconds(self) -> float:
        return self.build_seconds + self.solve_seconds


def solve_pursuit(n_rows: int, n_cols: int, layout: Layout = "1door",
                  method: Literal["bitset", "explicit"] = "bitset", connectivity: str = "axis") -> PursuitResult:
    """Build and solve the pursuit game through :func:`abstraction.solve_product_game`.

    ``explicit`` builds the CSR product game and runs the attractor (4- or
    8-connected); ``bitset`` runs the bitset attractor, which never stores
    an edge.  Both give the same answer.  Timed inside: the world and the
    environment model, then the solve.

    Examples
    --------
    >>> solve_pursuit(10, 10, "2door").winnable, solve_pursuit(10, 10, "1door", "explicit").winnable
    (True, False)
    """
    t0 = time.perf_counter()
    world = pursuit_world(n_rows, n_cols, layout)
    env = pursuit_env(world, layout, connectivity)
    t1 = time.perf_counter()
    sol = solve_product_game(env, world.grid, world.static_blocked, world.start_cell, world.goal_cell, 1,
                             collision="lose", connectivity=connectivity, corner_cutting=connectivity == "full",
                             method=method, witness="planner")
    setup = t1 - t0
    return PursuitResult(layout, (n_rows, n_cols), sol.method, sol.winnable, sol.vertices, sol.edges,
                         setup + sol.build_seconds, sol.solve_seconds, sol.start_rank)

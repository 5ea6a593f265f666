"""The paper's wavefront planner under many environment states at once: distances and descent moves.

The probability routes (:mod:`otg_games.probability.exact`,
:mod:`otg_games.probability.rounds`) need, for every environment state of
a game face and every free cell, the wavefront's label (the distance to
the goal) and its descent move.  One breadth-first search from the goal
over boolean images of a chunk of states computes them: its layers are
one shifted slice per move, and the planner's own rule picks the move
(:func:`otg_games.planners.wavefront_labels`, then
:func:`otg_games.planners.descent_successors`: a neighbour one label
lower, ties to the centre nearest the goal's, then to the lowest index;
tested against the planner run state by state).
"""

from __future__ import annotations

from typing import Iterator

import numpy as np

from abstraction import EnvModel, flat_offsets, legal_moves_batch
from cases import World
from otg_games.planners import LABEL_GOAL, LABEL_OBSTACLE, LABEL_UNREACHABLE

__all__ = ["descent_tables", "descent_on_blocked"]

#: Cells x states x moves of one chunk's boolean images.
_CHUNK_BITS = 2e7


def descent_tables(world: World, env: EnvModel, cells: np.ndarray,
                   ) -> Iterator[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
    """Chunks of environment states with the wavefront's tables over ``cells``.

    Parameters
    ----------
    world : World
        The world (grid, static obstacles, start, goal).
    env : EnvModel
        The environment's game face (its states and moves).
    cells : int64[k]
        Free flat cells (the columns of the tables).

    Yields
    ------
    states : int64[s]
    dist : int32[s, k]
        Moves from each cell to the goal under each state's occupancy (-1:
        no path, or the cell is occupied).
    nxt : int64[s, k]
        The flat cell the wavefront moves to (the cell itself: no path, or
        at the goal).
    legal : bool[n_moves - 1, s, n_cells]
        Which non-stay move is legal from which cell (whole grid).

    Examples
    --------
    >>> from cases import build_case, get_world, paper_case
    >>> w = get_world("paper-2d")
    >>> model = build_case(w, paper_case("2a", w, count=1))
    >>> env = model.rules.game_face(model)
    >>> states, dist, nxt, _ = next(descent_tables(w, env, np.array([w.start_cell])))
    >>> int(dist[0, 0])                     # no obstacle yet: the static shortest path
    43
    """
    chunk = max(1, int(_CHUNK_BITS // (world.grid.n_cells * (flat_offsets(world.grid).shape[0]))))
    for lo in range(0, env.n_states, chunk):
        states = np.arange(lo, min(env.n_states, lo + chunk))
        blocked = env.occupancy(states) | world.static_blocked[None, :]
        dist, nxt, legal = descent_on_blocked(world, blocked, cells)
        yield states, dist, nxt, legal


def descent_on_blocked(world: World, blocked: np.ndarray, cells: np.ndarray
                       ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The wavefront's distances and descent moves over ``cells`` for many blocked images at once.

    Parameters
    ----------
    world : World
        The world (grid, goal; the images already hold the static obstacles).
    blocked : bool[s, n_cells]
        Every state's blocked cells.
    cells : int64[k]
        The cells asked about.

    Returns
    -------
    dist : int32[s, k]
        Moves to the goal (-1: no path, or the cell is blocked).
    nxt : int64[s, k]
        The cell the wavefront moves to (the cell itself: no path, or at the goal).
    legal : bool[n_moves - 1, s, n_cells]
        Which non-stay move is legal from which cell.

    Examples
    --------
    >>> from cases import build_world
    >>> w = build_world([[0, 1.2], [0, 0.4]], 0.2, [0.2, 0.2], [1.0, 0.2])
    >>> dist, nxt, _ = descent_on_blocked(w, np.zeros((1, 3), dtype=bool), np.array([0]))
    >>> int(dist[0, 0]), int(nxt[0, 0])
    (2, 1)
    """
    grid, goal, n = world.grid, world.goal_cell, world.grid.n_cells
    offsets = flat_offsets(grid)[1:]
    cells = np.asarray(cells, dtype=np.int64)
    blocked = np.asarray(blocked, dtype=bool)
    dest = np.clip(cells[:, None] + offsets[None, :], 0, n - 1)          # (cells, moves); legal keeps it inside
    d2 = ((grid.unravel(dest.ravel()) - grid.unravel(goal)) ** 2).sum(axis=-1).reshape(dest.shape)
    # per cell, the moves in tie-break order: the first good one is the descent's (argmin of d2 * n + dest)
    order = np.argsort(d2 * n + dest, axis=1, kind="stable")
    dest_sorted = np.take_along_axis(dest, order, axis=1)
    legal = np.ascontiguousarray(legal_moves_batch(grid, blocked)[:, :, 1:].transpose(2, 0, 1))  # (move, s, c)
    dist = np.full(blocked.shape, -1, dtype=np.int32)
    frontier = np.zeros(blocked.shape, dtype=bool)
    frontier[:, goal] = ~blocked[:, goal]
    dist[frontier] = 0
    depth = 0
    while frontier.any():
        depth += 1
        reached = np.zeros_like(frontier)
        for m, off in enumerate(offsets.tolist()):
            if off == 0:  # a move along an axis one cell long: never legal (and no slice to shift)
                continue
            step = frontier & legal[m]  # the moves are symmetric: from the frontier outwards
            if off > 0:
                reached[:, off:] |= step[:, :-off]
            else:
                reached[:, :off] |= step[:, -off:]
        reached &= dist < 0
        dist[reached] = depth
        frontier = reached
    dist[blocked] = -1
    labels = np.where(dist >= 0, dist + LABEL_GOAL, LABEL_UNREACHABLE).astype(np.int32)
    labels[blocked] = LABEL_OBSTACLE
    s_count = blocked.shape[0]
    here = labels[:, cells]
    legal_sorted = legal[order.T[:, None, :], np.arange(s_count)[None, :, None], cells[None, None, :]]
    good = legal_sorted.transpose(1, 2, 0) & (labels[:, dest_sorted] == (here - 1)[:, :, None])
    good &= (here > LABEL_GOAL)[:, :, None]
    best = np.argmax(good, axis=2)  # the first good move in tie-break order
    nxt = np.where(good.any(axis=2), dest_sorted[np.arange(cells.shape[0])[None, :], best], cells[None, :])
    return dist[:, cells], nxt, legal

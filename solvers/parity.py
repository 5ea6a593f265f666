"""Parity games: Zielonka's recursive algorithm with strategies (run on an explicit stack)."""

from __future__ import annotations

from typing import Any

import numpy as np

from solvers._kernels import NO_MOVE, attractor_kernel, pick_successor
from solvers.errors import InvalidGameError
from solvers.graph import GameGraph
from solvers.objectives import Parity, Solution

__all__ = ["solve_parity", "compress_priorities"]


def compress_priorities(priority: np.ndarray) -> np.ndarray:
    """Map priorities to a dense range with the same winner everywhere.

    Distinct priorities are sorted; runs of consecutive values of the same
    parity merge into one.  The result keeps each vertex's parity and the
    order between priorities of different parity, hence every play's winner.

    Examples
    --------
    >>> compress_priorities(np.array([0, 2, 4, 7, 9, 10])).tolist()
    [0, 0, 0, 1, 1, 2]
    """
    values, inverse = np.unique(priority, return_inverse=True)
    if values.shape[0] == 0:
        return np.zeros(priority.shape, dtype=np.int64)
    parity = values % 2
    # A new level whenever the parity flips; the first level keeps its parity.
    level = np.concatenate([[0], np.cumsum(parity[1:] != parity[:-1])]) + parity[0]
    return level[inverse].reshape(priority.shape)


class _Zielonka:
    """Recursive solver state: the game, priorities and scratch arrays."""

    def __init__(self, game: GameGraph, priority: np.ndarray) -> None:
        self.game = game
        self.priority = priority
        rindptr, rindices = game.reverse
        self.rev = (rindptr, rindices)

    def attr(self, target: np.ndarray, player: int, within: np.ndarray):
        return attractor_kernel(
            self.game.owner, self.game.indptr, self.game.indices,
            self.rev[0], self.rev[1], target, player, within,
        )

    def stay(self, region: np.ndarray, player: int, stay_in: np.ndarray) -> np.ndarray:
        movers = region & (self.game.owner == player)
        return pick_successor(self.game.indptr, self.game.indices, movers, stay_in)

    def solve(self, alive: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Solve the subgame ``alive`` (no dead ends inside).

        Returns ``(winner0 mask, strategy0, strategy1)``; strategies are
        filled on the alive vertices of each player's own region.  The
        recursion runs on an explicit stack of generators (one per level,
        each yielding the subgame it needs solved), so thousands of
        priorities never meet Python's recursion limit.
        """
        stack = [self._solve_level(alive)]
        result = None
        while stack:
            try:
                sub = stack[-1].send(result)
            except StopIteration as done:
                stack.pop()
                result = done.value
                continue
            result = None
            stack.append(self._solve_level(sub))
        return result

    def _solve_level(self, alive: np.ndarray):
        """One level of Zielonka's algorithm: yields each subgame to solve, receives its solution.

        The second recursive call is run as a loop, so the depth is bounded
        by the number of priorities.
        """
        n = self.game.n_vertices
        strat = [np.full(n, NO_MOVE, dtype=np.int32), np.full(n, NO_MOVE, dtype=np.int32)]
        win0 = np.zeros(n, dtype=bool)
        alive = alive.copy()
        while alive.any():
            top = int(self.priority[alive].max())
            p = top % 2
            q = 1 - p
            tops = alive & (self.priority == top)
            a_region, _, a_strategy = self.attr(tops, p, alive)
            w0, s0, s1 = yield alive & ~a_region
            sub = (s0, s1)
            w_q = (w0 if q == 0 else ~w0) & alive & ~a_region
            if not w_q.any():
                # p wins all that is left: by its sub-strategy in the subgame,
                # by attracting to the top priority, and at the top vertices
                # by any move that stays in the game.
                inner = alive & ~a_region
                strat[p][inner] = sub[p][inner]
                pulled = a_region & ~tops
                strat[p][pulled] = a_strategy[pulled]
                at_top = tops & (self.game.owner == p)
                strat[p][at_top] = self.stay(at_top, p, alive)[at_top]
                if p == 0:
                    win0 |= alive
                return win0, strat[0], strat[1]
            # q wins w_q and its attractor for good; solve the rest again.
            b_region, _, b_strategy = self.attr(w_q, q, alive)
            strat[q][w_q] = sub[q][w_q]
            pulled = b_region & ~w_q
            strat[q][pulled] = b_strategy[pulled]
            if q == 0:
                win0 |= b_region
            alive &= ~b_region
        return win0, strat[0], strat[1]


def solve_parity(game: GameGraph, priority: Any) -> Solution:
    """Solve a max-parity game (PGSolver convention) by Zielonka's algorithm.

    Player 0 wins a play whose highest priority seen infinitely often is
    even; a player who cannot move loses.

    Parameters
    ----------
    game : GameGraph
        The game graph.
    priority : int array of shape (n,), non-negative
        A priority per vertex.

    Returns
    -------
    Solution
        ``winner`` (int8[n]) says who wins from each vertex; ``strategy[p]``
        is winning for p on its region.

    Raises
    ------
    InvalidGameError
        For a priority array of the wrong shape, not integers, or negative.

    Notes
    -----
    Dead ends are settled first (each player's attractor of the other's
    dead ends); the rest has none.  Priorities are compressed
    (:func:`compress_priorities`).  Worst case exponential in the number of
    priorities; each recursion level costs O(|V| + |E|).

    References
    ----------
    W. Zielonka, "Infinite games on finitely coloured graphs with
    applications to automata on infinite trees", TCS 200 (1998).

    Examples
    --------
    >>> from solvers import GameGraph
    >>> game = GameGraph.from_edges([0, 1], [0, 0, 1], [0, 1, 0])
    >>> solve_parity(game, [2, 1]).winner.tolist()
    [0, 0]
    """
    prio = np.asarray(priority)
    n = game.n_vertices
    if prio.shape != (n,):
        raise InvalidGameError(f"priority must have shape ({n},), got {prio.shape}")
    if n and not np.issubdtype(prio.dtype, np.integer):
        raise InvalidGameError(f"priority must be integers, got dtype {prio.dtype}")
    if n and prio.min() < 0:
        raise InvalidGameError(f"priority must be non-negative; vertex {int(np.argmin(prio))} has {prio.min()}")
    prio = prio.astype(np.int64)
    solver = _Zielonka(game, compress_priorities(prio) if n else prio)
    everything = np.ones(n, dtype=bool)
    dead = game.out_degree == 0
    strat = [np.full(n, NO_MOVE, dtype=np.int32), np.full(n, NO_MOVE, dtype=np.int32)]
    # Player p wins where it can force the play into the other's dead end.
    win1_dead, _, s1_dead = solver.attr(dead & (game.owner == 0), 1, everything)
    win0_dead, _, s0_dead = solver.attr(dead & (game.owner == 1), 0, everything)
    alive = ~win0_dead & ~win1_dead
    w0, s0, s1 = solver.solve(alive)
    winner = np.where(win0_dead | (w0 & alive), 0, 1).astype(np.int8)
    strat[0] = np.where(win0_dead, s0_dead, s0).astype(np.int32)
    strat[1] = np.where(win1_dead, s1_dead, s1).astype(np.int32)
    return Solution(objective=Parity(priority=prio), winner=winner, strategy=(strat[0], strat[1]))

"""Minimax move counts: the least number of counted moves a player can guarantee.

The attractor's rank counts every move of the play, the opponent's too.  In
a product game only the planner's moves are agent moves, so the number a
user asks for ("in how many moves does the robot reach the goal, at worst?")
is the value of a min-cost reachability game whose counted moves cost 1 and
the others 0::

    value(v) = 0                                   v in the target
    value(v) = cost(v) + min over successors       v the player's
    value(v) = cost(v) + max over successors       v the opponent's

(infinite where the player cannot force the target; an opponent who cannot
move loses at once, value 0).  With costs 0 and 1 the values are settled in
nondecreasing order, Dijkstra-like, one level at a time: a level's
zero-cost closure first, then the next level: the Dijkstra-like algorithm
for min-cost reachability games with non-negative weights (Khachiyan et
al., Theory Comput. Syst. 43, 2008; Brihaye et al., Acta Inf. 54, 2017).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from solvers._kernels import expand_ranges, unique_ids
from solvers.constants import NO_MOVE
from solvers.graph import GameGraph, check_mask, check_player

__all__ = ["MinimaxMoves", "minimax_moves"]


@dataclass(frozen=True, eq=False)
class MinimaxMoves:
    """Result of :func:`minimax_moves`.

    Attributes
    ----------
    value : int64[n]
        The least number of counted moves to the target that the player can
        guarantee against every opponent play; -1 where it cannot force the
        target at all.
    strategy : int32[n]
        For the player's vertices with a finite value outside the target, a
        successor that achieves the value (value(succ) = value - cost);
        ``NO_MOVE`` elsewhere.  Following it never takes more than
        ``value`` counted moves, whatever the opponent does.
    player : int
    """

    value: np.ndarray
    strategy: np.ndarray
    player: int

    @property
    def region(self) -> np.ndarray:
        """bool[n]: where the player forces the target (the attractor's region)."""
        return self.value >= 0


def minimax_moves(game: GameGraph, target: Any, player: int = 0, *, counted: Any = None,
                  cost: Any = None, target_value: Any = None) -> MinimaxMoves:
    """The minimax number of counted moves to ``target``, and a strategy achieving it.

    Parameters
    ----------
    game : GameGraph
        The game graph.
    target : bool[n] mask or array of vertex ids
        The vertices to reach.
    player : {0, 1}
        The player who wants to reach the target in few moves.
    counted : bool[n] mask, optional
        Vertices whose move costs 1 (default: the player's); every other
        move costs 0.
    cost : int64[n], optional
        The cost of leaving each vertex, any non-negative whole number (for
        example a long wait charged at once); overrides ``counted``.
    target_value : int64[n], optional
        What reaching each target vertex is worth (default 0): a play that
        reaches target t costs its moves so far plus ``target_value[t]``
        (for example a lower bound of what is left from an unexplored
        vertex).  Non-negative whole numbers; read on the targets only.

    Returns
    -------
    MinimaxMoves

    Raises
    ------
    ValueError
        When ``cost`` has the wrong shape or a negative entry.

    Notes
    -----
    O(|V| + |E|) array work: every vertex enters one frontier, every edge is
    gathered once through the predecessor CSR; the loops run over levels
    (distinct values) and zero-cost waves, never over vertices.

    Examples
    --------
    Player vertex 0 may go to the target 3 through the opponent's vertex 1
    (which may detour through the player's vertex 2) or wait at 0 forever:

    >>> game = GameGraph.from_edges([0, 1, 0, 0], [0, 0, 1, 1, 2], [0, 1, 3, 2, 3])
    >>> mm = minimax_moves(game, [3])
    >>> mm.value.tolist(), mm.strategy.tolist()
    ([2, 1, 1, 0], [1, -1, 3, -1])
    """
    player = check_player(player)
    target_mask = check_mask(game, target, "target")
    mine = game.owner == player
    if cost is not None:
        cost = np.asarray(cost, dtype=np.int64)
        if cost.shape != (game.n_vertices,) or (cost < 0).any():
            raise ValueError(f"cost must be {game.n_vertices} non-negative whole numbers")
    else:
        cost = (mine if counted is None else check_mask(game, counted, "counted")).astype(np.int64)
    n = game.n_vertices
    rindptr, rindices = game.reverse
    value = np.full(n, -1, dtype=np.int64)
    strategy = np.full(n, NO_MOVE, dtype=np.int32)
    remaining = game.out_degree.astype(np.int64)
    start = target_mask | (~mine & (remaining == 0))
    value[start] = 0
    pending: dict[int, list[np.ndarray]] = {0: [np.flatnonzero(start)]}
    if target_value is not None:
        target_value = np.asarray(target_value, dtype=np.int64)
        if target_value.shape != (n,) or (target_value[target_mask] < 0).any():
            raise ValueError(f"target_value must be {n} whole numbers, non-negative on the targets")
        value[target_mask] = target_value[target_mask]
        starts = np.flatnonzero(start)
        pending = {}
        for v in np.unique(value[starts]).tolist():
            pending[int(v)] = [starts[value[starts] == v]]
    stamp = np.empty(n, dtype=np.int64)  # scratch of unique_ids: distinct ids in O(k), no sort
    while pending:
        level = min(pending)
        frontier = unique_ids(np.concatenate(pending.pop(level)), stamp)
        while frontier.shape[0]:
            positions, lengths = expand_ranges(rindptr, frontier)
            preds = rindices[positions].astype(np.int64)
            succs = np.repeat(frontier, lengths)
            still_open = value[preds] < 0
            preds, succs = preds[still_open], succs[still_open]
            own = mine[preds]
            # the player's vertices take a settled successor: all of this wave's cost the same
            own_preds, own_succs = preds[own], succs[own]
            stamp[own_preds] = np.arange(own_preds.shape[0])
            keep = np.flatnonzero(stamp[own_preds] == np.arange(own_preds.shape[0]))
            joined_p = own_preds[keep]
            value[joined_p] = level + cost[joined_p]
            strategy[joined_p] = own_succs[keep]
            # the opponent's join when their last successor settles (the worst one)
            theirs = preds[~own]
            np.subtract.at(remaining, theirs, 1)
            joined_o = unique_ids(theirs[remaining[theirs] == 0], stamp)
            value[joined_o] = level + cost[joined_o]
            joined = np.concatenate([joined_p, joined_o])
            paid = cost[joined]
            later = joined[paid > 0]
            if later.shape[0]:
                for c in np.unique(paid[paid > 0]).tolist():  # a few distinct costs: 1, and long waits
                    pending.setdefault(level + c, []).append(later[paid[paid > 0] == c])
            frontier = joined[paid == 0]
    return MinimaxMoves(value=value, strategy=strategy, player=player)

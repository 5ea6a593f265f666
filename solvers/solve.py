"""Solvers for reachability, safety, reach-avoid, Büchi and co-Büchi games.

Each returns a :class:`~solvers.objectives.Solution` carrying both players'
winning regions and strategies.  All are built from
:func:`~solvers.attractor.attractor`; Büchi and co-Büchi are the classic
nested fixed points (O(|V| · (|V| + |E|)) in the worst case).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from solvers._kernels import NO_MOVE, attractor_kernel, pick_successor
from solvers.graph import GameGraph, check_mask, check_player
from solvers.objectives import Buchi, CoBuchi, ReachAvoid, Reachability, Safety, Solution

__all__ = [
    "solve_reachability",
    "solve_safety",
    "solve_reach_avoid",
    "solve_buchi",
    "solve_cobuchi",
]


def _attr(game: GameGraph, target: np.ndarray, player: int, within: np.ndarray | None = None,
          forbidden: np.ndarray | None = None):
    rindptr, rindices = game.reverse
    return attractor_kernel(
        game.owner, game.indptr, game.indices, rindptr, rindices, target, player, within, forbidden
    )


def _stay_strategy(game: GameGraph, region: np.ndarray, player: int, stay_in: np.ndarray) -> np.ndarray:
    """A move for ``player``'s vertices in ``region`` to some successor in ``stay_in``."""
    movers = region & (game.owner == player)
    return pick_successor(game.indptr, game.indices, movers, stay_in)


def _winner_array(region_of_player: np.ndarray, player: int) -> np.ndarray:
    return np.where(region_of_player, player, 1 - player).astype(np.int8)


def _pair(player: int, mine: np.ndarray, theirs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return (mine, theirs) if player == 0 else (theirs, mine)


def _reach_avoiding(game: GameGraph, target: np.ndarray, player: int, avoid: np.ndarray | None):
    """Reachability for ``player`` to ``target`` before any ``avoid`` vertex;
    reaching ``avoid`` wins for the opponent (a bad sink)."""
    region, rank, strategy = _attr(game, target, player, None, avoid)
    opponent = 1 - player
    lost = ~region
    # The opponent keeps the play out of the attractor: a successor outside it
    # exists for each of its vertices there (else the vertex would be attracted).
    counter = _stay_strategy(game, lost, opponent, lost)
    if avoid is not None:
        counter[avoid] = NO_MOVE  # the opponent has already won there: nothing is owed
    return region, rank, strategy, counter


def solve_reachability(game: GameGraph, target: Any, player: int = 0) -> Solution:
    """Reachability game: ``player`` wants to visit ``target``.

    Parameters
    ----------
    game : GameGraph
        The game graph.
    target : bool[n] mask or vertex ids
        The vertices to reach.
    player : {0, 1}
        The player the objective is for (0 or 1).

    Returns
    -------
    Solution
        ``rank`` is the worst-case number of moves to the target.

    Examples
    --------
    >>> from solvers import GameGraph
    >>> game = GameGraph.from_edges([0, 1, 0], [0, 1, 1], [1, 2, 0])
    >>> sol = solve_reachability(game, [2])
    >>> sol.winner.tolist()       # vertex 1 (environment) may escape to 0, 0 must go to 1
    [1, 1, 0]
    """
    player = check_player(player)
    target = check_mask(game, target, "target")
    region, rank, strategy, counter = _reach_avoiding(game, target, player, None)
    return Solution(
        objective=Reachability(target=target, player=player),
        winner=_winner_array(region, player),
        strategy=_pair(player, strategy, counter),
        rank=rank,
    )


def solve_safety(game: GameGraph, safe: Any, player: int = 0) -> Solution:
    """Safety game: ``player`` wants to stay in ``safe`` forever.

    The opponent's region is its attractor of the unsafe vertices; the rest
    is a trap for the opponent, inside which ``player`` stays.

    Parameters
    ----------
    game : GameGraph
        The game graph.
    safe : bool or index array
        The vertices ``player`` must never leave.
    player : {0, 1}
        The player the objective is for (0 or 1).

    Returns
    -------
    Solution
        Both players' regions and strategies.

    Examples
    --------
    >>> from solvers import GameGraph
    >>> game = GameGraph.from_edges([0, 0, 1], [0, 0, 1, 2], [0, 1, 2, 0])
    >>> solve_safety(game, [True, False, True]).winner.tolist()  # 0 loops; 2 must return to 0
    [0, 1, 0]
    """
    player = check_player(player)
    safe = check_mask(game, safe, "safe")
    opponent = 1 - player
    region, rank, strategy = _attr(game, ~safe, opponent)
    keep = ~region
    mine = _stay_strategy(game, keep, player, keep)
    return Solution(
        objective=Safety(safe=safe, player=player),
        winner=_winner_array(keep, player),
        strategy=_pair(player, mine, strategy),
        rank=rank,
    )


def solve_reach_avoid(game: GameGraph, target: Any, avoid: Any, player: int = 0) -> Solution:
    """Reach-avoid game: visit ``target`` before any vertex of ``avoid``.

    A vertex in both sets is an ``avoid`` vertex.

    Parameters
    ----------
    game : GameGraph
        The game graph.
    target : bool or index array
        The vertices to reach.
    avoid : bool or index array
        The vertices the play must never visit.
    player : {0, 1}
        The player the objective is for (0 or 1).

    Returns
    -------
    Solution
        Both players' regions and strategies; ``rank`` counts moves to the
        target for ``player``.

    Examples
    --------
    >>> from solvers import GameGraph
    >>> game = GameGraph.from_edges([0, 0, 0, 0], [0, 0, 1, 2], [1, 2, 3, 3])
    >>> solve_reach_avoid(game, [3], [1]).winner.tolist()
    [0, 1, 0, 0]
    """
    player = check_player(player)
    target = check_mask(game, target, "target")
    avoid = check_mask(game, avoid, "avoid")
    region, rank, strategy, counter = _reach_avoiding(game, target & ~avoid, player, avoid)
    return Solution(
        objective=ReachAvoid(target=target, avoid=avoid, player=player),
        winner=_winner_array(region, player),
        strategy=_pair(player, strategy, counter),
        rank=rank,
    )


def _buchi_core(game: GameGraph, accepting: np.ndarray, player: int):
    """Nested fixed point; returns (region of player, strategy, opponent strategy)."""
    n = game.n_vertices
    opponent = 1 - player
    is_player = game.owner == player
    alive = np.ones(n, dtype=bool)
    opp_strategy = np.full(n, NO_MOVE, dtype=np.int32)
    while True:
        # A player vertex with no move left in the subgame is lost even if accepting.
        succ_in = np.zeros(game.n_edges + 1, dtype=np.int64)
        np.cumsum(alive[game.indices], out=succ_in[1:])
        has_move = (succ_in[game.indptr[1:]] - succ_in[game.indptr[:-1]]) > 0
        good = accepting & alive & (has_move | ~is_player)
        reach, _, reach_strategy = _attr(game, good, player, alive)
        trap = alive & ~reach  # the opponent keeps the play out of `good` from here
        if not trap.any():
            mine = reach_strategy.copy()
            at_good = good & is_player
            mine[at_good] = _stay_strategy(game, at_good, player, alive)[at_good]
            return alive, mine, opp_strategy
        stay = _stay_strategy(game, trap, opponent, trap)
        lost, _, pull = _attr(game, trap, opponent, alive)
        opp_strategy[trap] = stay[trap]
        pulled = lost & ~trap
        opp_strategy[pulled] = pull[pulled]
        alive &= ~lost


def solve_buchi(game: GameGraph, accepting: Any, player: int = 0) -> Solution:
    """Büchi game: ``player`` wants to visit ``accepting`` infinitely often.

    Parameters
    ----------
    game : GameGraph
        The game graph.
    accepting : bool or index array
        The accepting vertices, to be visited infinitely often.
    player : {0, 1}
        The player the objective is for (0 or 1).

    Returns
    -------
    Solution
        Both players' regions and strategies.

    Notes
    -----
    Classic nested fixed point: repeatedly remove the opponent's attractor
    of the vertices from which ``player`` cannot force a visit to an
    accepting vertex that still has a move.  O(|V| · (|V| + |E|)).

    Examples
    --------
    >>> from solvers import GameGraph
    >>> game = GameGraph.from_edges([0, 0, 0], [0, 1, 1, 2], [1, 0, 2, 2])
    >>> solve_buchi(game, [True, False, False]).winner.tolist()
    [0, 0, 1]
    """
    player = check_player(player)
    accepting = check_mask(game, accepting, "accepting")
    region, mine, theirs = _buchi_core(game, accepting, player)
    return Solution(
        objective=Buchi(accepting=accepting, player=player),
        winner=_winner_array(region, player),
        strategy=_pair(player, mine, theirs),
    )


def solve_cobuchi(game: GameGraph, rejecting: Any, player: int = 0) -> Solution:
    """Co-Büchi game: ``player`` wants to visit ``rejecting`` only finitely often.

    It is the dual of the opponent's Büchi game on ``rejecting``.

    Parameters
    ----------
    game : GameGraph
        The game graph.
    rejecting : bool or index array
        The vertices to be visited only finitely often.
    player : {0, 1}
        The player the objective is for (0 or 1).

    Returns
    -------
    Solution
        Both players' regions and strategies.

    Examples
    --------
    >>> from solvers import GameGraph
    >>> game = GameGraph.from_edges([0, 0, 0], [0, 1, 1, 2], [1, 0, 2, 2])
    >>> solve_cobuchi(game, [True, False, False]).winner.tolist()
    [0, 0, 0]
    """
    player = check_player(player)
    rejecting = check_mask(game, rejecting, "rejecting")
    opponent = 1 - player
    region, theirs, mine = _buchi_core(game, rejecting, opponent)
    return Solution(
        objective=CoBuchi(rejecting=rejecting, player=player),
        winner=_winner_array(~region, player),
        strategy=_pair(player, mine, theirs),
    )

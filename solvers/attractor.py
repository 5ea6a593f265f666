"""Attractors: the least fixed point at the heart of every game solver."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from solvers._kernels import attractor_kernel, expand_ranges
from solvers.graph import GameGraph, check_mask, check_player

__all__ = ["Attractor", "attractor", "strategy_depth"]


@dataclass(frozen=True, eq=False)
class Attractor:
    """Result of :func:`attractor`.

    Attributes
    ----------
    region : bool[n]
        Vertices from which ``player`` can force a visit to the target.
    rank : int32[n]
        Least layer containing the vertex (0 on the target), -1 outside the
        region.  Rank is the number of moves ``player`` needs, at worst.
    strategy : int32[n]
        For ``player``'s vertices in ``region`` but not in the target, a
        successor of strictly smaller rank; ``NO_MOVE`` (-1) elsewhere.
    player : int
        The attracting player.
    """

    region: np.ndarray
    rank: np.ndarray
    strategy: np.ndarray
    player: int


def attractor(game: GameGraph, target: Any, player: int, *, within: Any = None) -> Attractor:
    """The ``player``-attractor of ``target``, with ranks and a strategy.

    Layer 0 is ``target``; layer i+1 adds ``player``'s vertices with a
    successor in layer i and the opponent's vertices all of whose successors
    lie in layers <= i (so an opponent dead end joins at layer 1).

    Parameters
    ----------
    game : GameGraph
        The game graph.
    target : bool[n] mask or array of vertex ids
        The vertices to reach.
    player : {0, 1}
        The player the objective is for (0 or 1).
    within : bool[n] mask, optional
        Solve the subgame induced by these vertices: edges leaving it are
        ignored (an opponent vertex whose successors all lie outside is a
        dead end there).

    Returns
    -------
    Attractor

    Notes
    -----
    O(|V| + |E|): a frontier sweep over the predecessor CSR with an
    out-degree counter per opponent vertex; each layer is a handful of
    numpy operations, each edge is gathered once.

    References
    ----------
    E. Grädel, W. Thomas, T. Wilke (eds.), *Automata, Logics, and Infinite
    Games*, LNCS 2500, ch. 2 (attractor construction).

    Examples
    --------
    A planner vertex 0 can move to the target 2 directly; environment vertex
    1 has an escape to 3, so it is not attracted:

    >>> from solvers import GameGraph
    >>> game = GameGraph.from_edges([0, 1, 0, 0], [0, 0, 1, 1, 3], [1, 2, 2, 3, 3])
    >>> attr = attractor(game, [2], player=0)
    >>> attr.region.tolist(), attr.rank.tolist(), attr.strategy.tolist()
    ([True, False, True, False], [1, -1, 0, -1], [2, -1, -1, -1])
    """
    player = check_player(player)
    target_mask = check_mask(game, target, "target")
    within_mask = None if within is None else check_mask(game, within, "within")
    rindptr, rindices = game.reverse
    region, rank, strategy = attractor_kernel(
        game.owner, game.indptr, game.indices, rindptr, rindices, target_mask, player, within_mask
    )
    return Attractor(region=region, rank=rank, strategy=strategy, player=player)


def strategy_depth(game: GameGraph, attr: Attractor, counted: Any = None) -> np.ndarray:
    """Worst-case number of counted moves until the target, following ``attr``'s strategy.

    Parameters
    ----------
    game : GameGraph
        The game graph.
    attr : Attractor
        A solved attractor (its rank per vertex).
    counted : bool[n] mask, optional
        Vertices whose moves count (default: the attracting player's), e.g.
        the planner's vertices of a product game, to count agent moves.

    Returns
    -------
    int64[n]
        0 on the target, -1 outside the region.  The attracting player
        follows its strategy; the opponent picks the worst successor.

    Notes
    -----
    A longest-path sweep over the strategy's DAG in order of rank, one
    layer at a time (O(|V| + |E|)).

    Examples
    --------
    >>> from solvers import GameGraph
    >>> game = GameGraph.from_edges([0, 1, 0, 0], [0, 1, 1, 2, 3], [1, 2, 3, 3, 3])
    >>> attr = attractor(game, [3], player=0)
    >>> strategy_depth(game, attr).tolist()       # 0 -> 1 (env) -> 2 -> 3 is the worst play
    [2, 1, 1, 0]
    """
    n = game.n_vertices
    counted_mask = (game.owner == attr.player) if counted is None else check_mask(game, counted, "counted")
    add = counted_mask.astype(np.int64)
    depth = np.full(n, -1, dtype=np.int64)
    rank = attr.rank
    inside = rank >= 0
    depth[rank == 0] = 0
    key = np.where(inside, rank, np.iinfo(np.int32).max)  # vertices outside sort last
    order = np.argsort(key, kind="stable")
    bounds = np.searchsorted(key[order], np.arange(1, (rank.max() if inside.any() else 0) + 2))
    mine = game.owner == attr.player
    for r in range(1, bounds.shape[0]):
        layer = order[bounds[r - 1] : bounds[r]]
        if not layer.shape[0]:
            continue
        own = layer[mine[layer]]
        depth[own] = add[own] + depth[attr.strategy[own]]
        other = layer[~mine[layer]]
        if other.shape[0]:
            positions, lengths = expand_ranges(game.indptr, other)
            worst = np.zeros(other.shape[0], dtype=np.int64)
            has = lengths > 0
            if positions.shape[0]:
                starts = np.cumsum(lengths) - lengths
                worst[has] = np.maximum.reduceat(depth[game.indices[positions]], starts[has])
            depth[other] = add[other] + worst
    return depth

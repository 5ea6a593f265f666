"""An independent certificate checker for game solutions.

:func:`verify_solution` shares no code with the solvers beyond
:class:`~solvers.graph.GameGraph`: it checks the claims of a solution from
first principles, so a bug in an attractor cannot hide behind the same bug
in its check.

What is checked, for each player x and its region W_x:

* the regions partition the vertices;
* *closure*: at x's vertices of W_x (where a move is owed) the strategy
  names an edge into W_x; at the opponent's vertices of W_x every
  successor is in W_x (an opponent dead end is a win for x);
* *progress* for reachability-type goals: the rank is defined on W_x and
  strictly decreases along the strategy and along every opponent move
  until the target is reached;
* *containment* for safety-type goals: W_x stays in the safe set;
* *cycles* for Büchi, co-Büchi and parity: in the graph that x's strategy
  leaves (x's strategy edges, all opponent edges, inside W_x), no cycle has
  a highest priority of the opponent's parity (checked per priority with
  strongly connected components).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from solvers.errors import VerificationError
from solvers.graph import GameGraph
from solvers.objectives import Buchi, CoBuchi, Objective, Parity, ReachAvoid, Reachability, Safety, Solution

__all__ = ["verify_solution"]


def _first(mask: np.ndarray) -> int:
    return int(np.flatnonzero(mask)[0])


def _fail(mask: np.ndarray, message: str) -> None:
    if mask.any():
        vertex = _first(mask)
        raise VerificationError(message.format(v=vertex), vertex=vertex)


def _as_mask(game: GameGraph, values: np.ndarray, name: str) -> np.ndarray:
    arr = np.asarray(values)
    if arr.dtype != bool or arr.shape != (game.n_vertices,):
        raise VerificationError(f"objective field {name} must be a bool mask of shape ({game.n_vertices},)")
    return arr


def _parity_view(game: GameGraph, objective: Objective) -> np.ndarray | None:
    """Priorities (max-parity, player 0 even) equivalent to an infinitary objective."""
    if isinstance(objective, Parity):
        return np.asarray(objective.priority, dtype=np.int64)
    if isinstance(objective, Buchi):
        acc = _as_mask(game, objective.accepting, "accepting")
        return np.where(acc, 2, 1) if objective.player == 0 else np.where(acc, 1, 0)
    if isinstance(objective, CoBuchi):
        rej = _as_mask(game, objective.rejecting, "rejecting")
        return np.where(rej, 1, 0) if objective.player == 0 else np.where(rej, 2, 1)
    return None


def _settled(game: GameGraph, objective: Objective, player: int) -> tuple[np.ndarray, str | None]:
    """Vertices where ``player`` has already won, and its goal type.

    Goal type is "reach" (needs a decreasing rank), "safe" (needs
    containment) or None (infinitary).
    """
    n = game.n_vertices
    none = np.zeros(n, dtype=bool)
    mine = objective.player == player
    if isinstance(objective, Reachability):
        target = _as_mask(game, objective.target, "target")
        return (target, "reach") if mine else (none, "safe")
    if isinstance(objective, Safety):
        safe = _as_mask(game, objective.safe, "safe")
        return (none, "safe") if mine else (~safe, "reach")
    if isinstance(objective, ReachAvoid):
        target = _as_mask(game, objective.target, "target")
        avoid = _as_mask(game, objective.avoid, "avoid")
        return (target & ~avoid, "reach") if mine else (avoid, "safe")
    return none, None


def _safe_set(game: GameGraph, objective: Objective, player: int) -> np.ndarray:
    """Vertices a safety-type winner must never leave (other than settled ones)."""
    if isinstance(objective, Reachability):
        return ~_as_mask(game, objective.target, "target")
    if isinstance(objective, Safety):
        return _as_mask(game, objective.safe, "safe")
    target = _as_mask(game, objective.target, "target")
    avoid = _as_mask(game, objective.avoid, "avoid")
    return ~(target & ~avoid)


def _restricted_edges(game: GameGraph, region: np.ndarray, player: int, strategy: np.ndarray,
                      settled: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Edges a play can take inside ``region`` when ``player`` follows ``strategy``."""
    src = np.repeat(np.arange(game.n_vertices), np.diff(game.indptr))
    dst = game.indices.astype(np.int64)
    opp = (game.owner[src] != player) & region[src] & ~settled[src]
    movers = np.flatnonzero(region & (game.owner == player) & ~settled)
    s = np.concatenate([src[opp], movers])
    d = np.concatenate([dst[opp], strategy[movers].astype(np.int64)])
    return s, d


def _check_cycles(game: GameGraph, priority: np.ndarray, region: np.ndarray, player: int,
                  src: np.ndarray, dst: np.ndarray) -> None:
    n = game.n_vertices
    bad_priorities = np.unique(priority[region & (priority % 2 != player)])
    for d in bad_priorities:
        low = region & (priority <= d)
        keep = low[src] & low[dst]
        s, t = src[keep], dst[keep]
        graph = sp.csr_matrix((np.ones(s.shape[0], dtype=np.int8), (s, t)), shape=(n, n))
        _, label = connected_components(graph, directed=True, connection="strong")
        size = np.bincount(label, minlength=n)
        self_loop = np.zeros(n, dtype=bool)
        self_loop[s[s == t]] = True
        on_cycle = (size[label] > 1) | self_loop
        # A cycle exists through a vertex of priority d inside `low` iff that
        # vertex lies in a non-trivial SCC of the subgraph.
        _fail(low & (priority == d) & on_cycle,
              f"player {player}'s strategy lets the opponent cycle through vertex {{v}} "
              f"whose priority {int(d)} is the highest on that cycle and of the wrong parity")


def verify_solution(game: GameGraph, objective: Objective, solution: Solution) -> None:
    """Check that ``solution`` is a correct, fully witnessed solution of ``objective``.

    Parameters
    ----------
    game : GameGraph
        The game graph.
    objective : Reachability, Safety, ReachAvoid, Buchi, CoBuchi or Parity
        Passed separately from the solution, so the check does not trust the
        solution's own copy.
    solution : Solution
        The claimed solution.

    Raises
    ------
    VerificationError
        Naming the first bad vertex (also in its ``vertex`` attribute).

    Examples
    --------
    >>> import numpy as np
    >>> from solvers import GameGraph, Reachability, solve_reachability
    >>> game = GameGraph.from_edges([0, 0], [0, 1], [1, 1])
    >>> target = np.array([False, True])
    >>> verify_solution(game, Reachability(target), solve_reachability(game, target))
    """
    n = game.n_vertices
    winner = np.asarray(solution.winner)
    if winner.shape != (n,):
        raise VerificationError(f"winner must have shape ({n},), got {winner.shape}")
    _fail(~np.isin(winner, (0, 1)), "winner of vertex {v} is neither 0 nor 1")
    priority = _parity_view(game, objective)
    if priority is not None and priority.shape != (n,):
        raise VerificationError(f"priority must have shape ({n},), got {priority.shape}")
    for player in (0, 1):
        region = winner == player
        strategy = np.asarray(solution.strategy[player])
        if strategy.shape != (n,):
            raise VerificationError(f"strategy of player {player} must have shape ({n},)")
        settled, goal = _settled(game, objective, player)
        owes = region & (game.owner == player) & ~settled
        moves = np.where(owes, strategy, -1).astype(np.int64)
        _fail(owes & ~game.has_edge(np.arange(n), moves),
              f"player {player}'s strategy at vertex {{v}} is not an edge of the game")
        _fail(owes & ~region[np.clip(moves, 0, max(n - 1, 0))],
              f"player {player}'s strategy at vertex {{v}} leaves its winning region")
        src = np.repeat(np.arange(n), np.diff(game.indptr))
        escape = region[src] & ~settled[src] & (game.owner[src] != player) & ~region[game.indices]
        _fail(np.bincount(src[escape], minlength=n) > 0,
              f"the opponent of player {player} can leave its winning region from vertex {{v}}")
        if goal == "reach":
            if solution.rank is None:
                raise VerificationError("a reachability-type solution must carry a rank")
            rank = np.asarray(solution.rank, dtype=np.int64)
            _fail(region & (rank < 0), f"vertex {{v}} is won by player {player} but has no rank")
            s, d = _restricted_edges(game, region, player, strategy, settled)
            bad = rank[d] >= rank[s]
            _fail(np.bincount(s[bad], minlength=n) > 0,
                  f"rank does not decrease from vertex {{v}} toward player {player}'s target")
        elif goal == "safe":
            safe = _safe_set(game, objective, player)
            _fail(region & ~settled & ~safe, f"vertex {{v}} of player {player}'s safe region is unsafe")
        else:
            s, d = _restricted_edges(game, region, player, strategy, settled)
            _check_cycles(game, priority, region, player, s, d)

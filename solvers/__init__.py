"""Two-player games on explicit finite graphs.

This package knows nothing of robots.  A game is a :class:`GameGraph`:
CSR arrays ``indptr`` / ``indices`` with an ``owner`` per vertex (0 = the
existential player, 1 = the universal player)::

      0 --> 1 --> 2        owner   = [0, 1, 0]
      ^     |              indptr  = [0, 1, 3, 3]
      +-----+              indices = [1, 0, 2]

Vertex sets are bool masks of shape ``(n,)``.  Every solver returns both
players' winning regions and positional strategies (``NO_MOVE`` = -1 where
no move is owed), checkable by :func:`verify_solution`.

>>> game = GameGraph.from_edges([0, 1, 0], [0, 1, 1], [1, 0, 2])
>>> solve_reachability(game, [2]).winner.tolist()
[1, 1, 0]
"""

from solvers._kernels import expand_ranges
from solvers.attractor import Attractor, attractor, strategy_depth
from solvers.bipartite import BipartiteReach, BipartiteRelation, bipartite_reach, predecessors
from solvers.errors import InvalidGameError, PGSolverFormatError, SolverError, VerificationError
from solvers.constants import NO_MOVE, PLAYER_ENVIRONMENT, PLAYER_PLANNER
from solvers.graph import GameGraph
from solvers.gr1 import GR1ParityGame, GR1Solution, PersistenceParityGame, controllable_predecessor, \
    gr1_parity_game, gr1_parity_game_bytes, gr1_persistence_parity_game, solve_gr1
from solvers.markov import MDP, Bounds, maximal_end_components, prob0, prob1, reach_probability
from solvers.minimax import MinimaxMoves, minimax_moves
from solvers.objectives import Buchi, CoBuchi, Objective, Parity, ReachAvoid, Reachability, Safety, Solution
from solvers.parity import solve_parity
from solvers.pgsolver import parse_pgsolver, read_pgsolver, write_pgsolver
from solvers.solve import solve_buchi, solve_cobuchi, solve_reach_avoid, solve_reachability, solve_safety
from solvers.verify import verify_solution

__all__ = [
    "GameGraph",
    "NO_MOVE",
    "PLAYER_PLANNER",
    "PLAYER_ENVIRONMENT",
    "Attractor",
    "attractor",
    "strategy_depth",
    "BipartiteReach",
    "BipartiteRelation",
    "bipartite_reach",
    "predecessors",
    "expand_ranges",
    "MinimaxMoves",
    "minimax_moves",
    "MDP",
    "Bounds",
    "reach_probability",
    "prob0",
    "prob1",
    "maximal_end_components",
    "Reachability",
    "Safety",
    "ReachAvoid",
    "Buchi",
    "CoBuchi",
    "Parity",
    "Objective",
    "Solution",
    "solve_reachability",
    "solve_safety",
    "solve_reach_avoid",
    "solve_buchi",
    "solve_cobuchi",
    "solve_parity",
    "solve_gr1",
    "GR1Solution",
    "gr1_parity_game",
    "gr1_parity_game_bytes",
    "gr1_persistence_parity_game",
    "PersistenceParityGame",
    "GR1ParityGame",
    "controllable_predecessor",
    "verify_solution",
    "read_pgsolver",
    "write_pgsolver",
    "parse_pgsolver",
    "SolverError",
    "InvalidGameError",
    "VerificationError",
    "PGSolverFormatError",
]

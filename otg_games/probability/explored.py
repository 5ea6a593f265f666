"""Exact probabilities on the explicit game, where the random model needs the covered path (case 3).

Case 3's obstacles appear uniformly among the cells off the path the robot
has covered, so its random process is a finite Markov model only over
states that keep the covered path.  The explicit game
(:func:`abstraction.explore_game` under the kind's own rule, the simulator's
draw: :class:`cases.kinds.placement_rule.PlacementRule`) keeps exactly the
covered cells that matter, so weighting every environment vertex's
successors uniformly (each is one set of ``min(count, room, candidates)``
new cells, the simulator's ``rng.choice(..., replace=False)``: every set
equally likely) makes it an MDP:

* ``planner="optimal"``: the robot chooses among the game's moves (the
  maximal probability of reaching the goal);
* ``planner="wavefront"``: at every planner vertex the paper's wavefront
  move on the obstacles of that state (the descent of its labels, ties as
  the planner breaks them, :func:`otg_games.probability.wavefront_tables.descent_on_blocked`);
  where no path exists the loop stops ("road blocked completely": case 3
  does not wait), a state that never reaches the goal.

Interval iteration (:func:`solvers.reach_probability`) gives sound bounds.
The exploration's work is counted in vertices: past the budget (or the
memory ceiling) the answer is a refusal that gives the size found, never
an estimate.  Constant schedule only (under the paper's the periods grow
without bound); no ``horizon``.

References: the 5 x 2 world of ``tests/otg_games/test_probability_explored.py``
with count 1 and max_total 2 matches an independent PRISM model: 169/210
(best planner) and 4/5 (wavefront).
"""

from __future__ import annotations

import time

import numpy as np

from abstraction import UnsupportedParameterError
from abstraction.exploration import VERTEX_ENVIRONMENT, VERTEX_PLANNER, ExplorationBudgetExceeded, explore_game
from abstraction.phases import build_phases
from cases import CaseSpec, World
from otg_games.probability.model import Probability, product_mdp
from solvers import reach_probability

__all__ = ["explored_probability", "EXPLORED_MAX_VERTICES"]

#: The exploration's budget of vertices (counted: the same answer on every machine).
EXPLORED_MAX_VERTICES = 5_000_000
#: Distinct obstacle sets whose wavefront tables are computed at once.
_WORDS_CHUNK = 4096


def explored_probability(world: World, case: CaseSpec, model, *, planner: str, eps: float, max_bytes: int,
                         max_vertices: int = EXPLORED_MAX_VERTICES):
    """The probability of reaching the goal on the explicit game (module docstring).

    Parameters
    ----------
    world : World
        The world.
    case : CaseSpec
        The case (constant schedule).
    model : CaseModel
        ``build_case(world, case)``.
    planner : {"optimal", "wavefront"}
        The policy.
    eps : float
        Width of the bounds.
    max_bytes : int
        Memory ceiling of the exploration.
    max_vertices : int
        Budget of explored vertices.

    Returns
    -------
    Probability

    Raises
    ------
    UnsupportedParameterError
        Under the paper's schedule, or when the game passes its budget (with the size found).
    """
    from cases.methods.explicit import explicit_rule_of, phase_cap
    from otg_games.probability.wavefront_tables import descent_on_blocked

    t0 = time.perf_counter()
    if case.schedule != "constant":
        raise UnsupportedParameterError(f"{model.rules.title}: the exact model keeps the covered path on the explicit "
                                        "game, under the constant schedule only (the paper's periods grow without "
                                        "bound); estimate it with otg sweep")
    rule = explicit_rule_of(model)
    phases = build_phases(case.period, "constant", phase_cap(model, rule))
    try:
        explored = explore_game(rule, world.grid, world.static_blocked, world.start_cell, world.goal_cell, phases,
                                max_states=max_vertices, max_bytes=max_bytes)
    except ExplorationBudgetExceeded as exc:
        raise UnsupportedParameterError(
            f"{model.rules.title}: the Markov model with the covered path in its state has more than "
            f"{exc.explored:,} states (budget {max_vertices:,}); use a smaller world or count, or estimate it with "
            "otg sweep") from None
    g = explored.game
    n = g.n_vertices
    degree = np.diff(g.indptr)
    src = np.repeat(np.arange(n, dtype=np.int64), degree)
    dst = g.indices.astype(np.int64)
    kind = explored.kind(np.arange(n))
    is_env = kind[src] == VERTEX_ENVIRONMENT
    prob = np.where(is_env, 1.0 / np.maximum(degree[src], 1), 1.0)
    if planner == "wavefront":
        keep = np.zeros(src.shape[0], dtype=bool)
        keep[is_env] = True
        mine = np.flatnonzero((kind == VERTEX_PLANNER) & ~explored.target)
        cells = explored.cell(mine)
        words = explored.words(mine)
        uniq, which = np.unique(words, axis=0, return_inverse=True)
        which = which.reshape(-1)
        nxt = np.full(mine.shape[0], -1, dtype=np.int64)
        free_cells = np.flatnonzero(~world.static_blocked)
        column = np.full(world.grid.n_cells, -1, dtype=np.int64)
        column[free_cells] = np.arange(free_cells.shape[0])
        for lo in range(0, uniq.shape[0], _WORDS_CHUNK):
            part = np.arange(lo, min(uniq.shape[0], lo + _WORDS_CHUNK))
            blocked = np.asarray(rule.occupancy(uniq[part]), dtype=bool) | world.static_blocked[None, :]
            dist, step, _ = descent_on_blocked(world, blocked, free_cells)
            sel = np.flatnonzero((which >= lo) & (which < lo + part.shape[0]))
            row, col = which[sel] - lo, column[cells[sel]]
            nxt[sel] = np.where(dist[row, col] > 0, step[row, col], -1)  # -1: no path, the loop stops
        want = np.full(n, -2, dtype=np.int64)
        want[mine] = nxt
        planner_edge = ~is_env
        keep[planner_edge] = explored.cell(dst[planner_edge]) == want[src[planner_edge]]
        prob = np.where(keep, prob, 0.0)
    mdp = product_mdp(n, src, dst, prob, is_env)
    bounds = reach_probability(mdp, explored.target, maximise=True, eps=eps)
    lo, hi = float(bounds.lower[explored.initial]), float(bounds.upper[explored.initial])
    return Probability(world=world.name, case=case.kind, planner=planner, probability=(lo + hi) / 2, lower=lo,
                       upper=hi, horizon=None, states=n, choices=int(mdp.choice_state.shape[0]),
                       seconds=time.perf_counter() - t0, iterations=bounds.iterations, method="explicit-mdp",
                       reason=f"the explicit game with the covered path in its state: {n:,} vertices")

"""Exact probabilities of reaching the goal where the random model is a finite MDP.

The product game of a case (``abstraction.build_product_game``) has the
planner's vertices, where the robot chooses its move, and the
environment's, where the simulator draws the next change.  Weighting each
environment edge with the case kind's own random rule
(:meth:`cases.CaseKind.change_probabilities`: the uniform draw
:meth:`~cases.AppearingKind.step` samples, not a second copy) makes it a
Markov decision process; :func:`solvers.reach_probability` then gives

* ``planner="optimal"``: the maximal probability of reaching the goal
  (the best any planner can do against the random environment);
* ``planner="wavefront"``: the probability for the paper's replanning
  wavefront, a Markov chain.  It plans at the start of every period and
  follows the plan for T moves; with the environment fixed within the
  period that plan is the descent of the wavefront labels, so its move
  from every (cell, state) is the descent successor whatever the position
  in the period, and any T is exact.  The robot waits in place while no
  path exists (the loop's ``max_wait`` bound on waiting is not modelled:
  this is the probability of *eventually* reaching, or of reaching within
  ``horizon`` moves).

Each comes with sound lower and upper bounds (interval iteration) or, with
``horizon``, exactly.  Cases whose random process is not a finite Markov
model over the game states (3: candidates depend on the covered path; 4:
continuous steps) and the paper's schedule are refused.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.sparse as sp

from abstraction import DEFAULT_MAX_BYTES, InputError, UnsupportedParameterError, build_product_game
from cases import CaseSpec, World, build_case
from solvers import MDP, reach_probability

__all__ = ["Probability", "case_probability", "PLANNERS"]

#: The policies :func:`case_probability` evaluates.
PLANNERS: tuple[str, ...] = ("optimal", "wavefront")


@dataclass(frozen=True)
class Probability:
    """The probability of reaching the goal from the start, with its bounds."""

    world: str
    case: str
    planner: str
    probability: float
    lower: float
    upper: float
    horizon: int | None
    states: int
    choices: int
    seconds: float
    iterations: int

    def summary(self) -> dict[str, Any]:
        """What ``otg probability --json`` prints.

        Returns
        -------
        dict
        """
        return {"world": self.world, "case": self.case, "planner": self.planner, "probability": self.probability,
                "lower": self.lower, "upper": self.upper, "horizon": self.horizon, "states": self.states,
                "choices": self.choices, "seconds": round(self.seconds, 6), "iterations": self.iterations}


def _wavefront_moves(world: World, enc, env) -> np.ndarray:
    """int64[n_planner]: the destination cell the wavefront planner picks at every planner vertex (itself: wait)."""
    from abstraction import flat_offsets, legal_moves
    from otg_games.planners import descent_successors, wavefront_labels

    grid, goal = world.grid, world.goal_cell
    offsets = flat_offsets(grid)
    out = np.empty(enc.n_planner, dtype=np.int64)
    occ_all = env.occupancy(np.arange(env.n_states))
    for s in range(env.n_states):
        blocked = world.static_blocked | occ_all[s]
        legal = legal_moves(grid, blocked)
        labels = wavefront_labels(grid, blocked, goal, legal=legal, offsets=offsets)
        succ = descent_successors(grid, labels, legal, goal, offsets)
        cells = enc.free_cells
        nxt = np.where(succ[cells] >= 0, succ[cells], cells)
        slots = int(enc.planner_slots[s])
        base = int(enc.planner_offset[s])
        for c in range(slots):
            out[base + c * enc.n_free : base + (c + 1) * enc.n_free] = nxt
    return out


def case_probability(world: World, case: CaseSpec, *, planner: str = "optimal", horizon: int | None = None,
                     eps: float = 1e-9, max_gib: float | None = None) -> Probability:
    """The probability that the robot reaches the goal from the start (see the module docstring).

    Parameters
    ----------
    world : World
    case : CaseSpec
    planner : {"optimal", "wavefront"}
    horizon : int, optional
        Within this many agent moves (exact); default: eventually (bounds
        ``eps`` apart).
    eps : float
    max_gib : float, optional
        Memory ceiling of the product game.

    Returns
    -------
    Probability

    Raises
    ------
    InputError
        For a bad planner, horizon or eps; UnsupportedParameterError for a
        kind or schedule without a finite Markov model; GameTooLargeError
        when the game would not fit.

    Examples
    --------
    >>> from cases import get_world, paper_case
    >>> case_probability(get_world("paper-2d"), paper_case("static")).probability
    1.0
    """
    if planner not in PLANNERS:
        raise InputError(f"planner must be one of {', '.join(PLANNERS)}, got {planner!r}")
    if horizon is not None and (isinstance(horizon, bool) or not isinstance(horizon, (int, np.integer))
                                or horizon < 0):
        raise InputError(f"horizon must be a whole number >= 0, got {horizon!r}")
    if not (isinstance(eps, (int, float)) and 0 < float(eps) < 1):
        raise InputError(f"eps must be in (0, 1), got {eps!r}")
    t0 = time.perf_counter()
    model = build_case(world, case)
    rules = model.rules
    rules.check_schedule(model)
    if rules.markov_reason(model):
        raise UnsupportedParameterError(rules.markov_reason(model))
    env = rules.game_face(model)
    if len(env.components) > 1:
        raise UnsupportedParameterError(f"{rules.title}: several independent random components are not modelled")
    max_bytes = DEFAULT_MAX_BYTES if max_gib is None else int(max_gib * 1024**3)
    game, enc = build_product_game(env, world.grid, world.static_blocked, world.start_cell, world.goal_cell,
                                   case.period, max_bytes=max_bytes)
    n = game.n_vertices
    deg = game.out_degree
    src = np.repeat(np.arange(n, dtype=np.int64), deg)
    dst = game.indices.astype(np.int64)
    is_env_edge = game.owner[src] == 1
    prob = np.ones(src.shape[0])
    if is_env_edge.any():
        s_info = enc.decode(src[is_env_edge])
        d_info = enc.decode(dst[is_env_edge])
        old = np.where(s_info["state"] >= 0, s_info["state"], 0)  # a shared vertex: the draw ignores the old state
        prob[is_env_edge] = rules.change_probabilities(model, env, s_info["cell"], old, d_info["state"])
        total = np.bincount(src[is_env_edge], weights=prob[is_env_edge], minlength=n)
        env_vertices = np.flatnonzero((game.owner == 1) & (deg > 0))
        if not np.allclose(total[env_vertices], 1.0):
            raise AssertionError("internal: the change probabilities of an environment vertex do not sum to 1")
    if planner == "wavefront":
        # keep one planner edge per vertex: the wavefront's move (waiting: the stay edge)
        want = _wavefront_moves(world, enc, env)
        planner_edge = ~is_env_edge & (src < enc.n_planner)
        dst_cell = enc.decode(dst[planner_edge])["cell"]
        keep = np.ones(src.shape[0], dtype=bool)
        keep[planner_edge] = dst_cell == want[src[planner_edge]]
        src, dst, prob, is_env_edge = src[keep], dst[keep], prob[keep], is_env_edge[keep]
    # choices: every planner edge alone; every environment vertex's edges together; dead ends loop
    env_rows = np.unique(src[is_env_edge])
    has_out = np.zeros(n, dtype=bool)
    has_out[src] = True
    dead = np.flatnonzero(~has_out)
    row_state = np.concatenate([src[~is_env_edge], env_rows, dead])
    order = np.argsort(row_state, kind="stable")
    rank = np.empty_like(order)
    rank[order] = np.arange(order.shape[0])
    n_planner_rows = int((~is_env_edge).sum())
    env_row_index = np.searchsorted(env_rows, src[is_env_edge]) + n_planner_rows
    row_of_edge = np.zeros(src.shape[0], dtype=np.int64)
    row_of_edge[~is_env_edge] = np.arange(n_planner_rows)
    row_of_edge[is_env_edge] = env_row_index
    rows = np.concatenate([rank[row_of_edge], rank[n_planner_rows + env_rows.shape[0] + np.arange(dead.shape[0])]])
    cols = np.concatenate([dst, dead])
    vals = np.concatenate([prob, np.ones(dead.shape[0])])
    nz = vals > 0
    matrix = sp.csr_matrix((vals[nz], (rows[nz], cols[nz])), shape=(row_state.shape[0], n))
    mdp = MDP(n_states=n, choice_state=row_state[order], probabilities=matrix)
    target = enc.target
    if horizon is None:
        bounds = reach_probability(mdp, target, maximise=True, eps=eps)
        lo, hi, iters = float(bounds.lower[enc.initial_vertex]), float(bounds.upper[enc.initial_vertex]), bounds.iterations
    else:
        lo = hi = _within_moves(mdp, target, game.owner, int(horizon), enc)
        iters = int(horizon)
    return Probability(world=world.name, case=case.kind, planner=planner, probability=(lo + hi) / 2, lower=lo,
                       upper=hi, horizon=horizon, states=n, choices=int(row_state.shape[0]),
                       seconds=time.perf_counter() - t0, iterations=iters)


def _within_moves(mdp: MDP, target: np.ndarray, owner: np.ndarray, horizon: int, enc) -> float:
    """Reach the target within ``horizon`` agent moves: a planner choice costs a move, a draw none."""
    p = mdp.probabilities
    env = np.flatnonzero(owner == 1)
    env_row = mdp.first_choice[env]  # an environment vertex has one choice: its draw
    v = target.astype(float)
    for _ in range(horizon):
        v[env] = (p @ v)[env_row]                       # the draw after a move, on the values left
        v = mdp.bellman(v)  # one more move
        v[target] = 1.0
    v[env] = (p @ v)[env_row]
    return float(v[enc.initial_vertex])

"""What the exact probability routes share: the answer record and the MDP of a weighted game.

:mod:`otg_games.probability.exact` (the product game's MDP, by rounds)
and :mod:`otg_games.probability.explored` (the explicit game's, case 3)
both answer a :class:`Probability` and assemble their MDP with
:func:`product_mdp`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.sparse as sp

from solvers import MDP

__all__ = ["Probability", "product_mdp"]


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
    method: str = "mdp"
    reason: str = ""

    def summary(self) -> dict[str, Any]:
        """What ``otg probability --json`` prints.

        Returns
        -------
        dict
        """
        return {"world": self.world, "case": self.case, "planner": self.planner, "probability": self.probability,
                "lower": self.lower, "upper": self.upper, "horizon": self.horizon, "states": self.states,
                "choices": self.choices, "seconds": round(self.seconds, 6), "iterations": self.iterations,
                "method": self.method, "reason": self.reason}



def product_mdp(n: int, src: np.ndarray, dst: np.ndarray, prob: np.ndarray, is_env_edge: np.ndarray) -> MDP:
    """The MDP of a weighted product game, assembled directly in CSR order (no sort).

    Every planner edge is a choice of its own, every environment vertex's
    edges are one choice (its draw), and a vertex without edges loops on
    itself.  ``src`` must be nondecreasing (the game's CSR order, possibly
    filtered); edges of probability 0 are dropped.
    """
    keep = prob > 0
    if not keep.all():
        src, dst, prob, is_env_edge = src[keep], dst[keep], prob[keep], is_env_edge[keep]
    degree = np.bincount(src, minlength=n)
    dead_ids = np.flatnonzero(degree == 0)
    # every planner edge starts a choice, and so does the first edge of every vertex (an environment
    # vertex's edges are one choice: its draw)
    start = ~is_env_edge
    start[(np.cumsum(degree) - degree)[degree > 0]] = True
    start_edge = np.flatnonzero(start)
    start_state = src[start_edge]
    # a dead end's self-loop (one choice, one entry) goes before the edges of later vertices
    at_edge = np.searchsorted(src, dead_ids)
    at_choice = np.searchsorted(start_state, dead_ids)
    indices = np.insert(dst, at_edge, dead_ids)
    data = np.insert(prob, at_edge, 1.0)
    choice_state = np.insert(start_state, at_choice, dead_ids)
    # a choice's first entry moves by the self-loops inserted before it
    before = np.zeros(start_edge.shape[0] + 1, dtype=np.int64)
    np.add.at(before, at_choice, 1)
    np.cumsum(before, out=before)
    indptr = np.insert(start_edge + before[:-1], at_choice, at_edge + np.arange(dead_ids.shape[0]))
    indptr = np.append(indptr, indices.shape[0])
    matrix = sp.csr_matrix((data, indices, indptr), shape=(indptr.shape[0] - 1, n))
    return MDP(n_states=n, choice_state=choice_state, probabilities=matrix)

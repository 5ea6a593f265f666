"""Winning conditions as small frozen records, and the solution record.

An objective names the vertex sets of a winning condition and the player
who wants it; the other player wants its complement.  Every solver
returns a :class:`Solution` with both players' winning regions and a
positional strategy for each on its own region, so a verdict always comes
with a witness that :func:`solvers.verify_solution` can check.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Union

import numpy as np

__all__ = [
    "Reachability",
    "Safety",
    "ReachAvoid",
    "Buchi",
    "CoBuchi",
    "Parity",
    "Objective",
    "Solution",
]


@dataclass(frozen=True, eq=False)
class Reachability:
    """``player`` wants to visit ``target`` (bool[n]) at least once."""

    target: np.ndarray
    player: int = 0


@dataclass(frozen=True, eq=False)
class Safety:
    """``player`` wants to stay inside ``safe`` (bool[n]) forever."""

    safe: np.ndarray
    player: int = 0


@dataclass(frozen=True, eq=False)
class ReachAvoid:
    """``player`` wants to visit ``target`` without visiting ``avoid`` first.

    A vertex in both sets counts as ``avoid``: it does not win.
    """

    target: np.ndarray
    avoid: np.ndarray
    player: int = 0


@dataclass(frozen=True, eq=False)
class Buchi:
    """``player`` wants to visit ``accepting`` (bool[n]) infinitely often."""

    accepting: np.ndarray
    player: int = 0


@dataclass(frozen=True, eq=False)
class CoBuchi:
    """``player`` wants to visit ``rejecting`` (bool[n]) only finitely often."""

    rejecting: np.ndarray
    player: int = 0


@dataclass(frozen=True, eq=False)
class Parity:
    """Max-parity (PGSolver convention): player 0 wins a play whose highest
    priority seen infinitely often is even, player 1 when it is odd."""

    priority: np.ndarray
    player: int = 0


Objective = Union[Reachability, Safety, ReachAvoid, Buchi, CoBuchi, Parity]


@dataclass(frozen=True, eq=False)
class Solution:
    """Both players' winning regions and strategies for one objective.

    Attributes
    ----------
    objective : Objective
        The condition solved (``objective.player`` is its owner).
    winner : int8[n]
        0 or 1: who wins from each vertex.
    strategy : tuple of two int32[n]
        ``strategy[p][v]`` is player p's move at its own vertex ``v`` of its
        winning region (``NO_MOVE`` = -1 where no move is needed or owed,
        e.g. on a reached target).
    rank : int32[n] or None
        For reachability and reach-avoid: the objective player's attractor
        rank (worst-case moves to the target); for safety: the opponent's
        rank for forcing the play out of ``safe``; -1 outside.  None for the
        infinitary objectives (Büchi, co-Büchi, parity).
    """

    objective: Objective
    winner: np.ndarray
    strategy: tuple[np.ndarray, np.ndarray]
    rank: np.ndarray | None = None

    def region(self, player: int) -> np.ndarray:
        """The winning region of ``player``.

        Parameters
        ----------
        player : {0, 1}
            The player the objective is for (0 or 1).

        Returns
        -------
        bool[n]
        """
        return self.winner == player

    @property
    def region0(self) -> np.ndarray:
        """bool[n]: player 0's winning region."""
        return self.winner == 0

    @property
    def region1(self) -> np.ndarray:
        """bool[n]: player 1's winning region."""
        return self.winner == 1

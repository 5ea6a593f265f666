"""Planner "game": the on-the-go loop plays the attractor strategy.

At each replan the planner reads the simulator's environment state,
abstracts it to its game state, and from the planner vertex
(agent cell, state, 0) follows the strategy for one period: the moves
until the environment's next turn (waiting in place when that is what
wins).  The strategy decreases the attractor rank, so from a winnable
start it reaches the goal within the verdict's ``worst_case_steps`` moves
whatever the environment does, never colliding: its moves avoid the
footprint of the state, which covers the real obstacles.

Outside the winning region there is no winning strategy; the planner then
falls back to the wavefront on the real occupancy (best effort) and says
so in ``fallbacks``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from abstraction import InputError
from cases import CaseModel, CaseSpec, EnvState, World, abstract_state
from otg_games.planners import WavefrontPlanner
from otg_games.verdict import Verdict, solve_case

__all__ = ["GamePlanner"]


@dataclass
class GamePlanner:
    """Follows the winning strategy of a solved case (see the module docs)."""

    verdict: Verdict
    name: str = "game"
    fallback: WavefrontPlanner = field(default_factory=WavefrontPlanner)
    strategy_periods: int = 0
    fallbacks: int = 0
    _state: int | None = None

    @classmethod
    def for_case(cls, world: World, case: CaseSpec, *, max_gib: float | None = None) -> "GamePlanner":
        """Build and solve the game of ``case``; the planner plays its strategy."""
        if case.schedule != "constant":
            raise InputError("the game planner needs schedule = 'constant' (the game is built for a fixed T)")
        return cls(verdict=solve_case(world, case, max_gib=max_gib))

    def observe(self, model: CaseModel, state: EnvState, history) -> None:
        """Called by the loop before each plan: the current environment state."""
        self._state = abstract_state(model, self.verdict.encoding.env, state)

    def plan(self, grid, blocked: np.ndarray, start: int, goal: int) -> np.ndarray | None:
        enc = self.verdict.encoding
        sol = self.verdict.solution
        if self._state is None:
            raise InputError("the game planner must observe the environment before planning")
        v = int(enc.planner_vertex(start, self._state, 0))
        if sol.winner[v] != 0:
            self.fallbacks += 1
            return self.fallback.plan(grid, blocked, start, goal)
        self.strategy_periods += 1
        path = [int(start)]
        strategy = sol.strategy[0]
        while v < enc.n_planner and not enc.target[v]:
            v = int(strategy[v])
            cell = int(enc.decode([v])["cell"][0])
            path.append(cell)
        return np.asarray(path, dtype=np.int64)

"""Planner "game": the on-the-go loop plays the attractor strategy.

At each replan the planner reads the simulator's environment state,
abstracts it to its game state, and from the planner vertex
(agent cell, state, 0) follows the strategy for one period: the moves
until the environment's next turn (waiting in place when that is what
wins).  The strategy decreases the minimax move count, so from a winnable
start it reaches the goal within the verdict's ``worst_case_steps`` moves
whatever the environment does, never colliding: its moves avoid the
footprint of the state, which covers the real obstacles.

A structural solver (case 1's cuts, case 2a's period-one fixpoint) proves
its verdict without a product game; its strategy is a rule on the real
occupancy (:mod:`abstraction.cell_strategies`), which the planner plays
the same way, one period at a time.  A strategy that chooses by where the
movers are (case 4's gap-routes, :class:`abstraction.gap_routes.ObservedRoutes`)
also gets their values on its face and a per-run memory.

Outside the winning region there is no winning strategy; the planner then
falls back to the wavefront on the real occupancy (best effort) and says
so in ``fallbacks``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from abstraction import GameTooLargeError, Grid, InputError, UnsupportedParameterError
from cases import CaseModel, CaseSpec, EnvState, World, abstract_state
from otg_games.planners import Planner, WavefrontPlanner
from otg_games.trace import PlannerStats
from otg_games.verdict import Verdict, solve_case

__all__ = ["GamePlanner"]


@dataclass
class GamePlanner(Planner):
    """Follows the winning strategy of a solved case (see the module docs).

    Attributes
    ----------
    verdict : Verdict
        The solved explicit game whose strategy is played.
    name : str
    fallback : WavefrontPlanner
        Plans outside the winning region.
    env_state : int or None
        The game state of the environment, set by :meth:`observe` before
        every plan (the planner's whole state besides its counters).
    counts : PlannerStats
        Periods planned by the strategy and by the fallback.
    env_values : int64[k] or None
        For a structural strategy that sees the movers
        (:class:`abstraction.gap_routes.ObservedRoutes`): each component's
        value on its face, set by :meth:`observe`.
    memory : dict
        That strategy's per-run state (a fresh planner per run).

    Examples
    --------
    >>> from cases import get_world, paper_case
    >>> from otg_games.loop import run_on_the_go
    >>> world = get_world("paper-2d")
    >>> planner = GamePlanner.for_case(world, paper_case("1", count=1))
    >>> trace = run_on_the_go(world, paper_case("1", count=1), planner, seed=0)
    >>> trace.outcome.value, trace.planner_stats.fallbacks
    ('reached', 0)
    """

    verdict: Verdict
    name: str = "game"
    fallback: WavefrontPlanner = field(default_factory=WavefrontPlanner)
    env_state: int | None = None
    changes: int = 0
    counts: PlannerStats = field(default_factory=PlannerStats)
    env_values: np.ndarray | None = None
    memory: dict = field(default_factory=dict)

    @property
    def strategy_periods(self) -> int:
        """Periods planned by the winning strategy."""
        return self.counts.strategy_periods

    @property
    def fallbacks(self) -> int:
        """Periods planned by the wavefront fallback."""
        return self.counts.fallbacks

    @classmethod
    def for_case(cls, world: World, case: CaseSpec, *, max_gib: float | None = None) -> "GamePlanner":
        """Solve ``case``; the planner plays the winning strategy of the method that decided it.

        Parameters
        ----------
        world : World
        case : CaseSpec
        max_gib : float, optional
            Memory ceiling for the game.

        Returns
        -------
        GamePlanner

        Raises
        ------
        InputError
            When no method with a playable strategy applies (for example
            the paper's schedule in a case that has no exact method for it).
        GameTooLargeError
            When the game would not fit, unless a structural method proved
            the case not winnable: then the planner is the wavefront
            fallback throughout (its fallback count says so).
        """
        verdict = solve_case(world, case, max_gib=max_gib)
        product = verdict.product
        if product is None or (product.strategy is None and product.moves is None):
            try:
                verdict = solve_case(world, case, method="explicit", max_gib=max_gib)
            except (GameTooLargeError, UnsupportedParameterError):
                if verdict.winnable is not False or product is None:
                    raise
                # not winnable by a structural method and no explicit game: the start lies outside the
                # winning region, and no region is known to re-enter, so every period is the fallback's
        return cls(verdict=verdict)

    def observe(self, model: CaseModel, state: EnvState, history: Sequence[int]) -> None:
        # Record the game state of the simulator's environment state (and how many changes it has seen).
        self.changes = int(state.changes)
        if self.verdict.product.moves is not None:
            self.env_state = abstract_state(model, self.verdict.encoding.env, state)
        strategy = self.verdict.product.strategy
        if getattr(strategy, "observes", False):  # a structural strategy that chooses by what the movers do
            self.env_values = strategy.env.decode(np.array([abstract_state(model, strategy.env, state)]))[0]

    def plan(self, grid: Grid, blocked: np.ndarray, start: int, goal: int) -> np.ndarray | None:
        """The strategy's moves until the environment's next turn (the fallback's path outside the region).

        Parameters
        ----------
        grid, blocked, start, goal : as for :meth:`Planner.plan`

        Returns
        -------
        int64[k] or None

        Raises
        ------
        InputError
            When called before :meth:`observe`.
        """
        product = self.verdict.product
        if product.moves is None:
            if not self.verdict.winnable:
                path = None
            elif getattr(product.strategy, "observes", False):
                path = product.strategy.plan(grid, blocked, start, goal, self.changes, values=self.env_values,
                                             memory=self.memory)
            else:
                path = product.strategy.plan(grid, blocked, start, goal, self.changes)
            if path is None:
                self.counts.fallbacks += 1
                return self.fallback.plan(grid, blocked, start, goal)
            self.counts.strategy_periods += 1
            return path
        enc = self.verdict.encoding
        moves = product.moves
        if self.env_state is None:
            raise InputError("the game planner must observe the environment before planning")
        v = int(enc.planner_vertex(start, self.env_state, 0))
        if moves.value[v] < 0:
            self.counts.fallbacks += 1
            return self.fallback.plan(grid, blocked, start, goal)
        self.counts.strategy_periods += 1
        path = [int(start)]
        strategy = moves.strategy  # value-decreasing: the minimax number of moves is kept
        while v < enc.n_planner and not enc.target[v]:
            v = int(strategy[v])
            cell = int(enc.decode([v])["cell"][0])
            path.append(cell)
        return np.asarray(path, dtype=np.int64)

    def stats(self) -> PlannerStats:
        # A copy of the strategy / fallback counts, for the trace.
        return PlannerStats(self.counts.strategy_periods, self.counts.fallbacks)

"""Planner "game": the on-the-go loop plays the strategy of the method that proved the case winnable.

Every solving method that proves a win hands over a strategy of one
protocol (:class:`abstraction.strategy.Strategy`) and, when the strategy
reads the simulator's state, an ``observe`` hook
(:attr:`cases.methods.MethodResult.observe`): the face state of a product
game, the movers' values on a face, the exact words and covered path of
an explored game.  The planner starts one run of the strategy per
simulation (:meth:`GamePlanner.start`), tells it what the hook reads
before every plan, and follows its moves for one period: the moves until
the environment's next turn (waiting in place when that is what wins).
From a winnable start it reaches the goal within the verdict's
``worst_case_steps`` moves whatever the environment does, never
colliding.

Outside the winning region there is no winning strategy; the planner then
falls back to the wavefront on the real occupancy (best effort) and says
so in ``fallbacks``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from abstraction import GameTooLargeError, Grid, InputError
from abstraction.strategy import Strategy, StrategyRun, StrategyView
from cases import CaseModel, CaseSpec, EnvState, World
from cases.methods import MemoryRefused
from otg_games.planners import Planner, WavefrontPlanner
from otg_games.trace import PlannerStats
from otg_games.verdicts.verdict import Verdict, solve_case

__all__ = ["GamePlanner"]


@dataclass
class GamePlanner(Planner):
    """Follows the winning strategy of a solved case (see the module docs).

    Attributes
    ----------
    verdict : Verdict
        The solved case whose strategy is played.
    name : str
        The planner's name in traces.
    fallback : WavefrontPlanner
        Plans outside the winning region.
    counts : PlannerStats
        Periods planned by the strategy and by the fallback.
    run : StrategyRun or None
        This simulation's run of the strategy (:meth:`start` makes a fresh one).
    observation : object
        What the strategy's hook read off the simulator before this plan.
    changes : int
        Environment changes so far.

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
    counts: PlannerStats = field(default_factory=PlannerStats)
    run: StrategyRun | None = None
    observation: Any = None
    changes: int = 0

    @property
    def strategy_periods(self) -> int:
        """Periods planned by the winning strategy."""
        return self.counts.strategy_periods

    @property
    def fallbacks(self) -> int:
        """Periods planned by the wavefront fallback."""
        return self.counts.fallbacks

    @property
    def strategy(self) -> Strategy | None:
        """The winning strategy (None when the case is not winnable)."""
        result = self.verdict.result
        return None if result is None or not self.verdict.winnable else result.strategy

    @classmethod
    def for_case(cls, world: World, case: CaseSpec, *, max_gib: float | None = None) -> "GamePlanner":
        """Solve ``case``; the planner plays the winning strategy of the method that decided it.

        Parameters
        ----------
        world : World
            The static world.
        case : CaseSpec
            The case.
        max_gib : float, optional
            Memory ceiling for the game.

        Returns
        -------
        GamePlanner
            When the case is not winnable, the planner is the wavefront
            fallback throughout (its fallback count says so).

        Raises
        ------
        GameTooLargeError
            When the verdict is unknown because a method's game would not fit.
        InputError
            When the verdict is unknown otherwise (no strategy to play).
        """
        verdict = solve_case(world, case, max_gib=max_gib)
        if verdict.winnable is None:
            memory = any(isinstance(n, MemoryRefused) for n in verdict.result.notes)
            error = GameTooLargeError if memory else InputError
            raise error(f"the game planner has no strategy to play: {verdict.reason}")
        if verdict.winnable and verdict.result.strategy is None:
            # a method that proves the win without a playable strategy (the bitset ranks): the face's product plays
            verdict = solve_case(world, case, method="face-product", max_gib=max_gib)
        return cls(verdict=verdict)

    def start(self) -> None:
        # A new simulation: a fresh run of the strategy (its own memory), counters kept.
        strategy = self.strategy
        self.run = None if strategy is None else strategy.new_run()
        self.observation, self.changes = None, 0

    def observe(self, model: CaseModel, state: EnvState, history: Sequence[int]) -> None:
        # What the strategy's hook reads off the simulator's state, and the changes so far.
        self.changes = int(state.changes)
        hook = None if self.verdict.result is None else self.verdict.result.observe
        self.observation = None if hook is None or self.strategy is None else hook(model, state, history)

    def plan(self, grid: Grid, blocked: np.ndarray, start: int, goal: int) -> np.ndarray | None:
        """The strategy's moves until the environment's next turn (the fallback's path outside the region).

        Parameters
        ----------
        grid : Grid
            The grid.
        blocked : bool[n_cells]
            Static and real obstacles now.
        start, goal : int
            The robot's cell and the goal.

        Returns
        -------
        int64[k] or None
        """
        if self.strategy is not None and self.run is None:
            self.start()
        path = None
        if self.run is not None:
            path = self.run.plan(StrategyView(grid, blocked, int(start), int(goal), self.changes, self.observation))
        if path is None:
            self.counts.fallbacks += 1
            return self.fallback.plan(grid, blocked, start, goal)
        self.counts.strategy_periods += 1
        return np.asarray(path, dtype=np.int64)

    def stats(self) -> PlannerStats:
        # A copy of the strategy / fallback counts, for the trace.
        return PlannerStats(self.counts.strategy_periods, self.counts.fallbacks)

"""The one protocol of every planner strategy a solving method proves: one view in, its own per-run state.

A strategy is what a method hands the on-the-go loop when it proves a case
winnable.  The loop (through :class:`otg_games.GamePlanner`) starts one
*run* per simulation (:meth:`Strategy.new_run`) and at the start of every
period asks it for the moves until the environment's next turn
(:meth:`StrategyRun.plan`), giving it a :class:`StrategyView`:

* the grid, the occupancy now (static and real obstacles), the robot's
  cell, the goal and the number of changes so far;
* ``observation``: what the method itself reads off the simulator's state
  (the game state of a product game, the movers' values on a face, the
  exact words and covered path of an explored game), computed by the
  method's own ``observe`` hook (:attr:`cases.methods.MethodResult.observe`);
  None for strategies that read only the occupancy.

A plan is an int64 array of cells from the robot's cell (a plan shorter
than the period means "then wait in place"), or None when the strategy has
no move from here (the robot left its winning region: the planner then
falls back to the wavefront and says so).

>>> import numpy as np
>>> from abstraction import Grid
>>> class Stay(StatelessStrategy):
...     def plan(self, view):
...         return np.array([view.cell])
>>> view = StrategyView(Grid([[0, 0.4], [0, 0.4]], 0.2), np.zeros(1, bool), 0, 0, 0)
>>> Stay().new_run().plan(view).tolist()
[0]
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np

from abstraction.grid import Grid

__all__ = ["StrategyView", "Strategy", "StrategyRun", "StatelessStrategy"]


@dataclass(frozen=True, eq=False)
class StrategyView:
    """What a strategy sees at the start of a period.

    Attributes
    ----------
    grid : Grid
        The grid.
    blocked : bool[n_cells]
        Static and real obstacles now.
    cell : int
        The robot's cell.
    goal : int
        The goal cell.
    changes : int
        Environment changes so far.
    observation : object
        The method's own reading of the simulator's state (None when it reads none).
    """

    grid: Grid
    blocked: np.ndarray = field(repr=False)
    cell: int
    goal: int
    changes: int
    observation: Any = field(default=None, repr=False)


@runtime_checkable
class StrategyRun(Protocol):
    """One run of a strategy: plans period by period, keeping whatever it must remember."""

    def plan(self, view: StrategyView) -> np.ndarray | None:
        """The moves until the environment's next turn, or None when there is none from here.

        Parameters
        ----------
        view : StrategyView
            The state at the period's start.

        Returns
        -------
        int64[k] or None
        """
        ...


@runtime_checkable
class Strategy(Protocol):
    """A planner strategy proved by a solving method."""

    def new_run(self) -> StrategyRun:
        """A fresh run (its own memory) for one simulation.

        Returns
        -------
        StrategyRun
        """
        ...


class StatelessStrategy:
    """Base of strategies with no memory: a run is the strategy itself."""

    def new_run(self) -> "StatelessStrategy":
        """This strategy (it keeps nothing between periods).

        Returns
        -------
        StatelessStrategy
        """
        return self

    def plan(self, view: StrategyView) -> np.ndarray | None:
        """The moves until the environment's next turn.

        Parameters
        ----------
        view : StrategyView
            The state at the period's start.

        Returns
        -------
        int64[k] or None

        Raises
        ------
        NotImplementedError
            In the base class.
        """
        raise NotImplementedError

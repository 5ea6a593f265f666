"""The agents the on-the-go loop drives: one small protocol and the grid agent (the drone: :mod:`otg_games.drone.agent`).

The loop (:func:`otg_games.run_on_the_go`) owns the schedule, the waits,
the outcomes, the step budget and the trace; an agent owns how it moves:

* ``start(world, model) -> AgentStep`` — reset; the initial pose;
* ``plan(view) -> PlanResult`` — plan from where it stands on the current
  environment (the loop records fresh plans);
* ``advance(view) -> AgentStep | Stop`` — one step along the plan (a grid
  move, or one control interval of the drone);
* ``wait(view) -> AgentStep | Stop`` — one step in place (cases 1-2 wait
  when no plan exists);
* ``cell`` — the flat cell it stands in now.

:class:`GridAgent` moves cell to cell along any :class:`Planner`'s path.
The drone (:class:`otg_games.drone.agent.DroneAgent`) flies the paper's drone.  It plans the fastest route
over the drone-feasible moves (:func:`abstraction.drone_legal_moves`),
pricing reversals of its direction of flight
(:func:`otg_games.drone.route.fastest_route`), and flies the route's
centreline with :func:`otg_games.drone.controller.track_path`: every control
interval, the admissible input whose integrated trajectory (two intervals
ahead, every sampled point in a free cell) makes the most progress along
the planned cells.  It keeps its plan while it flies near it and every cell
ahead stays free; it plans anew from its actual state when it strays or
the environment takes a planned cell, and repairs a move it cannot make
(no progress for :data:`~otg_games.drone.controller.MAX_INTERVALS_PER_WAYPOINT`
intervals, or no safe input toward it) by excluding that move.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np

from abstraction import Grid, InputError
from otg_games.planners import Planner
from otg_games.trace import FlightRecord, Outcome, PlanRecord, PlannerStats

__all__ = ["Agent", "AgentView", "AgentStep", "PlanResult", "Stop", "GridAgent"]



@dataclass(frozen=True)
class AgentView:
    """What an agent sees when it decides.

    Attributes
    ----------
    grid : Grid
    goal : int
        The goal cell.
    blocked : bool[n_cells]
        Static and dynamic obstacles now.
    model : CaseModel
    env_state : EnvState
    covered : list of int
        Cells covered so far (the loop's history), the start first.
    steps : int
        Steps taken so far.
    """

    grid: Grid
    goal: int
    blocked: np.ndarray
    model: Any
    env_state: Any
    covered: list[int]
    steps: int


@dataclass
class AgentStep:
    """One step of an agent: where it is after it, and what it swept.

    Attributes
    ----------
    cell : int
    position : list of float
        Cell centre (grid) or the drone's true position.
    covered : list of int
        Cells the step swept (for the cases' "off the covered path" rules).
    plans : list of PlanRecord
        Replans made during the step (the drone's repairs and waypoints).
    """

    cell: int
    position: list[float]
    covered: list[int]
    plans: list[PlanRecord] = field(default_factory=list)


@dataclass(frozen=True)
class PlanResult:
    """The answer of :meth:`Agent.plan`.

    Attributes
    ----------
    path : int64[k] or None
        None: no plan on the current environment.
    fresh : bool
        A new plan (the loop records it); False when the old one stands.
    seconds : float
    reason : str
        Why there is no plan.
    """

    path: np.ndarray | None
    fresh: bool = True
    seconds: float = 0.0
    reason: str = "road blocked completely"


@dataclass(frozen=True)
class Stop:
    """An agent cannot go on: the run ends with ``outcome`` and ``message``."""

    outcome: Outcome
    message: str
    plans: tuple[PlanRecord, ...] = ()


@runtime_checkable
class Agent(Protocol):
    """Every method the on-the-go loop calls on an agent (see the module docs)."""

    name: str

    @property
    def cell(self) -> int:
        """The flat cell the agent stands in."""
        ...

    def start(self, world: Any, model: Any) -> AgentStep:
        """Reset for a run; the initial pose.

        Parameters
        ----------
        world : World
            The world (grid, static obstacles, start, goal).
        model : CaseModel
            The world and case.

        Returns
        -------
        AgentStep
        """
        ...

    def plan(self, view: AgentView) -> PlanResult:
        """Plan from the agent's place on the current environment.

        Parameters
        ----------
        view : AgentView
            What the robot sees now (grid, obstacles, goal, its history).

        Returns
        -------
        PlanResult
        """
        ...

    def advance(self, view: AgentView) -> AgentStep | Stop:
        """One step along the current plan.

        Parameters
        ----------
        view : AgentView
            What the robot sees now (grid, obstacles, goal, its history).

        Returns
        -------
        AgentStep or Stop
        """
        ...

    def wait(self, view: AgentView) -> AgentStep | Stop:
        """One step in place.

        Parameters
        ----------
        view : AgentView
            What the robot sees now (grid, obstacles, goal, its history).

        Returns
        -------
        AgentStep or Stop
        """
        ...

    def stats(self) -> tuple[FlightRecord | None, PlannerStats | None]:
        """What the agent adds to the trace at the end of a run.

        Returns
        -------
        flight : FlightRecord or None
        planner_stats : PlannerStats or None
        """
        ...


class GridAgent(Agent):
    """An agent that moves cell to cell along a planner's path.

    Parameters
    ----------
    planner : Planner
        Asked once a period; a path shorter than the period means "then
        wait in place".

    Examples
    --------
    >>> from otg_games.planners import WavefrontPlanner
    >>> GridAgent(WavefrontPlanner()).name
    'wavefront'
    """

    def __init__(self, planner: Planner) -> None:
        if not isinstance(planner, Planner):
            raise InputError(f"a planner needs name, start(), observe(), plan() and stats(); got {type(planner).__name__}")
        self.planner = planner
        self.name = planner.name
        self._cell = -1
        self._path: np.ndarray | None = None
        self._next = 1

    @property
    def cell(self) -> int:
        # The flat cell the agent stands in.
        return self._cell

    def _at(self, grid: Grid, cell: int) -> AgentStep:
        self._cell = int(cell)
        return AgentStep(self._cell, grid.flat_centre(self._cell).round(9).tolist(), [self._cell])

    def start(self, world, model) -> AgentStep:
        # At the start cell; the planner starts a new run.
        self._path, self._next = None, 1
        self.planner.start()
        return self._at(world.grid, world.start_cell)

    def plan(self, view: AgentView) -> PlanResult:
        # The planner's path from the agent's cell on the current occupancy.
        self.planner.observe(view.model, view.env_state, view.covered)
        t0 = time.perf_counter()
        path = self.planner.plan(view.grid, view.blocked, self._cell, view.goal)
        self._path = None if path is None else np.asarray(path, dtype=np.int64)
        self._next = 1
        return PlanResult(self._path, True, time.perf_counter() - t0)

    def advance(self, view: AgentView) -> AgentStep:
        # The plan's next cell (in place once the plan is used up).
        if self._path is None or self._next >= self._path.shape[0]:
            return self._at(view.grid, self._cell)
        cell = int(self._path[self._next])
        self._next += 1
        return self._at(view.grid, cell)

    def wait(self, view: AgentView) -> AgentStep:
        # Stay in the cell.
        return self._at(view.grid, self._cell)

    def stats(self) -> tuple[FlightRecord | None, PlannerStats | None]:
        # The game planner's strategy periods and fallbacks (None for other planners).
        return None, self.planner.stats()

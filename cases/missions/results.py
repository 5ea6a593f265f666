"""What a solved mission is: the verdict, the robot's strategy with memory, the environment's play.

:class:`MissionResult` (the answer of :func:`cases.missions.solve.solve_mission`),
:class:`MissionStrategy` (played by :func:`otg_games.missions.run_mission`) and
:class:`MissionCounterexample` (the lasso an unrealizable mission shows).

>>> MissionResult(None, "not solved").summary()["realizable"] is None
True
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from cases.missions.compile import CompiledMission
from cases.missions.product import MissionProduct
from solvers import GR1Solution, NO_MOVE

__all__ = ["MissionResult", "MissionStrategy", "MissionCounterexample"]


@dataclass(frozen=True, eq=False)
class MissionCounterexample:
    """An environment counter-strategy's play: a lasso of readings that violates the mission.

    Attributes
    ----------
    cells : list of int
        The robot's cell at each step of the prefix and then the cycle.
    obstacles : list of list of int
        The obstacle cells at each step.
    inputs : list of int
        The inputs' valuation at each step (bit k: input k).
    cycle_start : int
        The step where the cycle begins (the rest repeats forever); -1 when
        the play ends at a guarantee's failure.
    why : str
        What the play violates.
    real : bool
        Every environment change of it passes the kind's own rule.
    words : list of uint64[n_words]
        The environment's words at each step (what the simulator state is made from).
    shortened : bool
        The play's long periods are shorter than the schedule's: it is a play
        of the game where the robot ends every long period when it chooses
        (the environment's win there is a win against every length; see
        :func:`solve_mission`), each period's walk one the robot may make.
    """

    cells: list[int]
    obstacles: list[list[int]]
    inputs: list[int]
    cycle_start: int
    why: str
    real: bool
    words: list = field(default_factory=list, repr=False)
    shortened: bool = False


@dataclass(eq=False)
class MissionStrategy:
    """The robot's winning strategy with memory, on the product (played by :func:`otg_games.missions.run_mission`).

    Attributes
    ----------
    product : MissionProduct
    route : {"gr1", "cobuchi", "parity"}
        The solver that produced it.
    gr1 : GR1Solution or None
        The GR(1) solution (counter: the guarantee being pursued).
    positional : int32[N] or None
        The co-Büchi strategy (no memory).
    parity : object or None
        ``(counter product, strategy)`` for the parity route: a
        :class:`solvers.GR1ParityGame` or :class:`solvers.PersistenceParityGame`
        (``start_memory``, ``locate``, ``read_memory``, ``vertex_of``), the
        memory its counters.
    waits : bool
        The paper's schedule on :func:`abstraction.phases.waiting_long_periods`:
        in a waiting phase the robot stands still and the schedule (not the
        strategy) says when the period ends.
    """

    product: MissionProduct
    route: str
    gr1: GR1Solution | None = None
    waits: bool = False
    positional: np.ndarray | None = field(default=None, repr=False)
    parity: Any = None

    def initial_memory(self, vertex: int) -> Any:
        """The memory on first reaching product vertex ``vertex``.

        Parameters
        ----------
        vertex : int
            The first reading.

        Returns
        -------
        object
        """
        if self.route == "parity":
            pg, _ = self.parity
            return pg.start_memory(vertex)
        return 0

    def choose(self, vertex: int, memory: Any) -> int:
        """The robot's move at reading ``vertex``: the next product vertex (-1 when none is owed).

        Parameters
        ----------
        vertex : int
            A product vertex of the robot's.
        memory : object
            The strategy's memory on arriving there.

        Returns
        -------
        int
        """
        if self.route == "gr1":
            return int(self.gr1.move[memory, vertex])
        if self.route == "cobuchi":
            return int(self.positional[vertex])
        pg, strategy = self.parity
        nxt = int(strategy[int(pg.locate(vertex, memory))])
        return -1 if nxt == NO_MOVE else int(pg.vertex_of[nxt])

    def update(self, vertex: int, memory: Any) -> Any:
        """The memory after visiting ``vertex`` (the next vertex's memory on arrival: call on each reading).

        Parameters
        ----------
        vertex : int
            The product vertex left.
        memory : object
            Its memory.

        Returns
        -------
        object
        """
        if self.route == "gr1":
            return self.gr1.next_counter(vertex, memory)
        return memory

    def arrive(self, vertex: int, memory: Any) -> Any:
        """The memory on arriving at a new reading ``vertex`` (the parity route reads it into its counter).

        Parameters
        ----------
        vertex : int
            The new reading.
        memory : object
            The memory before.

        Returns
        -------
        object
        """
        if self.route == "parity":
            pg, _ = self.parity
            return pg.read_memory(vertex, memory)
        return memory


@dataclass(eq=False)
class MissionResult:
    """A mission's verdict on a scenario.

    Attributes
    ----------
    realizable : bool or None
        None: unknown (``reason`` says why).
    reason : str
    route : str
        ``"gr1"``, ``"cobuchi"``, ``"parity"`` (or ``""`` when not solved).
    compiled : CompiledMission or None
    product : MissionProduct or None
    strategy : MissionStrategy or None
        Realizable: the robot's strategy.
    counterexample : MissionCounterexample or None
        Unrealizable: the environment's play.
    explored_vertices, product_vertices, product_edges, monitor_states : int
    seconds : float
    """

    realizable: bool | None
    reason: str
    route: str = ""
    compiled: CompiledMission | None = None
    product: MissionProduct | None = None
    strategy: MissionStrategy | None = None
    counterexample: MissionCounterexample | None = None
    explored_vertices: int = 0
    product_vertices: int = 0
    product_edges: int = 0
    monitor_states: int = 0
    seconds: float = 0.0

    def summary(self) -> dict[str, Any]:
        """The verdict as JSON-ready data.

        Returns
        -------
        dict
        """
        out = {"realizable": self.realizable, "reason": self.reason, "route": self.route,
               "explored_vertices": self.explored_vertices, "product_vertices": self.product_vertices,
               "product_edges": self.product_edges, "monitor_states": self.monitor_states,
               "seconds": round(self.seconds, 6)}
        if self.compiled is not None:
            out["mission"] = self.compiled.mission.text
        if self.counterexample is not None:
            ce = self.counterexample
            out["counterexample"] = {"cells": ce.cells, "inputs": ce.inputs, "cycle_start": ce.cycle_start,
                                     "why": ce.why, "real": ce.real}
        return out

"""The drone flown by a synthesized controller, on the go: a guarantee where the abstraction gives one.

:class:`SynthesizedDroneAgent` is the loop's drone agent
(:class:`~otg_games.drone.agent.DroneAgent`) with a controller synthesized on the
drone's manoeuvre abstraction (:mod:`otg_games.drone.lattice`) in front of
its tracker:

* At the first plan it synthesizes a reach controller into the goal region
  (the free cells within ``radius`` cells of the goal) for the occupancy it
  sees.  While the drone's (cell, mode) is in the winning domain, every
  manoeuvre is the controller's: one input held for ``lattice.intervals``
  control intervals.
* When the environment changes, the controller is kept if no new obstacle
  lies on a cell that the closed loop may still sweep from here
  (:meth:`~abstraction.ManoeuvreAbstraction.closed_loop_pairs`): its
  guarantee is untouched.  Otherwise it is synthesized anew at the next
  manoeuvre boundary, and the manoeuvre under way goes on if its own sweep
  is still free.
* The guarantee is *lost* when the manoeuvre under way meets a new
  obstacle, when the drone's state is outside the new winning domain, or
  when the runtime monitor sees the drone where the abstraction did not
  predict it.  From then on the tracker flies (the run goes on, the loss
  and its reason are in ``trace.flight.guarantee``).
* Once the drone is in the goal region the guarantee is *held*; the
  tracker flies the last cells into the goal cell (a body known only to
  its cell cannot be forced into one given cell).

What a run with ``guarantee`` "held" proves: every interval before the goal
region was flown by the controller inside its winning domain, so no point
of the flight, sampled or not, was in a blocked cell of the occupancy in
force, and the region was reached within the bound of the last synthesis
(``guarantee_bound`` is the first one's, in intervals).
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from abstraction import InputError, check_whole_number
from otg_games.agents import AgentStep, AgentView, PlanResult, Stop
from otg_games.drone.agent import DroneAgent
from otg_games.drone.model import DroneParams, integrate_rk4
from otg_games.drone.controller import cells_of
from otg_games.drone.lattice import GUARANTEED_LATTICE, DroneLattice, flight_abstraction, fly_lattice_controller
from otg_games.trace import FlightRecord, PlannerStats

__all__ = ["SynthesizedDroneAgent"]


class SynthesizedDroneAgent(DroneAgent):
    """The paper's drone with a synthesized controller in front of the tracker (see the module docstring).

    Parameters
    ----------
    params : DroneParams
    lattice : DroneLattice, optional
        Its parameters must be ``params`` (default: :data:`GUARANTEED_LATTICE` with ``params``).
    radius : int
        The goal region: free cells within this many cells of the goal.
    max_gib : float or None
        Memory ceiling of the abstraction, checked before it is built.

    Raises
    ------
    InputError
        For a lattice built for other drone parameters, or a radius that is not a whole number of at least 1.

    Examples
    --------
    >>> SynthesizedDroneAgent().name
    'synthesis+drone'
    """

    name = "synthesis+drone"

    def __init__(self, params: DroneParams = DroneParams(), lattice: DroneLattice | None = None, radius: int = 1,
                 max_gib: float | None = 4.0) -> None:
        super().__init__(params)
        lattice = replace(GUARANTEED_LATTICE, params=params) if lattice is None else lattice
        if lattice.params != params:
            raise InputError("the lattice was built for other drone parameters than the agent flies with")
        self.lattice, self.radius, self.max_gib = lattice, check_whole_number(radius, "radius"), max_gib

    def start(self, world, model) -> AgentStep:
        """At the start point, level and at rest, with the abstraction of the world's grid built (or cached).

        Parameters
        ----------
        world : World
            3D.
        model : CaseModel
            The world and case.

        Returns
        -------
        AgentStep
        """
        step = super().start(world, model)
        self.flight.controller = "synthesized"
        self.flight_abstraction = flight_abstraction(world, self.lattice, self.radius, max_gib=self.max_gib)
        self.abstraction = self.flight_abstraction.abstraction
        self.region = self.flight_abstraction.region
        self.controller = None
        self.guaranteed = True
        self.pending = False      # the occupancy changed under the controller: synthesize at the next boundary
        self.held = None          # (input, pair, intervals left) of the manoeuvre under way
        self.last_pair = None     # the pair of the manoeuvre just finished (the monitor checks where it ended)
        self.predicted: list[int] = []  # the cells after each interval, from the last synthesis on
        self.predicted_at = 0           # guaranteed intervals flown at the last synthesis
        return step

    # --- the guarantee's bookkeeping -------------------------------------------------------------------------

    def _state(self) -> int:
        return self.flight_abstraction.state_of(self.x)

    def _end(self, how: str) -> None:
        """The controller stops flying: the guarantee held (goal region) or was lost; the tracker takes over."""
        self.guaranteed = False
        self.held = None
        self.path = None
        self.flight.guarantee = f"{how} after {self.flight.guaranteed_intervals} intervals"

    def _synthesize(self, blocked: np.ndarray) -> None:
        """A controller for the occupancy in force, from a manoeuvre boundary; its predicted flight."""
        first = self.controller is None
        self.controller = self.flight_abstraction.synthesize(blocked)
        self.pending = False
        self.predicted, self.predicted_at = self._predict(), self.flight.guaranteed_intervals
        state = self._state()
        if first and state >= 0 and self.controller.value[state] >= 0:
            self.flight.guarantee_bound = int(self.controller.value[state]) * self.lattice.intervals

    def _still_valid(self, blocked: np.ndarray) -> bool:
        """No new obstacle lies on a cell the closed loop may sweep from here on."""
        new = self.flight_abstraction.occupancy(blocked) & ~self.controller.blocked
        if not new.any():
            return True
        a = self.abstraction
        if self.held is not None:
            pair = self.held[1]
            pairs = np.concatenate([[pair], a.closed_loop_pairs(self.controller, a.successors(pair))])
        else:
            pairs = a.closed_loop_pairs(self.controller, self._state())
        return not new[a.swept_cells(pairs)].any()

    def _predict(self) -> list[int]:
        """The world cells after each interval if nothing changes (the dynamics are deterministic)."""
        world_grid = self.flight_abstraction.world_grid
        x, cells = self.x.copy(), [self._cell]
        if self.held is not None:  # the rest of the manoeuvre under way, then the controller from its end
            u, _, left = self.held
            for _ in range(left):
                x = integrate_rk4(x, u, self.params)[-1]
                cells.append(int(cells_of(world_grid, x[None, :3])[0][0]))
        if self.lattice.mode_of(x) < 0:
            return cells
        flight = fly_lattice_controller(self.abstraction, self.controller, self.lattice, x, fine=0)
        return cells + cells_of(world_grid, flight.states[1:, :3])[0].tolist()

    # --- the agent protocol ----------------------------------------------------------------------------------

    def plan(self, view: AgentView) -> PlanResult:
        # The controller's predicted flight while the guarantee stands; the tracker's plan after it.
        if not self.guaranteed:
            return super().plan(view)
        t0 = time.perf_counter()
        fresh = False
        if self.controller is None:
            self._synthesize(view.blocked)
            fresh = True
        elif not self._still_valid(view.blocked):
            occupancy = self.flight_abstraction.occupancy(view.blocked)
            if self.held is not None and occupancy[self.abstraction.swept_cells(np.array([self.held[1]]))].any():
                self._end("lost (a change took a cell of the manoeuvre under way)")
                return super().plan(view)
            if self.held is not None:
                self.pending = True
            else:
                self._synthesize(view.blocked)
                fresh = True
        if self.held is None and not self.pending:
            state = self._state()
            if state < 0 or self.controller.value[state] < 0:
                self._end("lost (the drone is outside the winning domain of the occupancy in force)")
                return super().plan(view)
        if self.region[self._cell] and self.held is None:
            self._end("held: the goal region reached")
            return super().plan(view)
        ahead = self.predicted[self.flight.guaranteed_intervals - self.predicted_at:] or [self._cell]
        return PlanResult(np.asarray(ahead, dtype=np.int64), fresh, time.perf_counter() - t0)

    def advance(self, view: AgentView) -> AgentStep | Stop:
        # One interval of the controller's manoeuvre; a new manoeuvre at a boundary; the tracker after the guarantee.
        if self.guaranteed and self.held is None:
            self._begin_manoeuvre(view)
        if not self.guaranteed:
            return super().advance(view)
        u, pair, left = self.held
        samples = integrate_rk4(self.x, u, self.params)
        sampled, inside = cells_of(view.grid, samples[:, :3])
        if not inside.all() or view.blocked[sampled].any():  # cannot happen while the guarantee stands
            self._end("lost (the monitor saw the manoeuvre meet an obstacle)")
            return super().advance(view)
        step = self._fly(view, u, samples, [])
        self.flight.guaranteed_intervals += 1
        self.held = (u, pair, left - 1) if left > 1 else None
        if self.held is None:
            self.last_pair = pair
        return step

    def _begin_manoeuvre(self, view: AgentView) -> None:
        """At a boundary: check where the last manoeuvre ended, synthesize if pending, and pick the next pair."""
        a = self.abstraction
        state = self._state()
        if state < 0:
            self._end("lost (the drone left the lattice)")
            return
        if self.last_pair is not None and state not in set(a.successors(self.last_pair).tolist()):
            self._end("lost (the monitor saw the drone where the abstraction did not predict it)")
            return
        if self.region[self._cell]:
            self._end("held: the goal region reached")
            return
        if self.pending:
            self._synthesize(view.blocked)
        pair = int(self.controller.choice[state])
        if pair < 0:
            self._end("lost (the drone is outside the winning domain of the occupancy in force)")
            return
        self.held = (self.lattice.input_towards(self.x, a.mode_after(pair)), pair, self.lattice.intervals)

    def wait(self, view: AgentView) -> AgentStep | Stop:
        # The controller never waits (it has a manoeuvre wherever it wins); a wait is the tracker's braking.
        if self.guaranteed:
            self._end("lost (the loop waited)")
        return super().wait(view)

    def stats(self) -> tuple[FlightRecord | None, PlannerStats | None]:
        # The flight record, saying so when the run ended while the guarantee was still in force.
        if self.guaranteed and not self.flight.guarantee:
            self.flight.guarantee = f"in force when the run ended, after {self.flight.guaranteed_intervals} intervals"
        return super().stats()

"""The drone as an agent of the on-the-go loop (:class:`DroneAgent`), flying the paper's drone model.

It plans the fastest route over the drone-feasible moves
(:func:`abstraction.drone_legal_moves`), pricing reversals of its direction
of flight (:func:`otg_games.drone.route.fastest_route`), and flies the
route's centreline with :func:`otg_games.drone.controller.track_path`; see
:mod:`otg_games.agents` for the protocol every agent follows.
"""

from __future__ import annotations

import time

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import shortest_path

from abstraction import Grid, InputError, drone_legal_moves
from otg_games.drone.model import DroneParams, admissible, input_grid, integrate_rk4
from otg_games.drone.controller import (
    MAX_INTERVALS_PER_WAYPOINT, TRACK_WINDOW, any_safe_input, cells_of, path_progress, track_path,
)
from otg_games.drone.route import fastest_route
from otg_games.agents import Agent, AgentStep, AgentView, PlanResult, Stop
from otg_games.trace import FlightRecord, Outcome, PlanRecord, PlannerStats

__all__ = ["DroneAgent", "DRONE_MODES", "MAX_REPAIRS", "wavefront_descent"]


def wavefront_descent(grid: Grid, legal: np.ndarray, offsets: np.ndarray, start: int, goal: int) -> list[int] | None:
    """The paper's wavefront over the drone's moves: label every cell by moves to the goal, then descend.

    Parameters
    ----------
    grid : Grid
        3D.
    legal : bool[n_cells, n_moves]
        Which drone move is legal from which cell (:func:`abstraction.drone_legal_moves`).
    offsets : int64[n_moves]
        The flat offset of each move.
    start, goal : int
        The drone's cell and the goal's (flat indices).

    Returns
    -------
    list of int or None
        The cells from ``start`` to ``goal``, each a move with a label one lower (the first such move in
        move order); None when the goal's wavefront does not reach ``start``.

    Examples
    --------
    >>> from abstraction import Grid, drone_legal_moves
    >>> g = Grid([[0, 3.2], [0, 0.8], [0, 0.8]], 0.2)
    >>> legal, offsets = drone_legal_moves(g, np.zeros(g.n_cells, bool))
    >>> len(wavefront_descent(g, legal, offsets, 0, int(g.strides[0]) * 7))  # 7 cells along x: two-cell hops
    5
    """
    n = grid.n_cells
    cells, moves = np.nonzero(legal[:, 1:])
    moves += 1
    # labels: breadth-first from the goal over the moves reversed (an edge dest -> source)
    reverse = sp.csr_matrix((np.ones(cells.shape[0]), (cells + offsets[moves], cells)), shape=(n, n))
    label = shortest_path(reverse, unweighted=True, indices=goal)
    if not np.isfinite(label[start]):
        return None
    path = [int(start)]
    while path[-1] != goal:
        cell = path[-1]
        nxt = cell + offsets
        down = legal[cell] & (label[np.clip(nxt, 0, n - 1)] == label[cell] - 1)
        down[0] = False
        path.append(int(nxt[np.flatnonzero(down)[0]]))
    return path

#: Waypoints a drone run may give up before it stops as blocked.
MAX_REPAIRS = 200
#: Farther than this from its plan's centreline, the drone plans anew from where it is.
OFF_PLAN_METRES = 0.6
#: Within this of a reversal point (or the plan's end), the drone has arrived there.
ARRIVAL_METRES = 0.15
#: Progress along the plan below this, interval after interval, is a stall.
MIN_PROGRESS_METRES = 0.02


#: How the drone plans: ``fast`` (a fastest route, kept while it holds) or ``paper`` (Algorithm 1 as printed).
DRONE_MODES = ("fast", "paper")


class DroneAgent(Agent):
    """The paper's drone (see the module docstring).

    Two ways of planning, one tracker:

    * ``mode="fast"`` (default): the fastest route over the drone's moves,
      reversals priced (:func:`otg_games.drone.route.fastest_route`), kept
      while the drone flies near it and every cell ahead stays free;
    * ``mode="paper"``: the paper's Algorithm 1 as printed: at every period
      the wavefront is run anew over the drone-feasible moves (a breadth-first
      labelling from the goal in which a move counts only where its every
      swept cell is free and it satisfies the dynamic constraint, yaw and
      pitch within the bounds: :func:`abstraction.drone_legal_moves`), and
      the drone descends the labels.  Recorded as ``flight.mode``.

    Parameters
    ----------
    params : DroneParams
        Bounds and timing (the paper's by default).
    mode : {"fast", "paper"}
        How it plans (above).

    Raises
    ------
    InputError
        For an unknown mode.

    Examples
    --------
    >>> DroneAgent().name, DroneAgent(mode="paper").name
    ('wavefront+drone', 'paper-wavefront+drone')
    """

    name = "wavefront+drone"

    def __init__(self, params: DroneParams = DroneParams(), mode: str = "fast") -> None:
        if mode not in DRONE_MODES:
            raise InputError(f"the drone plans in mode 'fast' or 'paper', got {mode!r}")
        self.mode = mode
        if mode == "paper":
            self.name = "paper-wavefront+drone"
        self.params = params
        self.x = np.zeros(6)
        self._cell = -1
        self.flight = FlightRecord(tau=params.tau, initial_state=[])
        self.excluded: set[tuple[int, int]] = set()
        self.path: np.ndarray | None = None  # the planned cells, the drone's cell at self.index
        self.index = 0
        self._along = np.zeros(1)
        self._last_progress: tuple | None = None  # ((plan, index), progress) after the last interval
        self.offsets: np.ndarray | None = None
        self.stalled = 0  # intervals since the drone last moved on along the path

    @property
    def cell(self) -> int:
        # The flat cell the drone is in.
        return self._cell

    def _locate(self, grid: Grid) -> None:
        self._cell = int(cells_of(grid, self.x[None, :3])[0][0])

    def start(self, world, model) -> AgentStep:
        """At the start point, level and at rest.

        Parameters
        ----------
        world : World
            3D.
        model : CaseModel
            The world and case.

        Returns
        -------
        AgentStep

        Raises
        ------
        InputError
            For a 2D world, or a grid with corner cutting (the drone's moves sweep their cells).
        """
        if world.ndim != 3:
            raise InputError(f"the drone model flies in 3D worlds; {world.name} is {world.ndim}D")
        if world.grid.corner_cutting:
            raise InputError("corner cutting does not apply to the drone: its moves need every cell their segment "
                             "sweeps free (drop corner_cutting / --corner-cutting)")
        self.x = np.array([*world.start, 0.0, 0.0, 0.0])
        self.flight = FlightRecord(tau=self.params.tau, initial_state=self.x.tolist(), mode=self.mode)
        self.excluded, self.path, self.index, self.stalled = set(), None, 0, 0
        self._locate(world.grid)
        return AgentStep(self._cell, self.x[:3].round(9).tolist(), [self._cell])

    def _replan(self, view: AgentView) -> PlanResult:
        t0 = time.perf_counter()
        legal, offsets = drone_legal_moves(view.grid, view.blocked)
        for c, m in self.excluded:
            legal[c, m] = False
        if self.mode == "paper":
            # from the waypoint the drone last passed (it flies on from there), unless it is taken now: the
            # labels from a cell it is only crossing mid-hop would send it back to the hop's parity
            origin = self._cell
            if self.path is not None and self.index < len(self.path) and not view.blocked[self.path[self.index]]:
                origin = int(self.path[self.index])
            path = wavefront_descent(view.grid, legal, offsets, origin, view.goal)
        else:
            path = fastest_route(view.grid, legal, offsets, self._cell, self._heading(), view.goal, self.params)
        seconds = time.perf_counter() - t0
        if path is None or len(path) < 2:
            self.path = None
            repairs = f" after {self.flight.repairs} repairs" if self.flight.repairs else ""
            return PlanResult(None, True, seconds, "no drone-feasible path to the goal (yaw and pitch within ±30° "
                                                   "allow only the drone's move set)" + repairs)
        self.path, self.index, self.offsets, self.stalled = np.asarray(path), 0, offsets, 0
        # metres along the plan to each of its cells (progress = this at the window's start + the window's)
        self._along = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(view.grid.flat_centre(self.path),
                                                                              axis=0), axis=1))])
        self._last_progress = None
        self._x_stride = int(view.grid.strides[0])
        return PlanResult(self.path, True, seconds)

    def _heading(self) -> int:
        """The drone's direction of travel in x: +1, -1, or 0 when (nearly) at rest."""
        vx = self.x[5] * np.cos(self.x[3]) * np.cos(self.x[4])
        return 0 if abs(vx) < 0.05 * self.params.v_max else int(np.sign(vx))

    def _ahead(self) -> np.ndarray:
        """The planned cells ahead, up to the next reversal in x (past it, progress would be ambiguous)."""
        ahead = self.path[self.index:self.index + TRACK_WINDOW + 1]
        if ahead.shape[0] > 2:
            step_x = np.sign(np.diff(ahead // self._x_stride))
            turns = np.flatnonzero(step_x[1:] != step_x[0])
            if turns.size:
                ahead = ahead[: turns[0] + 2]
        return ahead

    def _window(self, grid: Grid) -> np.ndarray:
        """The centreline ahead: the planned cells' centres (two points at least)."""
        ahead = self._ahead()
        if ahead.shape[0] < 2:
            ahead = np.concatenate([ahead, ahead])
        return grid.flat_centre(ahead)

    def _on_plan(self, view: AgentView) -> bool:
        """The drone flies near its plan's centreline, and the cells ahead are still free."""
        if self.path is None or view.blocked[self._ahead()].any():
            return False
        _, off = path_progress(self.x[:3], self._window(view.grid))
        return bool(off <= OFF_PLAN_METRES)

    def plan(self, view: AgentView) -> PlanResult:
        # Fast: keep the plan while the drone is on it and every cell ahead is free; paper: the wavefront anew.
        if self.mode == "fast" and self._on_plan(view) and not view.blocked[self.path[self.index:]].any():
            return PlanResult(self.path[self.index:], fresh=False)
        return self._replan(view)

    @staticmethod
    def _record(plan: PlanResult, step: int) -> PlanRecord:
        return PlanRecord(step=step, path=None if plan.path is None else plan.path.tolist(), seconds=plan.seconds)

    def _fly(self, view: AgentView, u: np.ndarray, samples: np.ndarray, plans: list[PlanRecord]) -> AgentStep:
        self.x = samples[-1].copy()
        self.flight.inputs.append(np.asarray(u).round(12).tolist())
        self.flight.states.append(self.x.round(12).tolist())
        self._locate(view.grid)
        sampled, _ = cells_of(view.grid, samples[:, :3])
        return AgentStep(self._cell, self.x[:3].round(9).tolist(), [int(c) for c in np.unique(sampled)], plans)

    def _give_up_next_move(self) -> None:
        """Repair: the move to the next planned cell is excluded, and the drone plans anew from where it is."""
        nxt = int(self.path[self.index + 1]) if self.path is not None and self.index + 1 < len(self.path) else None
        if nxt is not None and self._cell == int(self.path[self.index]):
            move = np.flatnonzero(self._cell + self.offsets == nxt)
            if move.size:
                self.excluded.add((self._cell, int(move[0])))
        self.flight.repairs += 1
        self.flight.excluded_moves = len(self.excluded)
        self.path = None

    def advance(self, view: AgentView) -> AgentStep | Stop:
        # One control interval along the plan (track_path), repairing a move it cannot make.
        plans: list[PlanRecord] = []
        while True:
            if not self._on_plan(view):
                plan = self._replan(view)
                plans.append(self._record(plan, view.steps))
                if plan.path is None:
                    return Stop(Outcome.BLOCKED, plan.reason, tuple(plans))
            polyline = self._window(view.grid)
            decision = track_path(self.x, polyline, view.goal, view.grid, view.blocked, self.params)
            if decision.feasible and self.stalled < MAX_INTERVALS_PER_WAYPOINT:
                break
            if not decision.feasible and not any_safe_input(self.x, view.grid, view.blocked, self.params):
                return Stop(Outcome.BLOCKED, decision.reason, tuple(plans))
            self._give_up_next_move()
            if self.flight.repairs > MAX_REPAIRS:
                return Stop(Outcome.BLOCKED, f"the drone could not follow any plan after {MAX_REPAIRS} repairs",
                            tuple(plans))
        key = (id(self.path), self.index)
        cached = self._last_progress
        before = cached[1] if cached is not None and cached[0] == key else self._progress(view.grid)
        step = self._fly(view, decision.inputs, decision.samples, plans)
        self._move_on(view.grid)
        after = self._progress(view.grid)
        self._last_progress = ((id(self.path), self.index), after)
        if self.path is not None and after > before + MIN_PROGRESS_METRES:
            self.stalled = 0
        else:
            self.stalled += 1
        return step

    def _progress(self, grid: Grid) -> float:
        """Metres along the whole plan to the drone's projection (to tell progress from a stall)."""
        if self.path is None:
            return -np.inf
        s, _ = path_progress(self.x[:3], self._window(grid))
        return float(self._along[self.index] + s)

    def _move_on(self, grid: Grid) -> None:
        """Advance ``index`` to the planned cell the drone has passed (the segment its projection lies on)."""
        window = self._window(grid)
        seg = np.linalg.norm(np.diff(window, axis=0), axis=1)
        s, _ = path_progress(self.x[:3], window)
        ends = np.cumsum(seg)
        passed = int(np.searchsorted(ends, s - 1e-9, side="left"))  # segments fully behind the projection
        at_turn = s >= ends[-1] - ARRIVAL_METRES and self._ahead().shape[0] >= 2
        step = passed if not at_turn else len(seg)
        self.index = min(self.index + step, len(self.path) - 1)

    def wait(self, view: AgentView) -> AgentStep | Stop:
        # One interval of braking in place: turn rates zero, speed toward zero.
        p = self.params
        brake = np.array([[0.0, 0.0, float(np.clip(-self.x[5] / p.tau, -p.a_max, p.a_max))]])
        candidates = np.concatenate([brake, input_grid(p)])
        ok = admissible(self.x, candidates, p)
        traj = integrate_rk4(self.x, candidates, p)
        cells, inside = cells_of(view.grid, traj[..., :3])
        ok &= np.all(inside & ~view.blocked[cells], axis=-1)
        if not ok.any():
            return Stop(Outcome.BLOCKED, "the drone cannot hold its place off the obstacles")
        speed_left = np.where(ok, np.abs(traj[:, -1, 5]), np.inf)
        pick = 0 if ok[0] else int(np.argmin(speed_left))
        self.path = None
        return self._fly(view, candidates[pick], traj[pick], [])

    def stats(self) -> tuple[FlightRecord | None, PlannerStats | None]:
        # The flight record (states, inputs, repairs).
        return self.flight, None

"""Traces: what a run of the on-the-go loop did, step by step, as JSON."""

from __future__ import annotations

import json
import os
from dataclasses import asdict, dataclass, field
from enum import Enum
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["Outcome", "Trace", "PlanRecord", "FlightRecord", "LassoRecord", "PlannerStats", "load_trace"]


class Outcome(str, Enum):
    """How a run ended."""

    REACHED = "reached"          # the agent stands on the goal cell
    BLOCKED = "blocked"          # "road blocked completely": no plan (after waiting, in cases 1-2)
    COLLISION = "collision"      # the agent shares a cell with an obstacle
    STEP_LIMIT = "step_limit"    # the step budget ran out first


@dataclass
class PlanRecord:
    """One planner call: the step it was made at and the path it returned."""

    step: int
    path: list[int] | None
    seconds: float


@dataclass
class FlightRecord:
    """What a drone run adds to its trace: the flown states and inputs.

    Attributes
    ----------
    tau : float
        Control interval (s); one loop step is one interval.
    initial_state : list of float
        [x, y, z, ψ, θ, v] before the first interval.
    states : list of list of float
        The state at the end of every interval.
    inputs : list of list of float
        [ω, α, a] held over every interval.
    repairs : int
        Waypoints given up (the move excluded and the plan repaired).
    excluded_moves : int
        Drone moves excluded by repairs at the end of the run.
    controller : {"tracking", "synthesized"}
        Who flew: the tracker, or a synthesized controller
        (:class:`~otg_games.drone.synthesized.SynthesizedDroneAgent`) with the
        tracker where it holds no guarantee.
    guaranteed_intervals : int
        Intervals flown by the synthesized controller inside its winning domain.
    guarantee_bound : int or None
        The intervals the first synthesis guaranteed to the goal region from the start (None: not winning).
    guarantee : str
        How the guarantee ended: held to the goal region, or lost (when and why).
    mode : {"fast", "paper"}
        How the drone planned (:class:`~otg_games.drone.agent.DroneAgent`).
    """

    tau: float
    initial_state: list[float]
    states: list[list[float]] = field(default_factory=list)
    inputs: list[list[float]] = field(default_factory=list)
    repairs: int = 0
    excluded_moves: int = 0
    controller: str = "tracking"
    guaranteed_intervals: int = 0
    guarantee_bound: int | None = None
    guarantee: str = ""
    mode: str = "fast"


@dataclass
class LassoRecord:
    """What a counterexample adds to its trace: the shape of the lasso play.

    Attributes
    ----------
    prefix_moves : int
        Agent moves before the cycle.
    cycle_moves : int
        Agent moves in the cycle that repeats forever.
    cycle_start_step : int
        The trace step where the cycle begins.
    """

    prefix_moves: int
    cycle_moves: int
    cycle_start_step: int


@dataclass
class PlannerStats:
    """How a strategy-playing planner spent the run.

    Attributes
    ----------
    strategy_periods : int
        Periods planned by the winning strategy.
    fallbacks : int
        Periods planned by the fallback (outside the winning region).
    """

    strategy_periods: int = 0
    fallbacks: int = 0


@dataclass
class Trace:
    """Everything a run did, JSON-serialisable.

    Attributes
    ----------
    cells : list of int
        The agent's flat cell at every time step, the start first
        (``len(cells) - 1`` agent moves, waiting included).
    positions : list of list of float
        The agent's position (cell centre, or the drone's true position)
        at every time step.
    env_states : list of dict
        The distinct environment states (``EnvState.to_json``) in order.
    env_index : list of int
        Per time step, the index into ``env_states`` in force then.
    plans : list of PlanRecord
        Every planner call.
    obstacles : list of list of int
        Per environment state, the occupied (dynamic obstacle) cells.
    flight : FlightRecord or None
        Drone runs: states, inputs, repairs.
    lasso : LassoRecord or None
        Counterexample plays: prefix and cycle.
    planner_stats : PlannerStats or None
        Runs of the game planner: strategy periods and fallbacks.
    mission : dict or None
        Mission runs (:func:`otg_games.missions.run_mission`): what the run
        achieved (regions entered in order, visits, justice met, violations).
    rules : dict
        The grid's rules it ran under (``corner_cutting``, ``obstacle_rule``).
    """

    world: str
    case: str
    planner: str
    seed: int | None
    period: int
    schedule: str
    cells: list[int] = field(default_factory=list)
    positions: list[list[float]] = field(default_factory=list)
    env_states: list[dict] = field(default_factory=list)
    env_index: list[int] = field(default_factory=list)
    obstacles: list[list[int]] = field(default_factory=list)
    plans: list[PlanRecord] = field(default_factory=list)
    outcome: Outcome = Outcome.STEP_LIMIT
    message: str = ""
    seconds: float = 0.0
    flight: FlightRecord | None = None
    lasso: LassoRecord | None = None
    planner_stats: PlannerStats | None = None
    mission: dict | None = None
    rules: dict = field(default_factory=lambda: {"corner_cutting": False, "obstacle_rule": "overlap"})

    @property
    def steps(self) -> int:
        """Agent moves (time steps after the start, waiting included)."""
        return max(0, len(self.cells) - 1)

    @property
    def replans(self) -> int:
        """Number of planner calls."""
        return len(self.plans)

    @property
    def path_length(self) -> float:
        """Metres travelled: the sum of distances between consecutive positions."""
        if len(self.positions) < 2:
            return 0.0
        pts = np.asarray(self.positions, dtype=float)
        return float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum())

    @property
    def planning_seconds(self) -> float:
        return float(sum(p.seconds for p in self.plans))

    def obstacles_at(self, step: int) -> list[int]:
        """Dynamic obstacle cells in force at time ``step``.

        Parameters
        ----------
        step : int
            A time step (0 the start).

        Returns
        -------
        list of int
        """
        return self.obstacles[self.env_index[step]]

    def summary(self) -> dict[str, Any]:
        """The headline numbers (what ``otg simulate --json`` prints).

        Returns
        -------
        dict
        """
        out = {
            "world": self.world, "case": self.case, "planner": self.planner, "seed": self.seed,
            "outcome": self.outcome.value, "steps": self.steps, "replans": self.replans,
            "path_length": round(self.path_length, 6), "seconds": round(self.seconds, 6),
            "planning_seconds": round(self.planning_seconds, 6), "message": self.message, "rules": dict(self.rules),
        }
        if self.mission is not None:
            out["mission"] = self.mission
        if self.planner_stats is not None:
            out["strategy_periods"] = self.planner_stats.strategy_periods
            out["fallbacks"] = self.planner_stats.fallbacks
        if self.flight is not None:
            out["repairs"] = self.flight.repairs
            if self.flight.controller == "synthesized":
                out["guaranteed_intervals"] = self.flight.guaranteed_intervals
                out["guarantee_bound"] = self.flight.guarantee_bound
                out["guarantee"] = self.flight.guarantee
        return out

    def to_dict(self) -> dict[str, Any]:
        """The whole trace as plain data (JSON-ready), with its summary.

        Returns
        -------
        dict
        """
        data = asdict(self)
        data["outcome"] = self.outcome.value
        data["summary"] = self.summary()
        return data

    def to_json(self, path: str | os.PathLike | None = None) -> str:
        """The trace as JSON text, also written to ``path`` when given (atomically: complete, or not at all).

        Parameters
        ----------
        path : path-like, optional
            Where to write it (an existing file is replaced when the new one is complete).

        Returns
        -------
        str
        """
        text = json.dumps(self.to_dict())
        if path is not None:
            from otg_games.outputs import atomic_text

            atomic_text(path, text, "trace")
        return text

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> "Trace":
        """The inverse of :meth:`to_dict`.

        Parameters
        ----------
        data : dict
            As :meth:`to_dict` writes it.

        Returns
        -------
        Trace
        """
        data = dict(data)
        data.pop("summary", None)
        data["outcome"] = Outcome(data["outcome"])
        data["plans"] = [PlanRecord(**p) for p in data.get("plans", [])]
        for key, record in (("flight", FlightRecord), ("lasso", LassoRecord), ("planner_stats", PlannerStats)):
            if data.get(key) is not None:
                data[key] = record(**data[key])
        return cls(**data)


def load_trace(path: str | os.PathLike) -> Trace:
    """Read a trace written by :meth:`Trace.to_json`.

    Parameters
    ----------
    path : path-like
        The file.

    Returns
    -------
    Trace

    Raises
    ------
    InputError
        When the file cannot be read or is not a trace.
    """
    from abstraction import InputError

    try:
        data = json.loads(Path(path).read_text())
    except OSError as exc:
        raise InputError(f"cannot read trace {path}: {exc.strerror}") from None
    except (ValueError, UnicodeDecodeError) as exc:
        raise InputError(f"{path} is not a trace file: {exc}") from None
    problem = trace_problem(data)
    if problem:
        raise InputError(f"{path} is not a trace file: {problem}")
    try:
        return Trace.from_dict(data)
    except (ValueError, TypeError, KeyError) as exc:
        raise InputError(f"{path} is not a trace file: {exc}") from None


def _whole(x: Any) -> bool:
    return isinstance(x, int) and not isinstance(x, bool)


def _number(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def trace_problem(data: Any) -> str:
    """What makes ``data`` (a parsed trace file) not a trace, in words; "" when it is one.

    The per-step lists must line up (a position, a cell and an environment
    index per step), every entry of the right type, every index in range,
    so a damaged or hand-edited file is refused instead of drawn wrong.

    Parameters
    ----------
    data : object
        What ``json.load`` read.

    Returns
    -------
    str
        The first problem found, or "".
    """
    if not isinstance(data, dict):
        return "it is not a JSON object"
    for key in ("world", "case", "planner", "outcome"):
        if not isinstance(data.get(key), str):
            return f"{key!r} must be a string"
    cells, positions, index = data.get("cells", []), data.get("positions", []), data.get("env_index", [])
    states, obstacles = data.get("env_states", []), data.get("obstacles", [])
    for key, value in (("cells", cells), ("positions", positions), ("env_index", index), ("env_states", states),
                       ("obstacles", obstacles)):
        if not isinstance(value, list):
            return f"{key!r} must be a list"
    if not all(_whole(c) and c >= 0 for c in cells):
        return "'cells' must be whole numbers >= 0"
    if not all(isinstance(p, list) and p and all(_number(x) for x in p) for p in positions):
        return "'positions' must be lists of numbers"
    if len({len(p) for p in positions}) > 1:
        return "'positions' mix dimensions"
    if len(positions) != len(cells) or len(index) != len(cells):
        return (f"it has {len(cells)} cells, {len(positions)} positions and {len(index)} environment indices; "
                "each step needs one of each")
    if not all(_whole(i) and 0 <= i < max(len(states), len(obstacles)) for i in index):
        return "'env_index' points past its environment states"
    if not all(isinstance(o, list) and all(_whole(c) and c >= 0 for c in o) for o in obstacles):
        return "'obstacles' must be lists of cells"
    mission = data.get("mission")
    if mission is not None:
        if not isinstance(mission, dict):
            return "'mission' must be an object"
        regions = mission.get("regions", {})
        if not isinstance(regions, dict) or not all(
                isinstance(box, list) and box and all(isinstance(p, list) and len(p) == 2 and all(_number(x) for x in p)
                                                      for p in box) for box in regions.values()):
            return "'mission.regions' must map names to boxes ([lo, hi] number pairs)"
        visits = mission.get("visits", [])
        if not isinstance(visits, list) or not all(
                isinstance(v, dict) and isinstance(v.get("region"), str) and _whole(v.get("step"))
                and 0 <= v["step"] < max(len(cells), 1) for v in visits):
            return "'mission.visits' must be {region, step} entries with steps of the trace"
    return ""


def trace_misfit(trace: Trace, world) -> str:
    """Why ``trace`` cannot have run in ``world`` (another dimension, cells off its grid); "" when it fits.

    Parameters
    ----------
    trace : Trace
        A loaded trace.
    world : World
        The world to draw it in.

    Returns
    -------
    str
    """
    dims = {len(p) for p in trace.positions}
    if dims and dims != {world.ndim}:
        return f"the trace is {dims.pop()}D but {world.name} is {world.ndim}D"
    n = world.grid.n_cells
    if any(c >= n for c in trace.cells) or any(c >= n for o in trace.obstacles for c in o):
        return f"the trace's cells lie off {world.name}'s grid of {n:,} cells"
    return ""

"""Traces: what a run of the on-the-go loop did, step by step, as JSON."""

from __future__ import annotations

import json
import os
from dataclasses import asdict, dataclass, field
from enum import Enum
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["Outcome", "Trace", "PlanRecord", "load_trace"]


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
    states: list[list[float]] = field(default_factory=list)   # kinodynamic runs: per control interval
    inputs: list[list[float]] = field(default_factory=list)   # kinodynamic runs: per control interval
    extra: dict[str, Any] = field(default_factory=dict)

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
        """Dynamic obstacle cells in force at time ``step``."""
        return self.obstacles[self.env_index[step]]

    def summary(self) -> dict[str, Any]:
        """The headline numbers (what ``otg simulate --json`` prints)."""
        return {
            "world": self.world, "case": self.case, "planner": self.planner, "seed": self.seed,
            "outcome": self.outcome.value, "steps": self.steps, "replans": self.replans,
            "path_length": round(self.path_length, 6), "seconds": round(self.seconds, 6),
            "planning_seconds": round(self.planning_seconds, 6), "message": self.message,
        }

    def to_dict(self) -> dict[str, Any]:
        data = asdict(self)
        data["outcome"] = self.outcome.value
        data["summary"] = self.summary()
        return data

    def to_json(self, path: str | os.PathLike | None = None) -> str:
        text = json.dumps(self.to_dict())
        if path is not None:
            Path(path).write_text(text)
        return text

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> "Trace":
        data = dict(data)
        data.pop("summary", None)
        data["outcome"] = Outcome(data["outcome"])
        data["plans"] = [PlanRecord(**p) for p in data.get("plans", [])]
        return cls(**data)


def load_trace(path: str | os.PathLike) -> Trace:
    """Read a trace written by :meth:`Trace.to_json`."""
    from abstraction import InputError

    try:
        data = json.loads(Path(path).read_text())
        return Trace.from_dict(data)
    except OSError as exc:
        raise InputError(f"cannot read trace {path}: {exc.strerror}") from None
    except (ValueError, TypeError, KeyError) as exc:
        raise InputError(f"{path} is not a trace file: {exc}") from None

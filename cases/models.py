"""The cases' simulator face: the random processes of the paper.

Every case model has ``reset() -> EnvState`` and
``step(rng, state, agent_history) -> EnvState`` (one environment change)
and ``occupancy(state) -> bool[n_cells]`` (the dynamic obstacle cells).
The rules, fixed so that runs are comparable (DESIGN.md):

* static — nothing changes;
* 1 — at the first change, ``count`` random free cells of R become
  obstacles and stay;
* 2a — at every change the obstacles in R vanish and ``count`` fresh random
  cells of R appear;
* 2b — at every change ``count`` new random cells of R appear, old ones
  stay, up to ``max_total``;
* 3 — like 2b but anywhere in X off the path covered so far;
* 4 — every mover takes a uniform random step within ``step`` (per axis in
  [-step, step]) staying inside its region, off static obstacles, off the
  covered path and off the goal cell; a step that breaks a rule is redrawn
  up to ``MOVER_RETRIES`` times, then the mover stays.

Appearing obstacles never take the start cell, the goal cell or the agent's
current cell.  Choice (not fixed by the paper): case 4 movers keep off the
goal cell too, as appearing obstacles do; otherwise a mover could park on
the goal and no planner could ever finish.

The game face (all moves the environment *could* make) is added beside
each simulator in :mod:`cases.game_face`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from cases.spec import CaseSpec
from cases.world import World

__all__ = ["EnvState", "CaseModel", "build_case", "MOVER_RETRIES"]

#: Redraws of an illegal case-4 step before the mover stays put.
MOVER_RETRIES = 10


@dataclass(frozen=True, eq=False)
class EnvState:
    """One state of the environment.

    Attributes
    ----------
    cells : int64[k], sorted
        Dynamic obstacle cells (cases 1-3).
    movers : float[m, n, 2]
        Current boxes of the case-4 movers (empty elsewhere).
    changes : int
        Number of environment changes so far.
    """

    cells: np.ndarray
    movers: np.ndarray
    changes: int = 0

    def to_json(self) -> dict:
        return {"cells": self.cells.tolist(), "movers": self.movers.tolist(), "changes": self.changes}

    @classmethod
    def from_json(cls, data: dict, ndim: int) -> "EnvState":
        movers = np.asarray(data.get("movers", []), dtype=float).reshape(-1, ndim, 2)
        return cls(cells=np.asarray(data.get("cells", []), dtype=np.int64), movers=movers,
                   changes=int(data.get("changes", 0)))


@dataclass(frozen=True, eq=False)
class CaseModel:
    """A world together with a case: the simulator face.

    Build it with :func:`build_case`.

    Examples
    --------
    >>> import numpy as np
    >>> from cases import get_world, paper_case
    >>> model = build_case(get_world("paper-2d"), paper_case("2b"))
    >>> state = model.reset()
    >>> rng = np.random.default_rng(0)
    >>> state = model.step(rng, state, [model.world.start_cell])
    >>> len(state.cells), bool(model.region_cells[state.cells].all())
    (3, True)
    """

    world: World
    spec: CaseSpec
    _cache: dict = field(default_factory=dict, repr=False)

    @property
    def kind(self) -> str:
        return self.spec.kind

    @property
    def grid(self):
        return self.world.grid

    @cached_property
    def region_cells(self) -> np.ndarray:
        """bool[n_cells]: cells of the region R (cases 1, 2a, 2b); all of X otherwise."""
        if self.spec.region is None:
            return np.ones(self.grid.n_cells, dtype=bool)
        return self.grid.blocked_by_boxes([self.spec.region])

    @cached_property
    def protected(self) -> np.ndarray:
        """bool[n_cells]: cells no obstacle may ever take (static ones, start, goal)."""
        mask = self.world.static_blocked.copy()
        mask[self.world.start_cell] = True
        mask[self.world.goal_cell] = True
        return mask

    # ------------------------------------------------------------ simulator
    def reset(self) -> EnvState:
        """The initial environment state (no dynamic cells; movers at their boxes)."""
        movers = np.asarray([m.box for m in self.spec.movers], dtype=float).reshape(
            len(self.spec.movers), self.world.ndim, 2)
        return EnvState(cells=np.zeros(0, dtype=np.int64), movers=movers, changes=0)

    def occupancy(self, state: EnvState) -> np.ndarray:
        """bool[n_cells]: cells occupied by dynamic obstacles in ``state``."""
        occ = np.zeros(self.grid.n_cells, dtype=bool)
        occ[state.cells] = True
        if state.movers.shape[0]:
            occ |= self.grid.blocked_by_boxes(state.movers)
        return occ

    def step(self, rng: np.random.Generator, state: EnvState, agent_history) -> EnvState:
        """One environment change, following the case's simulator rule.

        Parameters
        ----------
        rng : numpy Generator
        state : EnvState
        agent_history : sequence of int
            Flat cells the agent has covered so far, the last being its
            current cell.
        """
        history = np.asarray(agent_history, dtype=np.int64).reshape(-1)
        if history.size == 0:
            raise ValueError("agent_history must hold at least the agent's current cell")
        kind = self.kind
        nxt = state.changes + 1
        if kind == "static" or (kind == "1" and state.changes > 0):
            return EnvState(state.cells, state.movers, nxt)
        if kind == "4":
            return EnvState(state.cells, self._move_all(rng, state.movers, history), nxt)
        candidates, size = self.appearing(state, history)
        new = _sample(rng, candidates, size)
        kept = state.cells if kind in ("2b", "3") else state.cells[:0]
        return EnvState(np.sort(np.concatenate([kept, new])), state.movers, nxt)

    def appearing(self, state: EnvState, agent_history) -> tuple[np.ndarray, int]:
        """Cases 1-3: the cells new obstacles may take at the next change, and how many appear.

        The simulator draws ``min(size, len(cells))`` of them; the
        counterexample replay checks a play against the same rule.
        """
        history = np.asarray(agent_history, dtype=np.int64).reshape(-1)
        forbidden = self.protected.copy()
        forbidden[history[-1]] = True  # never onto the agent
        size = self.spec.count
        if self.kind in ("2b", "3"):
            if self.kind == "3":
                forbidden[history] = True  # off the covered path
            else:
                forbidden |= ~self.region_cells
            forbidden[state.cells] = True
            size = min(size, max(0, self.spec.max_total - state.cells.shape[0]))
        else:
            forbidden |= ~self.region_cells
        candidates = np.flatnonzero(~forbidden)
        return candidates, min(size, int(candidates.shape[0]))

    def _move_all(self, rng: np.random.Generator, movers: np.ndarray, history: np.ndarray) -> np.ndarray:
        covered = np.zeros(self.grid.n_cells, dtype=bool)
        covered[history] = True
        banned = self.world.static_blocked | covered
        banned = banned.copy()
        banned[self.world.goal_cell] = True
        out = movers.copy()
        for i, spec in enumerate(self.spec.movers):
            for _ in range(MOVER_RETRIES):
                shift = rng.uniform(-spec.step, spec.step)
                box = out[i] + shift[:, None]
                if np.any(box[:, 0] < spec.region[:, 0] - 1e-9) or np.any(box[:, 1] > spec.region[:, 1] + 1e-9):
                    continue
                if banned[self.grid.blocked_by_boxes([box])].any():
                    continue
                out[i] = box
                break
        return out


def _sample(rng: np.random.Generator, candidates: np.ndarray, k: int) -> np.ndarray:
    k = min(k, candidates.shape[0])
    if k <= 0:
        return np.zeros(0, dtype=np.int64)
    return rng.choice(candidates, size=k, replace=False).astype(np.int64)


def build_case(world: World, spec: CaseSpec) -> CaseModel:
    """Pair a world with a validated case spec."""
    return CaseModel(world=world, spec=spec)

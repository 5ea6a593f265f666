"""An adversarial environment: among changes the case's own rule can make, the one that hurts the robot most.

The simulator's environment is random (the kind's :meth:`cases.CaseKind.step`).
A strategy that claims to win against *every* environment should also win
against one that tries: :class:`WorstOfSamples` draws ``samples`` changes
from the kind's own rule at each change (so every move it makes is one the
case allows, whatever the kind, user-registered ones included) and keeps
the one that leaves the robot farthest from the goal: cut off beats any
distance, then the longest shortest path from the robot's cell through the
new obstacles; a change that puts an obstacle on the robot's planned next
cells wins ties.  ``run_on_the_go(..., environment=WorstOfSamples())``
plays it.

It is a heuristic adversary (the exact worst case is the explicit game's
environment strategy, which the counterexample replay plays), but a cheap
one that works on every world size.

Examples
--------
>>> from cases import get_world, paper_case
>>> from otg_games.loop import run_on_the_go
>>> trace = run_on_the_go(get_world("paper-2d"), paper_case("2a", count=1), environment=WorstOfSamples(2),
...                       max_steps=200)
>>> trace.outcome.value   # one obstacle straight ahead after every move: the robot never arrives
'step_limit'
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from abstraction import InputError, check_whole_number, grid_distances
from abstraction.moves import move_set
from cases.env_state import EnvState
from cases.kinds import AppearingKind

__all__ = ["WorstOfSamples"]


def _neighbours(grid, cell: int) -> list[int]:
    """The cells one move from ``cell`` (inside the grid), in move order."""
    offsets = move_set(grid.ndim).offsets[1:]
    at = np.asarray(np.unravel_index(cell, grid.shape))
    dest = at[None, :] + offsets
    inside = np.all((dest >= 0) & (dest < np.asarray(grid.shape)), axis=1)
    return np.ravel_multi_index(tuple(dest[inside].T), grid.shape).tolist()


class WorstOfSamples:
    """At every change, the worst for the robot of ``samples`` draws of the kind's own rule.

    Parameters
    ----------
    samples : int
        Draws per change (at least 1; 1 is the random environment).
    """

    def __init__(self, samples: int = 16) -> None:
        self.samples = check_whole_number(samples, "samples")

    def change(self, model, rng: np.random.Generator, state: EnvState, history: Sequence[int],
               plan: Sequence[int] | None = None) -> EnvState:
        """The next environment state.

        Parameters
        ----------
        model : CaseModel
            The world and case.
        rng : numpy Generator
            The run's random source (each draw uses it, so a run is reproducible).
        state : EnvState
            The state before the change.
        history : sequence of int
            The robot's covered cells, its current cell last.
        plan : sequence of int, optional
            The robot's planned cells ahead (an obstacle there breaks ties).

        Returns
        -------
        EnvState

        Raises
        ------
        InputError
            When ``history`` is empty (the robot's cell is needed).
        """
        if not len(history):
            raise InputError("the adversary needs the robot's cell (history ends with it)")
        world = model.world
        cell = int(history[-1])
        ahead = np.asarray([] if plan is None else list(plan)[1:4], dtype=np.int64)
        best, best_score = None, None
        for candidate in self._candidates(model, rng, state, history, plan):
            blocked = world.static_blocked | model.occupancy(candidate)
            blocked_here = blocked[cell]
            blocked[cell] = False
            dist = int(grid_distances(world.grid, blocked, world.goal_cell)[cell])
            far = np.iinfo(np.int64).max if dist < 0 else dist
            score = (far, int(blocked[ahead].sum()) if ahead.size else 0, not blocked_here)
            if best_score is None or score > best_score:
                best, best_score = candidate, score
        return best

    def _candidates(self, model, rng, state, history, plan):
        """Draws of the kind's rule, then (kinds whose obstacles appear) the rule's changes that want the cells
        the robot may step into next, each padded by the rule itself (:meth:`cases.CaseKind.scripted_step`)."""
        for _ in range(self.samples):
            yield model.step(rng, state, history)
        rules = model.rules
        if not isinstance(rules, AppearingKind):
            return
        grid = model.world.grid
        cell = int(history[-1])
        near = _neighbours(grid, cell)
        ahead = [] if plan is None else [int(c) for c in list(plan)[1:]]
        wanted = [[c] for c in dict.fromkeys(ahead[:1] + near)]
        if len(ahead) > 1:
            wanted.append(ahead[:max(1, int(model.spec.count))])
        for cells in wanted:
            new, violation = rules.scripted_step(model, state, history, cells)
            if new is not None:
                yield new

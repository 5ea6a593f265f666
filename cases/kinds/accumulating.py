"""The game face shared by the accumulating cases (2b and 3).

Monotone growth: from a set of j cells, the environment may add up to
min(count, max_total - j) of the other candidate cells.  States and moves
are counted before anything is enumerated, and refused past
:data:`MAX_ENV_STATES` / :data:`MAX_ENV_MOVES`.

Solver (``method="auto"``, any schedule): first a *timed cut*, a
sufficient condition for the environment's win that is exact when it
holds.  If some m changes can place a set C of at most min(max_total,
m * count) cells that separates the start from the goal, every cell of C
farther from the start than the robot can walk by the m-th change (t_m
moves, :func:`cases.change_times`), then C is placed in time whatever the
robot does, and the robot can never pass it: not winnable, with C as the
environment's script (:func:`abstraction.separating_cut` finds the
smallest C for each m).  Otherwise the product game decides where it fits
(constant schedule); where it does not, the answer is unknown, with the
reason.
"""

from __future__ import annotations

import itertools
import math
import time

import numpy as np

from abstraction import (
    EnvModel, GameTooLargeError, grid_distances,
)
from abstraction.grid_games.interdiction import separating_cut
from cases.kinds.placements import MAX_ENV_MOVES, AppearingKind, PlacementScript, count_growth_moves, set_component
from cases.methods.protocol import Budget, MethodResult, NoCertificate, Proves, ShapeRefused, SolvingMethod, Status
from cases.methods.registry import register_method
from cases.spec import change_times

__all__ = ["AccumulatingKind", "TimedCut", "NeverCut"]


def growth_successors(sets: list[tuple[int, ...]], cells: np.ndarray, per_change: int, cap: int) -> list[list[int]]:
    """For each set, the index of every set it can grow into at one change."""
    index = {s: i for i, s in enumerate(sets)}
    pool = cells.tolist()
    succ = []
    for s in sets:
        rest = [c for c in pool if c not in s]
        room = min(per_change, cap - len(s), len(rest))
        nxt = []
        for size in range(room + 1):
            for extra in itertools.combinations(rest, size):
                nxt.append(index[tuple(sorted(s + extra))])
        succ.append(nxt)
    return succ




class AccumulatingKind(AppearingKind):
    """Old obstacles stay and new ones keep appearing, up to ``max_total``."""

    parameters = frozenset({"region", "count", "max_total"})
    accumulates = True
    obstacles_persist = True
    methods = ("timed-cut", "explicit", "face-product", "never-cut", "on-the-fly")

    def game_face(self, model) -> EnvModel:
        # Monotone growth of the obstacle set (see the module docstring).
        spec = model.spec

        def moves_fit(cells: np.ndarray, hint: str) -> None:
            n_moves = count_growth_moves(cells.shape[0], spec.count, spec.max_total)
            if n_moves > MAX_ENV_MOVES:
                raise GameTooLargeError(
                    f"case {self.name} with count = {spec.count}, max_total = {spec.max_total} over "
                    f"{cells.shape[0]} cells gives {n_moves:,} environment moves (limit {MAX_ENV_MOVES:,}); {hint}")

        cells, sets = self.enumerate_sets(model, spec.max_total, "max_total", check=moves_fit)
        succ = growth_successors(sets, cells, spec.count, spec.max_total)
        comp = set_component("accumulated", sets, model.grid.n_cells, succ, False)
        return EnvModel((comp,), (0,), model.grid.n_cells)

    def settled(self, model, state):
        # At the cap no cell appears any more and none vanishes.
        cap = model.spec.max_total
        return (f"{self.title} has reached max_total = {cap} cells; the obstacles stay"
                if state.cells.shape[0] >= cap else "")

    def timed_cut(self, model) -> list[list[int]] | None:
        """The cells to place at each change for a cut the robot cannot beat (module docstring), or None.

        Parameters
        ----------
        model : CaseModel
            The world and case.

        Returns
        -------
        list of list of int or None
            ``chunks[j]``: the cut cells of change j + 1 (at most ``count``).
        """
        world, spec = model.world, model.spec
        changes = max(1, math.ceil(spec.max_total / max(1, spec.count)))
        times = change_times(spec.period, spec.schedule, changes)
        walk = grid_distances(world.grid, world.static_blocked, world.start_cell).astype(np.int64)
        walk = np.where(walk < 0, np.iinfo(np.int64).max, walk)
        placeable = np.zeros(world.grid.n_cells, dtype=bool)
        placeable[self.placement_cells(model)] = True
        for m in range(1, changes + 1):
            eligible = placeable & (walk > times[m - 1])
            cut = separating_cut(world.grid, world.static_blocked, world.start_cell, world.goal_cell, eligible)
            if cut is None or cut.shape[0] > min(spec.max_total, m * spec.count):
                continue
            cut = cut[np.argsort(walk[cut], kind="stable")].tolist()
            return [cut[i : i + spec.count] for i in range(0, len(cut), spec.count)]
        return None

class TimedCut(SolvingMethod):
    """Cases 2b and 3: a cut placed before the robot can reach it (the module docstring): not winnable."""

    name = "timed-cut"
    description = "cases 2b, 3: a cut of the start from the goal placed in time, whatever the robot does"
    proves = Proves(frozenset({"not winnable"}), "exact")
    work_unit = "cuts"

    def applies(self, model):
        # Accumulating obstacles.
        if not isinstance(model.rules, AccumulatingKind):
            return ShapeRefused(self.name, needs="obstacles that accumulate (cases 2b, 3)")
        return None

    def solve(self, model, budget: Budget) -> MethodResult:
        # One minimum cut per change.
        t0 = time.perf_counter()
        chunks = model.rules.timed_cut(model)
        if chunks is None:
            return self.unknown(NoCertificate(self.name, f"no cut of at most max_total = {model.spec.max_total} "
                                                         "cells can be placed before the robot passes"),
                                solve_seconds=time.perf_counter() - t0)
        n_cut = sum(len(c) for c in chunks)
        return self.result(
            Status.NOT_WINNABLE, solve_seconds=time.perf_counter() - t0,
            env_script=PlacementScript(lambda cell, changes: chunks[changes] if changes < len(chunks) else ()),
            reason=f"{n_cut} cells placed within {len(chunks)} change{'s' if len(chunks) != 1 else ''} cut the "
                   "start off the goal before the robot can reach them")


class NeverCut(SolvingMethod):
    """Cases 1, 2b and 3: no ``max_total`` cells cut the start off; wait for a change, then walk (an upper bound).

    The change waited for is the cap's, or an earlier one whose worst walk
    ends before the next change (:meth:`cases.kinds.placements.AppearingKind.never_cut`).
    """

    name = "never-cut"
    description = ("cases 1, 2b, 3: no cells that may appear cut the start off: wait for the last change (or an "
                   "earlier one whose worst walk fits its period), then walk")
    proves = Proves(frozenset({"winnable"}), "upper bound")
    work_unit = "walks"

    def applies(self, model):
        # Appearing obstacles whose changes end (1, 2b, 3).
        rules = model.rules
        if not isinstance(rules, AppearingKind) or rules.changes_for_ever:
            return ShapeRefused(self.name, needs="obstacles that appear and whose changes end (cases 1, 2b, 3)")
        return None

    def solve(self, model, budget: Budget) -> MethodResult:
        # Menger: max_total + 1 walks that share no placeable cell.
        found = model.rules.never_cut(model, budget)
        if found is None:
            return self.unknown(NoCertificate(self.name, "some cells where obstacles may appear (as many as may "
                                                         "stand at once) cut the start off the goal"))
        return found


register_method(TimedCut)
register_method(NeverCut)

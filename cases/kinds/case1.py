"""Case 1: obstacles appear once, at random, inside the compact region R.

Exact solver (``method="auto"``, :meth:`Case1.solve_game`): the one change
comes after the first T moves (under both schedules: T <- T * 1), and then
the world is static.  So the minimax number of agent moves is

    min over cells x within T moves of the start of  T + max over placements P of d_P(x, goal)

(or the distance itself when the goal is within T moves), where the inner
maximum is the "most vital nodes" of the shortest path
(:meth:`abstraction.CellArena.most_vital`); cells x are tried in order of
their static distance, and a placement search stops as soon as it shows x
cannot beat the best so far.  No product game is built.

Simulator: at the first change ``count`` random free cells of R become
obstacles and stay for good.  Game face: value 0 is "before the change";
from it the environment picks any placement of up to ``count`` cells of R
(start, goal and static cells excluded); a placement then stays (settled,
so the product needs no period counter there).
"""

from __future__ import annotations

import math
import time

import numpy as np

from abstraction import (
    EnvModel, grid_distances, ReachThenDescend, SearchBudgetExceeded, descend_first,
)
from cases.env_state import EnvState
from cases.kinds.base import ReplayStep
from cases.methods.protocol import Budget, MethodResult, Proves, ShapeRefused, SolvingMethod, Status, WorkRefused
from cases.methods.registry import get_method, register_method
from cases.violations import OneChangeOnly
from cases.kinds.placements import AppearingKind, PlacementScript, set_component
from cases.kinds.registry import register_case_kind
from cases.spec import change_times

__all__ = ["Case1", "MostVital", "BEFORE_CHANGE"]

#: The label of case 1's value 0, the environment before its one change.
BEFORE_CHANGE = "before the change"


class Case1(AppearingKind):
    """Case 1 (see the module docstring).

    Examples
    --------
    >>> from cases import build_case, get_world, paper_case
    >>> model = build_case(get_world("paper-2d"), paper_case("1", count=1))
    >>> env = model.rules.game_face(model)
    >>> env.n_states, env.components[0].labels[0]       # before the change, then {} and 40 single cells
    (42, 'before the change')
    """

    name = "1"
    title = "case 1"
    methods = ("most-vital", "explicit", "face-product", "never-cut", "on-the-fly")
    waits_when_blocked = True
    face_exact = True
    obstacles_persist = True

    def step(self, model, rng, state, history):
        # The one change draws the cells; later changes keep them.
        if state.changes > 0:
            return EnvState(state.cells, state.movers, state.changes + 1)
        return super().step(model, rng, state, history)

    def game_face(self, model) -> EnvModel:
        # Before the change, then one placement of up to ``count`` cells for good.
        _, sets = self.enumerate_sets(model, model.spec.count, "count", extra_states=1)
        values = [()] + sets  # value 0: before the change (no cells yet)
        succ = [list(range(1, len(values)))] + [[i] for i in range(1, len(values))]
        comp = set_component("placement", values, model.grid.n_cells, succ, False, labels=[BEFORE_CHANGE] + sets)
        return EnvModel((comp,), (0,), model.grid.n_cells)

    def abstract_state(self, model, env, state):
        # "Before the change" until the first change, then the placement.
        if state.changes == 0:
            return env.components[0].value_of(BEFORE_CHANGE)
        return super().abstract_state(model, env, state)

    def replay_change(self, model, env, old, new, covered, context, n_change):
        # The first change as for every appearing case; later ones keep the cells.
        if n_change > 1:
            same = env.occupancy([old])[0].tolist() == env.occupancy([new])[0].tolist()
            return ReplayStep(same, None if same else OneChangeOnly(n_change), context)
        return super().replay_change(model, env, old, new, covered, context, n_change)

    def check_change(self, model, old, new, history, n_change):
        # The one change draws as every appearing case; after it nothing changes.
        if old.changes > 0:
            same = np.array_equal(np.sort(old.cells), np.sort(new.cells))
            return None if same else OneChangeOnly(n_change)
        return super().check_change(model, old, new, history, n_change)


    def settled(self, model, state):
        # After its one change, case 1 never changes again.
        return "case 1 changes only once" if state.changes > 0 else ""

    def scripted_step(self, model, state, history, wanted):
        # The one change draws the wanted cells; later changes keep them.
        if state.changes > 0:
            return EnvState(state.cells, state.movers, state.changes + 1), None
        return super().scripted_step(model, state, history, wanted)

    def robot_cells_at_changes(self, model, reachable):
        # The one change comes after the first T moves: the robot is within T moves of the start.
        world = model.world
        from_start = grid_distances(world.grid, world.static_blocked, world.start_cell)[reachable]
        return reachable[(from_start >= 0) & (from_start <= change_times(model.spec.period, model.spec.schedule, 1)[0])]

    def schedule_matters(self, model) -> bool:
        # One change, after the first T moves under either schedule.
        return False

    def most_vital_search(self, model, budget: Budget) -> MethodResult:
        """The exact minimax by most-vital-nodes search (the module docstring), as :class:`MostVital` runs it.

        Parameters
        ----------
        model : CaseModel
            The world and case.
        budget : Budget
            ``max_work``: placements the search may evaluate.

        Returns
        -------
        MethodResult
        """
        t0 = time.perf_counter()
        method = get_method(MostVital.name)
        world = model.world
        arena = self.cell_arena(model, budget)
        period, count = model.spec.period, model.spec.count
        start = world.start_cell
        to_goal = arena.distances(frozenset())
        if 0 <= to_goal[start] <= period:
            path = descend_first(arena.legal(frozenset()), arena.offsets, to_goal, start)
            steps = int(to_goal[start])
            return method.result(Status.WINNABLE, steps_lower=steps, steps_upper=steps,
                                 strategy=ReachThenDescend(path), solve_seconds=time.perf_counter() - t0,
                                 reason="the goal is reached before the change")
        from_start = arena.distances(frozenset(), source=start)
        ball = np.flatnonzero((from_start >= 0) & (from_start <= period))
        lower = np.where(to_goal[ball] >= 0, to_goal[ball], np.iinfo(np.int32).max)
        best, best_cell, cuts = math.inf, -1, {}
        for x in ball[np.argsort(lower, kind="stable")].tolist():
            if to_goal[x] < 0 or period + int(to_goal[x]) >= best:
                if best < math.inf:
                    break
                cuts[x] = frozenset()  # walled off by the static obstacles alone
                continue
            try:
                value, placement = arena.most_vital(x, count, exclude=(x,), cutoff=best - period)
            except SearchBudgetExceeded as exc:
                return method.unknown(WorkRefused(method.name, arena.spent, arena.budget, "placements"),
                                      steps_upper=int(best) if best < math.inf else None,
                                      reason=f"{exc} (count = {count})" + (
                                          f"; a strategy with at most {int(best)} moves is known"
                                          if best < math.inf else ""),
                                      solve_seconds=time.perf_counter() - t0, work=arena.spent)
            cuts[x] = placement
            if period + value < best:
                best, best_cell = period + value, x
        searched = f"{len(cuts)} of {ball.shape[0]} cells within T = {period} moves searched"
        if best == math.inf:
            script = PlacementScript(lambda cell, changes: sorted(cuts.get(int(cell), ())))
            return method.result(Status.NOT_WINNABLE, env_script=script, solve_seconds=time.perf_counter() - t0,
                                 reason=f"every cell within T moves can be cut off; {searched}", work=arena.spent)
        legal0 = arena.legal(frozenset())
        first = descend_first(legal0, arena.offsets, from_start, best_cell)[::-1]
        return method.result(Status.WINNABLE, steps_lower=int(best), steps_upper=int(best),
                             strategy=ReachThenDescend(first), solve_seconds=time.perf_counter() - t0,
                             reason=searched, work=arena.spent)


class MostVital(SolvingMethod):
    """Case 1's exact minimax without a product game (the module docstring)."""

    name = "most-vital"
    description = "case 1: the best cell to stand on at the one change, by most-vital-nodes search (exact)"
    proves = Proves(frozenset({"winnable", "not winnable"}), "exact")
    work_unit = "placements"

    def applies(self, model):
        # Case 1's shape: one change after the first T moves (any schedule).
        if not isinstance(model.rules, Case1):
            return ShapeRefused(self.name, needs="case 1's one change")
        return None

    def solve(self, model, budget: Budget) -> MethodResult:
        # The kind's search.
        return model.rules.most_vital_search(model, budget)


register_method(MostVital)
register_case_kind(Case1)

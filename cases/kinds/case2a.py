"""Case 2a: each period the obstacles in R vanish and a fresh random set appears.

Simulator: at every change the old cells vanish and ``count`` fresh random
cells of R appear.  Game face: any placement of up to ``count`` cells of R,
afresh every period; memoryless (the draw ignores the old placement), so
one environment vertex per agent cell serves every state.

Exact solver (``method="auto"`` with T = 1 and the constant schedule):
the game then is "a fresh placement before every agent move", whose
minimax values :func:`abstraction.period_one_values` computes for every
cell at once, without the product game.  The robot's first move is made in
the empty world; its strategy is greedy on the values
(:class:`abstraction.GreedyOnValues`); when it loses, the environment's
counter-strategy at a cell is a placement around it that kills every move
into a winning cell.

With the paper's schedule (changes after T, 2T, 4T, 10T, 34T, ... moves)
the periods grow factorially, so after K changes a period is at least as
long as the longest finite distance on the grid (the free cells less
one): from then on the robot reaches the goal within the period or is cut
off, and the environment, which may place the same cells again, keeps it
cut off.  The game is then a finite sequence of K + 1 rounds, solved
exactly by :class:`abstraction.ScheduledPlacements` (strategy:
:class:`abstraction.FollowRounds`).  A constant T > 1 uses the product
game.

Under every other period and schedule, ``every-move`` bounds the answer
from above: an environment that re-places before *every* move is at least
as strong (it may place the same cells again at the moves between two
changes), so the period-one values are upper bounds of the real minimax
whatever the schedule, and descending them in the occupancy of the period
(:class:`abstraction.DescendValues`) arrives within them.  It proves wins
only, with bounds; the exact methods after it tighten them where they fit.
"""

from __future__ import annotations

import itertools
import time

import numpy as np

from abstraction import (
    CellArena, DescendValues, EnvModel, FollowRounds, GreedyOnValues, ScheduledPlacements,
    SearchBudgetExceeded, period_one_values,
)
from abstraction.moves import legal_moves
from cases.kinds.placements import AppearingKind, PlacementScript, set_component
from cases.methods.protocol import (
    Budget, MethodResult, NoCertificate, ParameterRefused, Proves, ScheduleRefused, ShapeRefused, SolvingMethod,
    Status, WorkRefused,
)
from cases.methods.registry import get_method, register_method
from cases.kinds.registry import register_case_kind
from cases.spec import next_period

__all__ = ["Case2a", "PeriodOne", "Rounds", "EveryMove"]


class Case2a(AppearingKind):
    """Case 2a (see the module docstring).

    Examples
    --------
    >>> from cases import build_case, get_world, paper_case
    >>> model = build_case(get_world("paper-2d"), paper_case("2a", count=1))
    >>> env = model.rules.game_face(model)
    >>> env.n_states, env.components[0].memoryless      # {} and 40 single cells of R
    (41, True)
    """

    name = "2a"
    title = "case 2a"
    methods = ("period-one", "every-move", "rounds", "explicit", "face-product", "on-the-fly")
    waits_when_blocked = True
    changes_for_ever = True
    face_exact = True

    def game_face(self, model) -> EnvModel:
        # Any placement of up to ``count`` cells of R, every period.
        _, sets = self.enumerate_sets(model, model.spec.count, "count")
        comp = set_component("placement", sets, model.grid.n_cells, None, True)
        return EnvModel((comp,), (0,), model.grid.n_cells)


    def period_one(self, model, budget: Budget) -> MethodResult:
        """The period-one fixpoint (T = 1, constant schedule), as :class:`PeriodOne` runs it.

        Parameters
        ----------
        model : CaseModel
            The world and case.
        budget : Budget
            Unused beyond its memory (the fixpoint is one pass per value).

        Returns
        -------
        MethodResult
        """
        t0 = time.perf_counter()
        method = get_method(PeriodOne.name)
        arena, values, steps = self.every_move_values(model, budget)
        seconds = time.perf_counter() - t0
        if steps is not None:
            return method.result(Status.WINNABLE, steps_lower=steps, steps_upper=steps,
                                 strategy=GreedyOnValues(values), solve_seconds=seconds)
        return method.result(Status.NOT_WINNABLE, env_script=_trap_script(arena, values, model.spec.count),
                             reason="every first move leads to a cell the fresh placements keep from the goal",
                             solve_seconds=seconds)

    def every_move_values(self, model, budget: Budget | None = None):
        """The period-one values and the start's minimax against a fresh placement before every move.

        Parameters
        ----------
        model : CaseModel
            The world and case.
        budget : Budget, optional
            Its memory ceiling.

        Returns
        -------
        arena : CellArena
        values : int64[n_cells]
            :func:`abstraction.period_one_values` (-1 where lost).
        steps : int or None
            The start's value (its first move in the empty world), None when lost.
        """
        world = model.world
        arena = self.cell_arena(model, budget)
        values = period_one_values(arena, model.spec.count)
        start = world.start_cell
        if start == world.goal_cell:
            return arena, values, 0
        legal = legal_moves(world.grid, world.static_blocked)[start]
        dest = start + arena.offsets
        first = values[np.where(legal, dest, start)]
        first = first[legal & (first >= 0)]
        return arena, values, (1 + int(first.min())) if first.shape[0] else None

    def every_move(self, model, budget: Budget) -> MethodResult:
        """The period-one values as a bound under any period and schedule, as :class:`EveryMove` runs it.

        Parameters
        ----------
        model : CaseModel
            The world and case.
        budget : Budget
            Its memory ceiling (the fixpoint is one pass per value).

        Returns
        -------
        MethodResult
        """
        t0 = time.perf_counter()
        method = get_method(EveryMove.name)
        _, values, steps = self.every_move_values(model, budget)
        seconds = time.perf_counter() - t0
        if steps is None:
            return method.unknown(NoCertificate(method.name, "a placement before every move keeps the robot from "
                                                "the goal, which proves nothing when it comes only at the changes"),
                                  solve_seconds=seconds)
        return method.result(Status.WINNABLE, steps_upper=steps, strategy=DescendValues(values),
                             reason=f"a fresh placement before every move (a stronger environment) still lets the "
                                    f"robot arrive within {steps} moves", solve_seconds=seconds)

    @staticmethod
    def round_lengths(model) -> list[int]:
        """The period lengths of the paper's schedule until one covers every finite distance.

        Parameters
        ----------
        model : CaseModel
            The world and case.

        Returns
        -------
        list of int
            L_1 .. L_{K+1}; the last is at least the free cells less one.
        """
        longest = int((~model.world.static_blocked).sum()) - 1
        lengths, i = [int(model.spec.period)], 1
        while lengths[-1] < longest:
            lengths.append(next_period(lengths[-1], i, model.spec.schedule))
            i += 1
        return lengths

    def rounds(self, model, budget: Budget) -> MethodResult:
        """The paper's schedule as finitely many rounds, solved exactly, as :class:`Rounds` runs it.

        Parameters
        ----------
        model : CaseModel
            The world and case.
        budget : Budget
            ``max_work``: placements the round searches may evaluate.

        Returns
        -------
        MethodResult
        """
        t0 = time.perf_counter()
        method = get_method(Rounds.name)
        arena = self.cell_arena(model, budget)
        lengths = self.round_lengths(model)
        solver = ScheduledPlacements(arena, model.spec.count, lengths)
        note = f"{len(lengths) - 1} changes, then a period of {lengths[-1]} moves"
        try:
            value, _ = solver.value(model.world.start_cell)
        except SearchBudgetExceeded as exc:
            return method.unknown(WorkRefused(method.name, arena.spent, arena.budget, "placements"),
                                  reason=f"{exc} (count = {model.spec.count})", solve_seconds=time.perf_counter() - t0,
                                  work=arena.spent)
        if value < float("inf"):
            return method.result(Status.WINNABLE, steps_lower=int(value), steps_upper=int(value),
                                 strategy=FollowRounds(solver), solve_seconds=time.perf_counter() - t0, reason=note,
                                 work=arena.spent)
        held: dict[str, list[int]] = {"last": []}

        def choose(cell: int, changes: int) -> list[int]:
            if changes < solver.changes:
                held["last"] = sorted(solver.env_turn(changes + 1, cell)[1])
            return held["last"]  # after the last round: the same cells again
        return method.result(Status.NOT_WINNABLE, env_script=PlacementScript(choose, holds_after=solver.changes),
                             solve_seconds=time.perf_counter() - t0, reason=note, work=arena.spent)


class PeriodOne(SolvingMethod):
    """Case 2a under T = 1 and the constant schedule: a fresh placement before every move (module docstring)."""

    name = "period-one"
    description = "case 2a, T = 1: the minimax of every cell against a fresh placement before each move (exact)"
    proves = Proves(frozenset({"winnable", "not winnable"}), "exact")
    work_unit = "placements"

    def applies(self, model):
        # Case 2a, T = 1, the constant schedule.
        spec = model.spec
        if not isinstance(model.rules, Case2a):
            return ShapeRefused(self.name, needs="case 2a's fresh placements")
        if spec.schedule != "constant":
            return ScheduleRefused(self.name, spec.schedule, "the constant schedule")
        if spec.period != 1:
            return ParameterRefused(self.name, "period", spec.period, "T = 1")
        return None

    def solve(self, model, budget: Budget) -> MethodResult:
        # The kind's fixpoint.
        return model.rules.period_one(model, budget)


class Rounds(SolvingMethod):
    """Case 2a under the paper's schedule: finitely many rounds, then a period longer than any walk."""

    name = "rounds"
    description = "case 2a, the paper's schedule: the rounds until a period outlasts every walk, solved exactly"
    proves = Proves(frozenset({"winnable", "not winnable"}), "exact")
    work_unit = "placements"

    def applies(self, model):
        # Case 2a under the paper's schedule.
        if not isinstance(model.rules, Case2a):
            return ShapeRefused(self.name, needs="case 2a's fresh placements")
        if model.spec.schedule != "paper":
            return ScheduleRefused(self.name, model.spec.schedule, "the paper's schedule")
        return None

    def solve(self, model, budget: Budget) -> MethodResult:
        # The kind's rounds.
        return model.rules.rounds(model, budget)


class EveryMove(SolvingMethod):
    """Case 2a, any period and schedule: the period-one values of a stronger environment bound the moves."""

    name = "every-move"
    description = ("case 2a, any period or schedule: a placement before every move is a stronger environment, "
                   "its minimax an upper bound")
    proves = Proves(frozenset({"winnable"}), "upper bound")
    work_unit = "placements"

    def applies(self, model):
        # Case 2a where period-one is not exact already.
        spec = model.spec
        if not isinstance(model.rules, Case2a):
            return ShapeRefused(self.name, needs="case 2a's fresh placements")
        if spec.schedule == "constant" and spec.period == 1:
            return ParameterRefused(self.name, "period", spec.period, "a period or schedule period-one does not "
                                                                      "solve exactly")
        return None

    def solve(self, model, budget: Budget) -> MethodResult:
        # The kind's bound.
        return model.rules.every_move(model, budget)


register_method(PeriodOne)
register_method(Rounds)
register_method(EveryMove)


def _trap_script(arena: CellArena, values: np.ndarray, count: int) -> PlacementScript:
    """At a losing cell: a placement of at most ``count`` cuttable neighbours killing every move into a winning cell."""
    blocked = arena.static_blocked

    def choose(cell: int, changes: int) -> list[int]:
        ok = arena.moves_from(cell, blocked)
        dest = cell + arena.offsets
        winning = [m for m in np.flatnonzero(ok).tolist() if values[dest[m]] >= 0]
        slots = [int(c) for c in set(arena.killers_of_moves(cell, winning))]
        for size in range(0, count + 1):
            for cells in itertools.combinations(sorted(slots), size):
                trial = blocked.copy()
                trial[list(cells)] = True
                alive = arena.moves_from(cell, trial)
                if not any(alive[m] for m in winning):
                    return list(cells)
        return []  # a winning cell: the robot was not trapped (the replay then fails)

    return PlacementScript(choose)


register_case_kind(Case2a)

"""The on-the-fly method: the explicit game explored from the start only as far as the answer needs.

The general method past the explicit game (issue 24): the same rule and
the same vertices as ``explicit`` (:meth:`cases.CaseKind.explicit_rule`,
both schedules, the covered path where the rule reads it), but grown and
solved together (:func:`abstraction.local_solving.solve_on_the_fly`): a
vertex whose answer is known (a real loss, or a win whose two bounds meet)
is not expanded further.  It is tuned to no layout and applies wherever the
explicit method does; it decides games whose full reachable part is far
beyond the budget when the answer is settled near the start (a win within
a few periods, or a trap the environment closes early).

What it proves: a win with a strategy and two bounds of the minimax (they
meet, and the steps are exact, when the search settled the start and the
rule is the real one), or a loss with the environment's strategy (replayed
by the driver under the simulator's rule).  Its work is counted in
vertices created, :data:`SOLVE_WORK` times
:data:`cases.methods.explicit.VERTEX_WORK` units each (the default budget
creates up to 2,500,000).
"""

from __future__ import annotations

import time

from abstraction.exploration import ExploredStrategy
from abstraction.local_solving import solve_on_the_fly
from abstraction.phases import build_phases
from cases.methods.explicit import VERTEX_WORK, _observer, explicit_rule_of, phase_cap, rule_refusal
from cases.methods.protocol import (
    Budget, MethodResult, Proves, ShapeRefused, SolvingMethod, Status, TimeRefused, WorkRefused,
)
from cases.methods.registry import register_method
from cases.replay import ExploredScript

__all__ = ["OnTheFlyMethod", "SOLVE_WORK"]

#: A vertex costs this many times the explicit method's work units: the game is solved again as it grows (two
#: solves each time it has grown by half: about six solves of every vertex in all).
SOLVE_WORK = 2


class OnTheFlyMethod(SolvingMethod):
    """The explicit game, explored and solved together (module docstring)."""

    name = "on-the-fly"
    description = ("the explicit game grown from the start and solved as it grows; settled vertices are not "
                   "expanded (local fixpoint)")
    proves = Proves(frozenset({"winnable", "not winnable"}), "bounds")
    work_unit = "vertices"

    def applies(self, model) -> ShapeRefused | None:
        # Wherever the explicit rule can be built.
        return rule_refusal(self.name, model)

    def solve(self, model, budget: Budget) -> MethodResult:
        # Grow and solve; a loss is replayed by the driver.
        t0 = time.perf_counter()
        world, spec = model.world, model.spec
        rule = explicit_rule_of(model)
        phases = build_phases(spec.period, spec.schedule, phase_cap(model, rule))
        max_vertices = max(1, budget.max_work // (VERTEX_WORK * SOLVE_WORK))
        sol = solve_on_the_fly(rule, world.grid, world.static_blocked, world.start_cell, world.goal_cell, phases,
                               max_states=max_vertices, max_bytes=budget.max_bytes, seconds=budget.time_limit)
        seconds = time.perf_counter() - t0
        size = (f"{sol.explored:,} vertices created, {sol.expanded:,} expanded, {sol.solves} solves"
                + (", the budget spent" if sol.budget_spent else ""))
        common = dict(vertices=sol.explored, work=sol.explored, build_seconds=seconds)
        if sol.game is not None:
            common.update(game=sol.game, edges=sol.game.game.n_edges)
        if sol.winnable is None:
            refusal = (TimeRefused(self.name, budget.time_limit) if sol.timed_out
                       else WorkRefused(self.name, sol.explored, max_vertices, "vertices"))
            return self.unknown(refusal,
                                steps_lower=sol.steps_lower, solve_seconds=0.0,
                                reason=f"{self.name}: no verdict within the "
                                       f"{'time limit asked for' if sol.timed_out else 'budget'} ({size})", **common)
        if sol.winnable is False:
            return self.result(Status.NOT_WINNABLE, env_script=ExploredScript(sol.game, sol.environment_strategy, rule),
                               reason=f"the game explored on the fly ({size}): the environment keeps the robot "
                                      "from the goal", solve_seconds=0.0, **common)
        upper, lower = sol.steps_upper, sol.steps_lower
        tail = phases.tail_change_time
        note = ""
        if tail is not None and upper >= tail:
            # the merged tail of the paper's schedule: the win is real, its steps under the merged periods are not
            upper, note = None, f"; the win needs changes of the schedule's merged tail (after step {tail})"
        if not rule.exact:
            lower = None
            note += "; its face over-approximates the case, so the steps are an upper bound"
        exact = upper is not None and lower is not None and upper == lower
        reason = (f"the game explored on the fly ({size}): " +
                  (f"exactly {upper} moves" if exact else
                   f"between {lower if lower is not None else '?'} and {upper if upper is not None else '?'} moves")
                  + note)
        return self.result(Status.WINNABLE, steps_lower=lower, steps_upper=upper,
                           strategy=ExploredStrategy(sol.game, sol.planner_strategy), observe=_observer(rule),
                           reason=reason, solve_seconds=0.0, **common)


register_method(OnTheFlyMethod)

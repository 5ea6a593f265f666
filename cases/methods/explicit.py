"""The explicit method: the game the simulator really plays, explored from the start, solved exactly.

The case kind gives its rule (:meth:`cases.CaseKind.explicit_rule`: the
simulator's own for the built-in kinds, the game face for the others);
:func:`abstraction.explore_game` builds every vertex reachable from the
initial one, with the schedule's phase in the state (both schedules) and
the covered path where the rule reads it; :func:`solvers.minimax_moves`
gives the minimax number of agent moves with a strategy that achieves it,
:func:`solvers.solve_reachability` the environment's counter-strategy.

What it proves: with a real rule, the verdict and the minimax exactly;
with a face that over-approximates, a win with an upper bound (the face's
environment is stronger), and an environment win only when its play
replays as real.  Its work is counted in vertices (:attr:`Budget.max_work`);
its memory is checked as the exploration grows.  A vertex counts
:data:`VERTEX_WORK` work units of the budget (about the cost of a few
breadth-first-search steps elsewhere), so the default budget explores up
to five million vertices.
"""

from __future__ import annotations

import time

import numpy as np

from abstraction import InputError
from abstraction.exploration import (
    ExplorationBudgetExceeded, ExplorationTimeExceeded, ExploredStrategy, explore_game, exploration_bytes,
)
from abstraction.phases import build_phases
from cases.methods.protocol import (
    Budget, MemoryRefused, MethodResult, Proves, ShapeRefused, SolvingMethod, Status, TimeRefused, WorkRefused,
)
from cases.methods.registry import register_method
from cases.replay import ExploredScript
from solvers import minimax_moves, solve_reachability

__all__ = ["ExplicitMethod", "explicit_rule_of", "rule_refusal", "phase_cap", "VERTEX_WORK"]

#: The paper schedule's extra period types tried when a value reaches the merged tail (rare: user kinds).
_MAX_EXTRA_TYPES = 3
#: Work units one explored vertex costs of a budget.
VERTEX_WORK = 4


def explicit_rule_of(model):
    """The model's explicit rule, built once per model (:meth:`cases.CaseKind.explicit_rule`).

    Parameters
    ----------
    model : CaseModel
        The world and case.

    Returns
    -------
    object
        The rule.
    """
    return model.cached("explicit-rule", lambda: model.rules.explicit_rule(model))


def rule_refusal(method: str, model, needs: str = "a finite rule") -> ShapeRefused | None:
    """Why ``method`` cannot run on ``model``: its explicit rule cannot be built (None when it can).

    Parameters
    ----------
    method : str
        The method's name.
    model : CaseModel
        The world and case.
    needs : str
        What the method needs, for the message.

    Returns
    -------
    ShapeRefused or None
    """
    try:
        explicit_rule_of(model)
    except (InputError, NotImplementedError) as exc:
        return ShapeRefused(method, needs=f"{needs} ({exc})")
    return None


def phase_cap(model, rule) -> int:
    """The longest walk that can matter within a period (:mod:`abstraction.phases`).

    Every distance is below the free cells' count; every set of cells a
    walk can cover within its component is covered by a walk of at most
    twice that (a depth-first tour), which matters when the rule reads the
    covered path.

    Parameters
    ----------
    model : CaseModel
        The world and case.
    rule : object
        Its explicit rule.

    Returns
    -------
    int
    """
    n_free = int((~model.world.static_blocked).sum())
    return n_free * (2 if rule.covered_cells is not None else 1) + 1


class ExplicitMethod(SolvingMethod):
    """The explicit game (module docstring)."""

    name = "explicit"
    description = "the game under the kind's own rule, explored from the start, schedule in the state (exact)"
    proves = Proves(frozenset({"winnable", "not winnable"}), "exact")
    work_unit = "vertices"

    def applies(self, model) -> ShapeRefused | None:
        # A kind whose rule can be built (finitely many states from each).
        return rule_refusal(self.name, model)

    def solve(self, model, budget: Budget) -> MethodResult:
        # Explore, solve; the counterexample is replayed by the driver.
        t0 = time.perf_counter()
        world, spec = model.world, model.spec
        rule = explicit_rule_of(model)
        cap = phase_cap(model, rule)
        base = build_phases(spec.period, spec.schedule, cap)
        max_vertices = max(1, budget.max_work // VERTEX_WORK)
        at_least = _vertex_lower_bound(rule, world, base)
        if at_least > max_vertices:
            return self.unknown(WorkRefused(self.name, at_least, max_vertices, "vertices"),
                                reason=f"{self.name}: the explicit game has at least {at_least:,} vertices, over the "
                                       f"budget of {max_vertices:,}")
        game = mm = None
        deadline = None if budget.time_limit is None else t0 + budget.time_limit
        for extra in range(_MAX_EXTRA_TYPES + 1):
            phases = base if extra == 0 else build_phases(spec.period, spec.schedule, cap,
                                                          min_types=len(base.lengths) + extra)
            try:
                game = explore_game(rule, world.grid, world.static_blocked, world.start_cell, world.goal_cell,
                                    phases, max_states=max_vertices, max_bytes=budget.max_bytes,
                                    seconds=None if deadline is None else max(0.0, deadline - time.perf_counter()))
            except ExplorationTimeExceeded as exc:
                return self.unknown(TimeRefused(self.name, budget.time_limit), solve_seconds=time.perf_counter() - t0,
                                    work=exc.explored)
            except ExplorationBudgetExceeded as exc:
                width = 1 + rule.n_words
                over_memory = exploration_bytes(exc.explored, 0, width) > budget.max_bytes
                refusal = (MemoryRefused(self.name, exploration_bytes(exc.explored, 0, width), budget.max_bytes,
                                         f"the {exc.explored:,} vertices explored so far")
                           if over_memory else WorkRefused(self.name, exc.explored, max_vertices, "vertices"))
                return self.unknown(refusal, solve_seconds=time.perf_counter() - t0, work=exc.explored)
            mm = minimax_moves(game.game, game.target, 0, cost=game.cost)
            value = int(mm.value[game.initial])
            tail = phases.tail_change_time
            if value < 0 or tail is None or value < tail:
                break
        t1 = time.perf_counter()
        value = int(mm.value[game.initial])
        common = dict(game=game, vertices=game.n_vertices, edges=game.game.n_edges, build_seconds=t1 - t0,
                      work=game.n_vertices)
        if value >= 0:
            tail = game.phases.tail_change_time
            exact = rule.exact and (tail is None or value < tail)
            reason = (f"the explicit game: {game.n_vertices:,} vertices, {game.game.n_edges:,} edges"
                      + ("" if rule.exact else "; its face over-approximates the case, so the steps are an upper "
                                                "bound")
                      + ("" if tail is None or value < tail else
                         f"; the win needs changes of the schedule's merged tail (after step {tail}), so the steps "
                         "are a lower bound"))
            upper = value if (tail is None or value < tail) else None
            lower = value if exact or (tail is not None and value >= tail) else None
            return self.result(Status.WINNABLE, steps_lower=lower, steps_upper=upper,
                               strategy=ExploredStrategy(game, mm.strategy), observe=_observer(rule),
                               reason=reason, solve_seconds=time.perf_counter() - t1, **common)
        solution = solve_reachability(game.game, game.target, player=0)
        return self.result(Status.NOT_WINNABLE, env_script=ExploredScript(game, solution.strategy[1], rule),
                           reason=f"the explicit game ({game.n_vertices:,} vertices): the environment keeps the robot "
                                  "from the goal", solve_seconds=time.perf_counter() - t1, **common)


def _vertex_lower_bound(rule, world, phases) -> int:
    """What the rule says its game has at least (1 when it says nothing)."""
    bound = getattr(rule, "vertex_lower_bound", None)
    return 1 if bound is None else int(bound(world, phases))


def _observer(rule):
    """``observe(model, state, history) -> (words, settled, covered)`` for :class:`abstraction.ExploredStrategy`."""

    def observe(model, state, history):
        words = np.asarray(rule.encode(state), dtype=np.uint64)
        settled = bool(rule.settled(words[None, :])[0])
        covered = np.zeros(model.grid.n_cells, dtype=bool)
        covered[np.asarray(list(history), dtype=np.int64)] = True
        return words, settled, covered

    return observe


register_method(ExplicitMethod)


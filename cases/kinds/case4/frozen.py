"""Case 4's ``frozen-movers``: the exact game with some movers held where they start; a trap there is a real trap.

A mover may always stay where it is (the simulator keeps it in place when
its draws break the rules), so an environment whose movers of a subset
never move plays only moves of the real case.  If that weaker environment
keeps the robot from the goal, the real one does: the verdict is *not
winnable*, with the weaker environment's strategy as the counterexample
(replayed by the driver under the simulator's rule, like every loss).

Each restricted game is the explicit game of :class:`MoverRule` on the
movers' exact lattices, the held ones reduced to their initial position,
so the covered path is tracked exactly, but only on the cells the moving
movers can take: far fewer states than the whole game.  It is solved on
the fly (:func:`abstraction.local_solving.solve_on_the_fly`).  The subsets
are tried smallest first (one mover moving, the others held; then two;
...; never all, which is the whole game of ``explicit`` and
``on-the-fly``), each with an equal share of a quarter of the vertex
budget (:data:`SHARE_OF_BUDGET`).

A robot win in a restricted game proves nothing (the held movers could
have moved), so this method proves losses only.  On paper-2d with both
movers as fast as the robot, either mover alone traps the robot (95,209
and 191,555 vertices, about a second), where the bit game's proof, which
keeps the movers off every cell the robot could stand on while trapped,
finds nothing.
"""

from __future__ import annotations

import dataclasses
import itertools
import time

import numpy as np

from abstraction.local_solving import solve_on_the_fly
from abstraction.phases import build_phases
from cases.kinds.case4.lattice import MoverLattice, MoverRule
from cases.kinds.case4.rules import Case4
from cases.methods.explicit import VERTEX_WORK, explicit_rule_of, phase_cap, rule_refusal
from cases.methods.protocol import (
    Budget, MethodResult, NoCertificate, Proves, ShapeRefused, SolvingMethod, Status, TimeRefused, WorkRefused,
)
from cases.methods.registry import register_method
from cases.replay import ExploredScript

__all__ = ["FrozenMovers", "held_lattice", "SHARE_OF_BUDGET"]

#: The method spends at most this fraction (1 / it) of the vertex budget, over all its subsets: a fast path, not
#: the whole game (``on-the-fly`` after it has the full budget).
SHARE_OF_BUDGET = 4


def held_lattice(lattice: MoverLattice) -> MoverLattice:
    """The mover held at its initial position: that position only, its one move staying.

    Parameters
    ----------
    lattice : MoverLattice
        The mover's exact positions.

    Returns
    -------
    MoverLattice
        The same positions (ids unchanged), every other one disallowed and without moves.

    Examples
    --------
    >>> from abstraction import Grid
    >>> from cases.kinds.case4.lattice import mover_lattice
    >>> lat = mover_lattice(Grid([[0, 1.6], [0, 0.4]], 0.2), np.array([[0.0, 0.4], [0.0, 0.4]]),
    ...                     np.array([[0.0, 1.6], [0.0, 0.4]]), np.array([0.4, 0.0]), np.zeros(4, bool), 3)
    >>> held = held_lattice(lat)
    >>> int(held.allowed.sum()), held.succ_indices.tolist() == [lat.initial]
    (1, True)
    """
    n = lattice.n_positions
    allowed = np.zeros(n, dtype=bool)
    allowed[lattice.initial] = True
    indptr = np.zeros(n + 1, dtype=lattice.succ_indptr.dtype)
    indptr[lattice.initial + 1 :] = 1
    indices = np.array([lattice.initial], dtype=lattice.succ_indices.dtype)
    return dataclasses.replace(lattice, allowed=allowed, succ_indptr=indptr, succ_indices=indices)


class FrozenMovers(SolvingMethod):
    """Case 4 with two or more movers: a subset moving, the others held (module docstring)."""

    name = "frozen-movers"
    description = ("case 4, two or more movers: the exact game with some movers held at their start, solved on the "
                   "fly; a trap there is real (losses only)")
    proves = Proves(frozenset({"not winnable"}), "bounds")
    work_unit = "vertices"

    def applies(self, model):
        # Case 4 with at least two movers, whose exact lattices can be built.
        if not isinstance(model.rules, Case4):
            return ShapeRefused(self.name, needs="case 4's movers")
        if len(model.spec.movers) < 2:
            return ShapeRefused(self.name, needs="two or more movers (with one, holding it is the static world)")
        return rule_refusal(self.name, model, "the movers' exact positions")

    def solve(self, model, budget: Budget) -> MethodResult:
        # Smallest subsets first, an equal share of the budget each; the first trap is the answer.
        t0 = time.perf_counter()
        world, spec = model.world, model.spec
        rule = explicit_rule_of(model)
        k = len(rule.lattices)
        subsets = [s for size in range(1, k) for s in itertools.combinations(range(k), size)]
        total = max(1, budget.max_work // VERTEX_WORK // SHARE_OF_BUDGET)
        share = max(1, total // len(subsets))
        spent, ran_out = 0, []
        deadline = None if budget.time_limit is None else t0 + budget.time_limit
        for moving in subsets:
            left = None if deadline is None else deadline - time.perf_counter()
            if left is not None and left <= 0:
                return self.unknown(TimeRefused(self.name, budget.time_limit), build_seconds=time.perf_counter() - t0,
                                    work=spent)
            lattices = [lat if i in moving else held_lattice(lat) for i, lat in enumerate(rule.lattices)]
            restricted = MoverRule(world.grid.n_cells, lattices).bind(model.rules, model)
            phases = build_phases(spec.period, spec.schedule, phase_cap(model, restricted))
            sol = solve_on_the_fly(restricted, world.grid, world.static_blocked, world.start_cell,
                                   world.goal_cell, phases, max_states=share, max_bytes=budget.max_bytes,
                                   seconds=left)
            spent += sol.explored
            if sol.winnable is False:
                held = sorted(set(range(k)) - set(moving))
                who = (f"mover{'s' if len(moving) > 1 else ''} {', '.join(map(str, moving))}, with "
                       f"mover{'s' if len(held) > 1 else ''} {', '.join(map(str, held))} held at the start,")
                return self.result(Status.NOT_WINNABLE,
                                   env_script=ExploredScript(sol.game, sol.environment_strategy, restricted),
                                   reason=f"{who} keep the robot from the goal in the exact game "
                                          f"({sol.explored:,} vertices, the covered path tracked exactly)",
                                   game=sol.game, vertices=sol.explored, edges=sol.game.game.n_edges,
                                   build_seconds=time.perf_counter() - t0, work=spent)
            if sol.timed_out:
                return self.unknown(TimeRefused(self.name, budget.time_limit), build_seconds=time.perf_counter() - t0,
                                    work=spent)
            if sol.budget_spent:
                ran_out.append(moving)
        seconds = time.perf_counter() - t0
        if ran_out:
            return self.unknown(WorkRefused(self.name, spent, total, "vertices"), build_seconds=seconds, work=spent,
                                reason=f"{self.name}: no subset of the movers traps the robot within its share of "
                                       f"the budget ({share:,} vertices each; {len(ran_out)} of {len(subsets)} "
                                       "subsets ran out)")
        return self.unknown(NoCertificate(self.name, "the robot wins against every proper subset of the movers "
                                                     "(the others held), which proves nothing"),
                            build_seconds=seconds, work=spent)


register_method(FrozenMovers)

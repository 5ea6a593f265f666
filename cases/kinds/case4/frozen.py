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

__all__ = ["FrozenMovers", "held_lattice", "first_trap", "movers_text", "exact_movers_refusal", "SHARE_OF_BUDGET"]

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
        return exact_movers_refusal(self.name, model, 2, "with one, holding it is the static world")

    def solve(self, model, budget: Budget) -> MethodResult:
        # Smallest subsets first, an equal share of the budget each; the first trap is the answer.
        rule = explicit_rule_of(model)
        k = len(rule.lattices)

        def restrict(moving: tuple[int, ...]) -> MoverRule:
            lattices = [lat if i in moving else held_lattice(lat) for i, lat in enumerate(rule.lattices)]
            return MoverRule(model.world.grid.n_cells, lattices).bind(model.rules, model)

        def describe(moving: tuple[int, ...]) -> str:
            held = sorted(set(range(k)) - set(moving))
            return f"{movers_text(moving)}, with {movers_text(held)} held at the start,"

        subsets = [s for size in range(1, k) for s in itertools.combinations(range(k), size)]
        return first_trap(self, model, budget, subsets, restrict, describe, sets="subset of the movers",
                          nothing="the robot wins against every proper subset of the movers (the others held), "
                                  "which proves nothing")


def exact_movers_refusal(name: str, model, min_movers: int = 1, fewer: str = "") -> ShapeRefused | None:
    """Why a method on the movers' exact lattices does not apply: not case 4, too few movers, or no lattice.

    Parameters
    ----------
    name : str
        The method.
    model : CaseModel
        The world and case.
    min_movers : {1, 2}
        The fewest movers it needs.
    fewer : str
        Why fewer would not do (for the message).

    Returns
    -------
    ShapeRefused or None
    """
    if not isinstance(model.rules, Case4):
        return ShapeRefused(name, needs="case 4's movers")
    if len(model.spec.movers) < min_movers:
        return ShapeRefused(name, needs=f"two or more movers ({fewer})")
    return rule_refusal(name, model, "the movers' exact positions")


def movers_text(ids) -> str:
    """Movers for a reason: ``mover 1`` or ``movers 0, 2``.

    Parameters
    ----------
    ids : iterable of int
        Movers.

    Returns
    -------
    str

    Examples
    --------
    >>> movers_text([1]), movers_text([0, 2])
    ('mover 1', 'movers 0, 2')
    """
    ids = list(ids)
    return f"mover{'s' if len(ids) > 1 else ''} {', '.join(map(str, ids))}"


def first_trap(method: SolvingMethod, model, budget: Budget, subsets, restrict, describe, *, sets: str,
               nothing: str) -> MethodResult:
    """The first restricted game, in order, that traps the robot, each solved on the fly within an equal share.

    The share is of 1 / :data:`SHARE_OF_BUDGET` of the vertex budget; a
    time limit asked for is shared the same way (what is left of it).

    Parameters
    ----------
    method : SolvingMethod
        Who answers (``frozen-movers``, ``chasing-movers``).
    model : CaseModel
        The world and case.
    budget : Budget
        The method's budget.
    subsets : list of tuple of int
        The sets of movers, in the order tried.
    restrict : callable
        ``restrict(subset) -> MoverRule``: the weaker environment's rule (its moves are real moves).
    describe : callable
        ``describe(subset) -> str``: who traps the robot, for the reason.
    sets : str
        What a subset is, for the reason when every one ran out.
    nothing : str
        The reason when the robot wins every restricted game.

    Returns
    -------
    MethodResult
        Not winnable (the restricted environment's strategy as the script,
        replayed by the driver), or unknown with the typed reason.
    """
    t0 = time.perf_counter()
    world, spec = model.world, model.spec
    total = max(1, budget.max_work // VERTEX_WORK // SHARE_OF_BUDGET)
    share = max(1, total // max(1, len(subsets)))
    spent, ran_out = 0, 0
    deadline = None if budget.time_limit is None else t0 + budget.time_limit
    for subset in subsets:
        left = None if deadline is None else deadline - time.perf_counter()
        if left is not None and left <= 0:
            return method.unknown(TimeRefused(method.name, budget.time_limit), build_seconds=time.perf_counter() - t0,
                                  work=spent)
        restricted = restrict(subset)
        phases = build_phases(spec.period, spec.schedule, phase_cap(model, restricted))
        sol = solve_on_the_fly(restricted, world.grid, world.static_blocked, world.start_cell, world.goal_cell,
                               phases, max_states=share, max_bytes=budget.max_bytes, seconds=left)
        spent += sol.explored
        if sol.winnable is False:
            return method.result(Status.NOT_WINNABLE,
                                 env_script=ExploredScript(sol.game, sol.environment_strategy, restricted),
                                 reason=f"{describe(subset)} keep the robot from the goal in the exact game "
                                        f"({sol.explored:,} vertices, the covered path tracked exactly)",
                                 game=sol.game, vertices=sol.explored, edges=sol.game.game.n_edges,
                                 build_seconds=time.perf_counter() - t0, work=spent)
        if sol.timed_out:
            return method.unknown(TimeRefused(method.name, budget.time_limit), build_seconds=time.perf_counter() - t0,
                                  work=spent)
        ran_out += bool(sol.budget_spent)
    seconds = time.perf_counter() - t0
    if ran_out:
        return method.unknown(WorkRefused(method.name, spent, total, "vertices"), build_seconds=seconds, work=spent,
                              reason=f"{method.name}: no {sets} traps the robot within its share of the budget "
                                     f"({share:,} vertices each; {ran_out} of {len(subsets)} ran out)")
    return method.unknown(NoCertificate(method.name, nothing), build_seconds=seconds, work=spent)


register_method(FrozenMovers)

"""Case 4's ``fenced-movers``: movers the robot can keep clear of are fenced off, and the rest decided.

A mover that can never reach a cell the robot uses cannot hinder it.  For
a set D of movers, the *fence* is every cell a box of theirs can take at a
position reachable from its start in its exact lattice (what the real rule
allows, the covered path ignored: a superset).  The reduced case keeps
the other movers, unchanged, and makes the fence static for the robot (a
:class:`FencedWorld`).  A robot win there is a real win:

* the robot never enters or sweeps a fence cell, so no box of D ever
  stands where it moves (D's moves change nothing it sees);
* the other movers' moves are the real ones: the fence may not overlap
  their regions (then their exact lattices are the same in both worlds),
  and the movers of D, being absent, take no cell from them (the real
  environment is, if anything, weaker);
* the strategy is the reduced case's, played with the fence added to what
  it sees as blocked and D's boxes removed from what it observes
  (:class:`FencedStrategy`, :class:`FencedObservation`).

Its upper bound is the reduced case's (a strategy of the reduced case
guarantees it); its lower bound is the static shortest path of the real
world (the reduced one's is longer, not a bound of the real minimax).  A
reduced loss proves nothing (the fence walls the robot in), so this method
proves wins only.

The sets tried are the proper nonempty subsets of the movers whose fence
keeps off the start, the goal and the other movers' regions and leaves a
static path, at most :data:`MAX_SETS` of them, the shortest fenced path
first (then the larger set).  Each reduced case is decided by the kind's
methods that prove wins (this one excluded), within an equal share of a
quarter of the work budget (:data:`SHARE_OF_BUDGET`).  On paper-3d-b with
a third mover in the corner over the start (x in [1, 4], y in [0, 3],
z in [6, 10]), the robot goes below it and ``joint-routes`` decides the
other two.
"""

from __future__ import annotations

import dataclasses
import itertools
import time
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import breadth_first_order

from abstraction import GameTooLargeError, grid_distances
from abstraction.strategy import StrategyView
from cases.env_state import EnvState
from cases.kinds.case4.frozen import SHARE_OF_BUDGET, exact_movers_refusal
from cases.kinds.case4.lattice import MoverLattice
from cases.methods.explicit import explicit_rule_of
from cases.methods.protocol import (
    Budget, MethodRefusedError, MethodResult, NoCertificate, Proves, SolvingMethod, Status, TimeRefused,
)
from cases.methods.registry import get_method, register_method
from cases.world import World

__all__ = ["FencedMovers", "FencedWorld", "FencedStrategy", "FencedObservation", "mover_reach", "MAX_SETS"]

#: At most this many sets of movers are fenced off and decided.
MAX_SETS = 3
#: What :meth:`FencedMovers._decide` returns past the time limit asked for.
_TIMED_OUT = object()


def mover_reach(lattice: MoverLattice, n_cells: int) -> np.ndarray:
    """bool[n_cells]: every cell the mover's box can take at a position reachable from its start.

    Parameters
    ----------
    lattice : MoverLattice
        The mover's exact positions.
    n_cells : int
        Cells of the grid.

    Returns
    -------
    bool[n_cells]

    Examples
    --------
    >>> from abstraction import Grid
    >>> from cases.kinds.case4.lattice import mover_lattice
    >>> lat = mover_lattice(Grid([[0, 1.6], [0, 0.4]], 0.2), np.array([[0.0, 0.4], [0.0, 0.4]]),
    ...                     np.array([[0.0, 1.2], [0.0, 0.4]]), np.array([0.4, 0.0]), np.zeros(4, bool), 3)
    >>> np.flatnonzero(mover_reach(lat, 4)).tolist()  # four cells of 0.4; the region covers the first three
    [0, 1, 2]
    """
    n = lattice.n_positions
    graph = csr_matrix((np.ones(lattice.succ_indices.shape[0], dtype=np.int8), lattice.succ_indices,
                        lattice.succ_indptr), shape=(n, n))
    positions = breadth_first_order(graph, lattice.initial, directed=True, return_predecessors=False)
    cells = lattice.cells[positions].reshape(-1)
    reach = np.zeros(n_cells, dtype=bool)
    reach[cells[cells >= 0]] = True
    return reach


@dataclass(frozen=True, eq=False)
class FencedWorld(World):
    """A world whose fence cells are static obstacles too (for the robot of a reduced case).

    Attributes
    ----------
    fence : bool[n_cells]
        The cells added to the static obstacles.
    """

    fence: np.ndarray = field(default=None, repr=False)

    @cached_property
    def static_blocked(self) -> np.ndarray:
        """bool[n_cells]: the static obstacles' cells and the fence."""
        mask = self.grid.blocked_by_boxes(self.obstacles) | np.asarray(self.fence, dtype=bool)
        mask.flags.writeable = False
        return mask


@dataclass(frozen=True, eq=False)
class FencedObservation:
    """The reduced case's observation hook, read off the real simulator's state (the fenced movers dropped).

    Attributes
    ----------
    inner : callable
        The reduced result's ``observe``.
    model : CaseModel
        The reduced case.
    kept : int64[k]
        The movers the reduced case keeps, in order.
    """

    inner: object
    model: object
    kept: np.ndarray

    def __call__(self, model, state: EnvState, history):
        """The reduced observation of ``state``.

        Parameters
        ----------
        model : CaseModel
            The real case (unused: the reduced one is read).
        state : EnvState
            The real simulator's state.
        history : sequence of int
            The robot's cells so far.

        Returns
        -------
        object
        """
        reduced = EnvState(state.cells, np.asarray(state.movers)[self.kept], state.changes)
        return self.inner(self.model, reduced, history)


@dataclass(frozen=True, eq=False)
class FencedStrategy:
    """The reduced case's strategy, shown the fence as blocked.

    Attributes
    ----------
    inner : Strategy
        The reduced case's strategy.
    fence : bool[n_cells]
        The fenced-off cells.
    """

    inner: object
    fence: np.ndarray = field(repr=False)

    def new_run(self) -> "_FencedRun":
        """A fresh run of the reduced strategy.

        Returns
        -------
        StrategyRun
        """
        return _FencedRun(self.inner.new_run(), self.fence)


@dataclass(eq=False)
class _FencedRun:
    run: object
    fence: np.ndarray

    def plan(self, view: StrategyView) -> np.ndarray | None:
        return self.run.plan(dataclasses.replace(view, blocked=np.asarray(view.blocked, dtype=bool) | self.fence))


class FencedMovers(SolvingMethod):
    """Case 4 with two or more movers: fence some off, decide the rest (module docstring)."""

    name = "fenced-movers"
    description = ("case 4, two or more movers: the cells some movers can ever take made static for the robot, "
                   "the others' case decided by the kind's methods; a win there is real (wins only)")
    proves = Proves(frozenset({"winnable"}), "bounds")
    work_unit = "work units of its reduced cases' methods (a quarter of the budget, shared)"

    def applies(self, model):
        # Case 4 with at least two movers, whose exact lattices can be built.
        return exact_movers_refusal(self.name, model, 2, "fencing off the only one is outrun's route")

    def candidate_sets(self, model) -> list[tuple[tuple[int, ...], np.ndarray, int]]:
        """The sets of movers that can be fenced off, best first: ``(movers, fence, fenced static distance)``.

        Parameters
        ----------
        model : CaseModel
            The world and case.

        Returns
        -------
        list of (tuple of int, bool[n_cells], int)
        """
        world = model.world
        rule = explicit_rule_of(model)
        n = world.grid.n_cells
        k = len(rule.lattices)
        reach = [mover_reach(lat, n) for lat in rule.lattices]
        # the cells each mover's lattice may ever take (allowed positions): what the fence must keep off
        region = [_allowed_cells(lat, n) for lat in rule.lattices]
        found = []
        for size in range(1, k):
            for fenced in itertools.combinations(range(k), size):
                fence = np.logical_or.reduce([reach[i] for i in fenced])
                if fence[world.start_cell] or fence[world.goal_cell]:
                    continue
                if any((fence & region[j]).any() for j in range(k) if j not in fenced):
                    continue
                d = int(grid_distances(world.grid, world.static_blocked | fence, world.goal_cell)[world.start_cell])
                if d >= 0:
                    found.append((fenced, fence, d))
        found.sort(key=lambda item: (item[2], -len(item[0]), item[0]))
        return found[:MAX_SETS]

    def solve(self, model, budget: Budget) -> MethodResult:
        # Each candidate set fenced off in turn; the first reduced case a win-proving method decides is the answer.
        t0 = time.perf_counter()
        world, spec = model.world, model.spec
        sets = self.candidate_sets(model)
        if not sets:
            return self.unknown(NoCertificate(self.name, "no set of movers can be fenced off with a path left "
                                                         "around it"), solve_seconds=time.perf_counter() - t0)
        share = dataclasses.replace(budget, max_work=max(1, budget.max_work // SHARE_OF_BUDGET // len(sets)))
        deadline = None if budget.time_limit is None else t0 + budget.time_limit
        said = []
        for fenced, fence, _ in sets:
            kept = np.array([i for i in range(len(spec.movers)) if i not in fenced], dtype=np.int64)
            reduced_world = FencedWorld(world.name + " (fenced)", world.grid, world.start, world.goal,
                                        world.obstacles, fence=fence)
            reduced_spec = dataclasses.replace(spec, movers=tuple(spec.movers[i] for i in kept))
            from cases.models import build_case  # the models module imports the kinds: bound late

            reduced = build_case(reduced_world, reduced_spec)
            result = self._decide(reduced, share, deadline)
            if result is _TIMED_OUT:
                return self.unknown(TimeRefused(self.name, budget.time_limit), solve_seconds=time.perf_counter() - t0)
            if result is not None:
                who = f"mover{'s' if len(fenced) > 1 else ''} {', '.join(map(str, fenced))}"
                return self.result(Status.WINNABLE, steps_upper=result.steps_upper,
                                   strategy=FencedStrategy(result.strategy, fence),
                                   observe=None if result.observe is None else
                                   FencedObservation(result.observe, reduced, kept),
                                   reason=f"{who} fenced off (the robot keeps clear of the {int(fence.sum()):,} cells "
                                          f"{'they' if len(fenced) > 1 else 'it'} can ever take), {result.method} "
                                          f"wins the rest: {result.reason}",
                                   solve_seconds=time.perf_counter() - t0, work=result.work)
            said.append(f"mover{'s' if len(fenced) > 1 else ''} {', '.join(map(str, fenced))}")
        return self.unknown(NoCertificate(self.name, f"no win once {' or '.join(said)} {'is' if len(said) == 1 and len(sets[0][0]) == 1 else 'are'} fenced off"),
                            solve_seconds=time.perf_counter() - t0)

    def _decide(self, reduced, budget: Budget, deadline: float | None):
        """The reduced case's first win by the kind's win-proving methods (with a playable strategy), or None.

        Each method gets what is left of the time limit, when one was asked
        for; past it, :data:`_TIMED_OUT`.
        """
        from cases.methods.driver import solve_with_methods

        kind = reduced.rules
        for name in kind.methods:
            method = get_method(name)
            if name == self.name or "winnable" not in method.proves.verdicts:
                continue
            if deadline is not None:
                left = deadline - time.perf_counter()
                if left <= 0:
                    return _TIMED_OUT
                budget = dataclasses.replace(budget, time_limit=left)
            try:
                result = solve_with_methods(kind, reduced, name, budget)
            except (MethodRefusedError, GameTooLargeError):
                continue
            if result.status is Status.WINNABLE and result.strategy is not None:
                return result
        return None


def _allowed_cells(lattice: MoverLattice, n_cells: int) -> np.ndarray:
    """bool[n_cells]: every cell some allowed position of the mover's box takes (what a fence must keep off)."""
    cells = lattice.cells[lattice.allowed].reshape(-1)
    mask = np.zeros(n_cells, dtype=bool)
    mask[cells[cells >= 0]] = True
    return mask


register_method(FencedMovers)

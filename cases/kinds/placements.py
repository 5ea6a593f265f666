"""Shared rules of the cases whose obstacles *appear* (1, 2a, 2b, 3).

Simulator: at a change, ``size`` cells are drawn uniformly without
replacement from the candidates that :meth:`AppearingKind.appearing`
names (never the start, the goal, a static cell or the agent's cell).
Game face: sets of cells (placements), enumerated once; the counting
helpers refuse a model before it is enumerated.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import time

import numpy as np

from abstraction import CellArena, EnvComponent, EnvModel, GameTooLargeError, InputError, check_box, grid_distances
from abstraction.grid_games.cell_strategies import WaitThenDescend
from abstraction.grid_games.interdiction import disjoint_walks, separating_cut
from abstraction.grid_games.connectivity import weakest_cut
from cases.env_state import EnvState
from cases.kinds.base import CaseKind, ReplayStep, box_inside
from cases.methods.protocol import MethodResult, Status, gib_text, memory_ceiling
from cases.methods.registry import get_method
from cases.spec import change_times
from cases.violations import IllegalPlacement, ObstaclesVanished, Violation, WrongCount

__all__ = ["AppearingKind", "PlacementScript", "count_subsets", "count_growth_moves", "MAX_ENV_STATES",
           "MAX_ENV_MOVES", "PLACEMENT_WORK"]

#: Walks :meth:`AppearingKind.never_cut` decomposes at most: all of them on the paper's worlds (125 on
#: paper-3d-a); on huge worlds fewer, for a looser but still sound bound and a bounded decomposition.
_MAX_WALKS = 4096
#: never-cut's most-vital searches (its early walks) get this fraction (1 / it) of the work budget: a fast path.
EARLY_WALK_SHARE = 20

#: Work units one placement evaluation (a breadth-first search of the grid) costs of a budget.
PLACEMENT_WORK = 1000

#: Refuse environment models with more states than this (before enumerating).
MAX_ENV_STATES = 2_000_000
#: ... or with more environment moves than this (cases 2b and 3 enumerate them).
MAX_ENV_MOVES = 3_000_000


def count_subsets(n: int, k: int) -> int:
    """Number of subsets of an n-set with at most k elements.

    Parameters
    ----------
    n, k : int
        The set's size and the subset's.

    Returns
    -------
    int

    Examples
    --------
    >>> count_subsets(4, 2)        # 1 + 4 + 6
    11
    """
    return sum(math.comb(n, j) for j in range(min(n, k) + 1))


def count_growth_moves(n: int, per_change: int, cap: int) -> int:
    """Moves of an accumulating environment, counted without enumerating.

    From each set of j <= cap cells, every way to add up to
    min(per_change, cap - j) of the other n - j.

    Parameters
    ----------
    n : int
        Cells where obstacles may appear.
    per_change : int
        ``count``.
    cap : int
        ``max_total``.

    Returns
    -------
    int

    Examples
    --------
    >>> count_growth_moves(2, 1, 2)     # {}: 3 moves, {a}, {b}: 2 each, {a, b}: 1
    8
    """
    return sum(math.comb(n, j) * sum(math.comb(n - j, i) for i in range(min(per_change, cap - j, n - j) + 1))
               for j in range(min(n, cap) + 1))


def too_many_states(n_states: int, what: str, hint: str) -> None:
    """Refuse an environment with more than :data:`MAX_ENV_STATES` states."""
    if n_states > MAX_ENV_STATES:
        raise GameTooLargeError(f"{what} gives {n_states:,} environment states (limit {MAX_ENV_STATES:,}); {hint}")


def face_fits(n_sets: int, n_cells: int, what: str, hint: str) -> None:
    """Refuse a face whose occupancy rows (a footprint and a core per set, dense) pass the memory ceiling.

    The face is built once per model, when a method first asks for it, so
    its ceiling is that of the running methods' budget
    (:func:`cases.methods.protocol.memory_ceiling`; a paper world in 3D has
    15,625 cells: 830,117 sets of two cells would need 24 GiB).
    """
    need = 2 * int(n_sets) * int(n_cells)
    ceiling = memory_ceiling()
    if need > ceiling:
        raise GameTooLargeError(f"{what} gives {n_sets:,} sets whose footprints over {n_cells:,} cells need "
                                f"{gib_text(need)} (the memory ceiling is {gib_text(ceiling)}); "
                                f"{hint}")


def subsets(cells: np.ndarray, max_size: int) -> list[tuple[int, ...]]:
    """Every subset of ``cells`` with at most ``max_size`` elements, by size, then lexicographically."""
    out: list[tuple[int, ...]] = []
    for size in range(min(max_size, cells.shape[0]) + 1):
        out.extend(itertools.combinations(cells.tolist(), size))
    return out


def set_component(name: str, sets: list[tuple[int, ...]], n_cells: int, succ: list[list[int]] | None,
                  memoryless: bool, labels: list | None = None) -> EnvComponent:
    """An environment component whose values are sets of cells.

    ``succ`` lists each value's successors (``memoryless``: every value may
    move to every set, and ``succ`` is ignored).  Refused before the
    allocation when its rows pass the memory ceiling (:func:`face_fits`).
    """
    face_fits(len(sets), n_cells, f"the face {name!r}", "use a smaller region, a lower count or a coarser h")
    occ = np.zeros((len(sets), n_cells), dtype=bool)
    rows = np.repeat(np.arange(len(sets)), [len(s) for s in sets])
    cols = np.fromiter(itertools.chain.from_iterable(sets), dtype=np.int64, count=rows.shape[0])
    occ[rows, cols] = True
    if memoryless:
        indptr = np.array([0, len(sets)] + [len(sets)] * (len(sets) - 1), dtype=np.int64)
        indices = np.arange(len(sets), dtype=np.int64)
    else:
        indptr = np.concatenate([[0], np.cumsum([len(x) for x in succ])]).astype(np.int64)
        indices = np.fromiter(itertools.chain.from_iterable(succ), dtype=np.int64, count=int(indptr[-1]))
    return EnvComponent(name=name, occupancy=occ, core=occ.copy(), succ_indptr=indptr, succ_indices=indices,
                        memoryless=memoryless, labels=sets if labels is None else labels)


class PlacementScript:
    """The environment's counter-strategy found by a structural solver.

    ``placement(cell, changes)`` names the cells the environment wants at
    the next change, the agent standing in ``cell`` after ``changes``
    changes.  The replay (:func:`otg_games.verdicts.counterexample.replay_script`)
    checks them against the simulator's rule and adds arbitrary further
    candidates up to the exact number the rule draws: more obstacles never
    help the robot.

    Parameters
    ----------
    choose : callable
        ``choose(cell, changes) -> iterable of int``.
    holds_after : int, optional
        From this many changes on, the script places the same cells at
        every change (a robot cut off then stays cut off).

    Examples
    --------
    >>> PlacementScript(lambda cell, changes: [cell + 1]).placement(3, 0)
    [4]
    """

    def __init__(self, choose, holds_after: int | None = None) -> None:
        self._choose = choose
        self.holds_after = holds_after

    def choose(self, cell: int, state: EnvState, covered) -> list[int]:
        """What the script wants at the next change (:func:`cases.replay.replay_script` asks this).

        Parameters
        ----------
        cell : int
            The robot's cell.
        state : EnvState
            The state before the change.
        covered : sequence of int
            The covered path.

        Returns
        -------
        list of int
        """
        return self.placement(cell, state.changes)

    def placement(self, cell: int, changes: int) -> list[int]:
        """The cells wanted at the next change (sorted).

        Parameters
        ----------
        cell : int
            A flat cell index.
        changes : int
            Changes made so far.

        Returns
        -------
        list of int
        """
        return sorted(int(c) for c in self._choose(int(cell), int(changes)))


def _comb(n: np.ndarray, k: np.ndarray) -> np.ndarray:
    """C(n, k) for arrays, through the distinct pairs (few: one per size of the kept set)."""
    n = np.asarray(n, dtype=np.int64)
    k = np.asarray(k, dtype=np.int64)
    keys, inverse = np.unique(n * (int(k.max(initial=0)) + 1) + k, return_inverse=True)
    width = int(k.max(initial=0)) + 1
    vals = np.array([math.comb(int(key // width), int(key % width)) for key in keys.tolist()], dtype=float)
    return vals[inverse.reshape(-1)]


def cells_of_state(env: EnvModel, state: int) -> set[int]:
    """The cells a placement state occupies."""
    return set(np.flatnonzero(env.occupancy([state])[0]).tolist())


class AppearingKind(CaseKind):
    """Obstacle cells appear at random (cases 1, 2a, 2b, 3); see the module docs.

    Class attributes
    ----------------
    uses_region : bool
        New cells appear inside R (else anywhere in X off the covered path).
    accumulates : bool
        Old cells stay (2b, 3); else they vanish at each change (1, 2a).
    changes_for_ever : bool
        A fresh placement at every change, for ever (2a); else the changes
        end (case 1 after one, 2b and 3 at the cap).
    """

    parameters = frozenset({"region", "count"})
    uses_region = True
    accumulates = False
    changes_for_ever = False

    def check_parameters(self, world, *, region, movers, prefix):
        # Validate R (required when the kind uses it, inside X).
        if not self.uses_region:
            return super().check_parameters(world, region=region, movers=movers, prefix=prefix)
        if region is None:
            raise InputError(f"{prefix}.region is required for case {self.name} (where obstacles appear)")
        region_arr = check_box(region, world.ndim, f"{prefix}.region")
        if not box_inside(region_arr, world.grid.bounds):
            raise InputError(f"{prefix}.region {region_arr.tolist()} is not inside X = {world.grid.bounds.tolist()}")
        return region_arr, ()

    def appearing(self, model, state: EnvState, history: np.ndarray) -> tuple[np.ndarray, int]:
        # Candidate cells of the next change and how many appear.
        history = np.asarray(history, dtype=np.int64).reshape(-1)
        forbidden = model.protected.copy()
        forbidden[history[-1]] = True  # never onto the agent
        size = model.spec.count
        if self.uses_region:
            forbidden |= ~model.region_cells
        else:
            forbidden[history] = True  # off the covered path
        if self.accumulates:
            forbidden[state.cells] = True
            size = min(size, max(0, model.spec.max_total - state.cells.shape[0]))
        candidates = np.flatnonzero(~forbidden)
        return candidates, min(size, int(candidates.shape[0]))

    def step(self, model, rng, state, history):
        # Draw the new cells uniformly without replacement (see :meth:`appearing`).
        candidates, size = self.appearing(model, state, history)
        new = rng.choice(candidates, size=size, replace=False).astype(np.int64) if size > 0 else np.zeros(0, np.int64)
        kept = state.cells if self.accumulates else state.cells[:0]
        return EnvState(np.sort(np.concatenate([kept, new])), state.movers, state.changes + 1)

    def scripted_step(self, model, state: EnvState, history, wanted) -> tuple[EnvState | None, Violation | None]:
        """The change the simulator's rule makes when the draw is ``wanted`` (a scripted environment).

        The cells must be candidates of :meth:`appearing` (the rule
        :meth:`step` samples from); further candidates are added, in cell
        order, up to the exact number the rule draws.

        Parameters
        ----------
        model : CaseModel
            The world and case.
        state : EnvState
            The state before the change.
        history : sequence of int
            Cells covered so far, the last the agent's.
        wanted : iterable of int
            The cells the script wants.

        Returns
        -------
        state : EnvState or None
            None when the rule cannot draw ``wanted``.
        violation : Violation or None
            Why not.
        """
        candidates, size = self.appearing(model, state, np.asarray(history, dtype=np.int64))
        wanted = sorted(set(int(c) for c in wanted))
        pool = set(candidates.tolist())
        outside = [c for c in wanted if c not in pool]
        if outside:
            return None, IllegalPlacement(state.changes + 1, tuple(outside), self._where())
        if len(wanted) > size:
            return None, WrongCount(state.changes + 1, size, len(wanted))
        extra = [c for c in candidates.tolist() if c not in set(wanted)][: size - len(wanted)]
        new = np.asarray(wanted + extra, dtype=np.int64)
        kept = state.cells if self.accumulates else state.cells[:0]
        return EnvState(np.sort(np.concatenate([kept, new])), state.movers, state.changes + 1), None

    def _where(self) -> str:
        """Where the rule puts new obstacles (for messages)."""
        return ("in the region" if self.uses_region else "off the covered path") + ", never on the agent, start or goal"

    def check_change(self, model, old, new, history, n_change):
        # The simulator's draw: old cells kept (or gone), exactly `size` new candidates of :meth:`appearing`.
        old_c = set(np.asarray(old.cells, dtype=np.int64).tolist())
        new_c = set(np.asarray(new.cells, dtype=np.int64).tolist())
        kept = old_c if self.accumulates else set()
        if not kept <= new_c:
            return ObstaclesVanished(n_change)
        added = new_c - kept
        candidates, size = self.appearing(model, old, np.asarray(list(history), dtype=np.int64))
        outside = added - set(candidates.tolist())
        if outside:
            return IllegalPlacement(n_change, tuple(sorted(outside)), self._where())
        if len(added) != size:
            return WrongCount(n_change, size, len(added))
        return None

    def explicit_rule(self, model):
        # The simulator's own draw on bit sets of placement cells (cases.kinds.placement_rule).
        from cases.kinds.placement_rule import PlacementRule

        spec = model.spec
        return PlacementRule(model.grid.n_cells, self.placement_cells(model), spec.count,
                             accumulates=self.accumulates, max_total=spec.max_total if self.accumulates else None,
                             once=not self.accumulates and not self.changes_for_ever,
                             off_covered=not self.uses_region).bind(self, model)

    #: Each successor of an environment vertex of the explicit rule is one set of new cells, all equally likely
    #: under the simulator's draw (``rng.choice(..., replace=False)``): the explicit game is the random model.
    uniform_explicit_draws = True

    def markov_reason(self, model) -> str:
        """"" where obstacles appear in R; case 3's candidates depend on the covered path.

        Parameters
        ----------
        model : CaseModel
            The world and case.

        Returns
        -------
        str
        """
        if self.uses_region:
            return ""
        return (f"{self.title}: its candidates depend on the whole covered path, which the game state does not "
                "keep: no finite Markov model (estimate it with otg sweep)")

    def robot_cells_at_changes(self, model, reachable: np.ndarray) -> np.ndarray:
        """Cells the robot may stand on when the obstacles change (a superset; here every reachable cell).

        Parameters
        ----------
        model : CaseModel
            The world and case.
        reachable : int64[k]
            The free cells joined to the goal in the static world.

        Returns
        -------
        int64[j]
        """
        return reachable

    def never_blocked(self, model) -> str:
        """Probability 1 when no placement can ever cut the robot off the goal (see :meth:`CaseKind.never_blocked`).

        At most ``most`` cells are obstacles at once (``count`` for 1 and
        2a; ``max_total`` for 2b and 3), all of them placement cells and
        never the robot's.  When no ``most`` placement cells cut any cell
        the robot may stand on off the goal
        (:func:`abstraction.grid_games.connectivity.weakest_cut`, exact), the robot
        always has a path, so the wavefront never waits and never gives up.

        * The changes end (1, 2b, 3): in the static world after the last one
          it follows a shortest path to the goal, surely.
        * Fresh placements for ever (2a): with at least ``2 count`` placement
          cells (and ``count + 1``, so every draw has ``count`` cells), two
          disjoint placements W1 and W2 can be drawn wherever the robot
          stands outside them.  Under W1 again and again the wavefront
          descends W1's labels to the goal without entering W1; from a cell
          of W1, W2 until it leaves W1.  So from every state of the finite
          chain the goal is reached with positive probability: probability 1.

        Parameters
        ----------
        model : CaseModel
            The world and case.

        Returns
        -------
        str
            The argument, or "" when a cut exists (or 2a has too few cells).
        """
        world, spec = model.world, model.spec
        to_goal = grid_distances(world.grid, world.static_blocked, world.goal_cell)
        if to_goal[world.start_cell] < 0:
            return ""
        cells = self.placement_cells(model)
        eligible = np.zeros(world.grid.n_cells, dtype=bool)
        eligible[cells] = True
        most = min(spec.max_total if self.accumulates else spec.count, int(cells.shape[0]))
        if self.changes_for_ever and most > 0 and cells.shape[0] < max(2 * spec.count, spec.count + 1):
            return ""
        sources = self.robot_cells_at_changes(model, np.flatnonzero(to_goal >= 0))
        cut = weakest_cut(world.grid, world.static_blocked, sources, world.goal_cell, eligible, stop_at=most)
        if cut.size is not None and cut.size <= most:
            return ""
        fewest = "none does" if cut.size is None else f"the fewest that do: {cut.size}"
        cells_where = f"{most} cell{'s' if most != 1 else ''} where obstacles may appear {'cut' if most != 1 else 'cuts'}"
        reason = (f"no {cells_where} any cell the robot can stand on at a change off the goal ({fewest}), so the "
                  "robot always has a path and never waits")
        if self.changes_for_ever and most > 0:
            return reason + (f"; every draw may be either of two disjoint placements (of {cells.shape[0]} cells), "
                             "under each of which the robot's descent reaches the goal, so from every state the goal "
                             "is reached with positive probability: with probability 1")
        return reason + (f"; {self.title}'s changes end, and in the static world after them the robot's shortest path "
                         "reaches the goal: surely, so with probability 1")

    def never_cut(self, model, budget=None) -> MethodResult | None:
        """Winnable when no ``max_total`` (case 1: ``count``) placeable cells can cut the start off the goal; else None.

        Then the robot waits at the start until some change j and walks the
        shortest path of the world as it stands then
        (:class:`abstraction.grid_games.cell_strategies.WaitThenDescend`):

        * after the change that reaches the cap nothing appears any more, so
          the walk always arrives;
        * an earlier change j serves as well when the walk is sure to end
          before the next change.

        While the robot waits at the start, the n_j cells placed by change
        j are any n_j placeable cells, so its walk is at most the longest
        shortest path they can force: before the cap, exactly the most vital
        cells' path (:meth:`abstraction.CellArena.most_vital`) when that
        search fits 1 / :data:`EARLY_WALK_SHARE` of the work budget
        (placements, counted), else the (n_j + 1)-th shortest of walks that share no
        placeable cell (:func:`abstraction.grid_games.interdiction.disjoint_walks`,
        Menger: one of them survives).  The bound is t_j plus that walk,
        for the earliest change that serves (both terms grow with j).  Under
        the paper's schedule, whose periods grow, it is far below the wait
        for the cap (3d-a case 2b, count 1, cap 6: 90 against 210).

        Parameters
        ----------
        model : CaseModel
            The world and case.
        budget : Budget, optional
            The work budget (default :class:`cases.methods.Budget`).

        Returns
        -------
        MethodResult or None
        """
        from cases.methods.protocol import Budget

        t0 = time.perf_counter()
        world, spec = model.world, model.spec
        most = spec.max_total if self.accumulates else spec.count  # cells that may ever stand at once
        cells = self.placement_cells(model)
        placeable = np.zeros(world.grid.n_cells, dtype=bool)
        placeable[cells] = True
        walks = disjoint_walks(world.grid, world.static_blocked, world.start_cell, world.goal_cell, placeable,
                               limit=max(_MAX_WALKS, most + 1))
        if walks is None:  # joined through cells where nothing may appear
            walk = int(grid_distances(world.grid, world.static_blocked | placeable, world.start_cell)[world.goal_cell])
        elif walks.shape[0] > most:
            walk = int(walks[most])
            smallest_cut = separating_cut(world.grid, world.static_blocked, world.start_cell, world.goal_cell,
                                          placeable).shape[0]
        else:
            return None
        final = min(most, cells.shape[0])
        changes = max(1, math.ceil(final / max(1, spec.count))) if self.accumulates else 1
        times = [0] + [int(t) for t in change_times(spec.period, spec.schedule, changes + 1)]
        wait = times[changes]
        budget = Budget() if budget is None else budget
        share = dataclasses.replace(budget, max_work=max(1, budget.max_work // EARLY_WALK_SHARE))
        j, path, how = self._walk_after(model, times, changes, final, walks, walk, share)
        cut_note = f" (the smallest such cut has {smallest_cut})" if walks is not None else ""
        if j < changes:
            when = (f"waits until change {j} (after step {times[j]}), when the cells placed by then can force a path "
                    f"of at most {path} moves ({how}), which ends before the next change")
        else:
            when = (f"waits until change {changes} (after step {wait}), when no obstacle appears any more, then walks "
                    f"at most {path} moves ({how})")
        return get_method("never-cut").result(
            Status.WINNABLE, steps_upper=times[j] + path, solve_seconds=time.perf_counter() - t0,
            strategy=WaitThenDescend(j),
            reason=f"no {most} cells where obstacles may appear cut the start off the goal{cut_note}: the robot "
                   f"{when}; at most {times[j] + path} moves, an upper bound")

    def _walk_after(self, model, times: list[int], changes: int, final: int, walks: np.ndarray | None, walk: int,
                    budget) -> tuple[int, int, str]:
        """The earliest change j whose worst walk ends before the next change: ``(j, bound of that walk, how)``.

        ``times[j]`` is the step after which change j comes (``times[0] =
        0``); after the last change (``j = changes``) nothing appears any
        more, so that change always serves.  The worst walk after the n cells
        placed by change j is at most the (n + 1)-th of the disjoint walks
        (one of them survives; ``walk`` for n = the cap), and before the cap
        exactly the most vital cells' path when that search fits the budget.
        """
        from abstraction.grid_games.interdiction import SearchBudgetExceeded

        world, spec = model.world, model.spec
        arena = self.cell_arena(model, budget)
        for j in range(changes + 1):
            period = times[j + 1] - times[j] if j < changes else None
            placed = min(j * spec.count, final)  # exactly min(count, room) cells per change
            upper = walk if walks is None else (int(walks[placed]) if placed < walks.shape[0] else None)
            exact = None
            if period is not None:  # (at the cap the walks' bound stands: a search of all its cells rarely ends)
                limit = period if upper is None else min(period, upper)
                try:  # only a value below the limit matters; the search is exact below its cutoff
                    value, _ = arena.most_vital(world.start_cell, placed, exclude=(world.start_cell,),
                                                cutoff=limit + 1)
                    if value < limit + 1:
                        exact = int(value)
                except SearchBudgetExceeded:
                    pass
            known = [x for x in (upper, exact) if x is not None]
            if known and (period is None or min(known) <= period):
                if exact is not None and exact == min(known):
                    how = f"exactly, the most vital {placed} cells' path"
                elif walks is None:
                    how = "a path through cells where no obstacle may appear"
                else:
                    how = f"the {placed + 1}th shortest of the walks that share no cell where obstacles may appear"
                return j, min(known), how
        raise AssertionError("the last change always serves")  # its walk bound is known (never-cut's condition)

    def change_probabilities(self, model, env, agent, old, new):
        """Uniform draws without replacement, as :meth:`step` samples (see :meth:`CaseKind.change_probabilities`).

        The next change keeps the old cells (accumulating kinds) and adds
        ``size`` cells drawn uniformly from the candidates of :meth:`appearing`
        (the region or X, less the start, the goal, the agent's cell and the
        cells already there): each such set has probability
        1 / C(candidates, size), every other set 0.  Case 3's candidates
        depend on the whole covered path, which its game states do not keep.

        Parameters
        ----------
        model : CaseModel
            The world and case.
        env : EnvModel
            The environment's game face (its states and moves).
        agent, old, new : int64[k]
            The robot's cell and the states before and after, per transition.

        Returns
        -------
        float64[k]

        Raises
        ------
        UnsupportedParameterError
            For case 3 (not Markov in the game state).
        """
        from abstraction import UnsupportedParameterError

        if self.markov_reason(model):
            raise UnsupportedParameterError(self.markov_reason(model))
        occ = env.components[0].occupancy
        values = env.decode(np.arange(env.n_states))[:, 0]
        sizes = occ.sum(axis=1)[values]
        placeable = np.zeros(model.grid.n_cells, dtype=bool)
        placeable[self.placement_cells(model)] = True
        agent = np.asarray(agent, dtype=np.int64)
        old = np.asarray(old, dtype=np.int64)
        new = np.asarray(new, dtype=np.int64)
        kept = sizes[old] if self.accumulates else np.zeros(old.shape[0], dtype=np.int64)
        on_agent = placeable[agent]
        if self.accumulates:
            on_agent = on_agent & ~occ[values[old], agent]
        n_cand = int(placeable.sum()) - kept - on_agent.astype(np.int64)
        size = np.minimum(model.spec.count, n_cand)
        if self.accumulates:
            size = np.minimum(size, np.maximum(0, model.spec.max_total - kept))
        ways = _comb(n_cand, size)
        return np.where(sizes[new] - kept == size, 1.0 / ways, 0.0)

    def enumerate_sets(self, model, max_size: int, parameter: str, extra_states: int = 0,
                       check=None) -> tuple[np.ndarray, list[tuple[int, ...]]]:
        """The placement cells and every set of at most ``max_size`` of them, refused when too many.

        Parameters
        ----------
        model : CaseModel
            The world and case.
        max_size : int
            The largest set.
        parameter : str
            Which parameter bounds it (``count`` or ``max_total``), for the message.
        extra_states : int
            States the face adds beside the sets (case 1's "before the change").
        check : callable, optional
            ``check(cells, hint)``: a further refusal, run before enumerating.

        Returns
        -------
        cells : int64[c]
        sets : list of tuple of int

        Raises
        ------
        GameTooLargeError
            Before enumerating, when the states would be too many.
        """
        cells = self.placement_cells(model)
        hint = (f"lower {parameter}" + (" (and count)" if parameter != "count" else "")
                + ", or use a smaller region or a coarser h")
        n_sets = count_subsets(cells.shape[0], max_size) + extra_states
        what = f"case {self.name} with {parameter} = {max_size} over {cells.shape[0]} cells"
        too_many_states(n_sets, what, hint)
        face_fits(n_sets, model.grid.n_cells, what, hint)
        if check is not None:
            check(cells, hint)
        return cells, subsets(cells, max_size)

    def cell_arena(self, model, budget=None):
        """The grid, its static obstacles, the goal and the placement cells, for the structural solvers.

        Parameters
        ----------
        model : CaseModel
            The world and case.
        budget : Budget, optional
            Work budget of the placement searches: one placement (a
            breadth-first search of the grid) counts :data:`PLACEMENT_WORK`
            units of ``budget.max_work``; ``budget.time_limit`` only when asked.

        Returns
        -------
        abstraction.CellArena
        """
        world = model.world
        cuttable = np.zeros(world.grid.n_cells, dtype=bool)
        cuttable[self.placement_cells(model)] = True
        if budget is None:
            return CellArena(world.grid, world.static_blocked, world.goal_cell, cuttable)
        return CellArena(world.grid, world.static_blocked, world.goal_cell, cuttable,
                         budget=max(1, budget.max_work // PLACEMENT_WORK), seconds=budget.time_limit)

    def placement_cells(self, model) -> np.ndarray:
        """Cells where an obstacle may ever appear in the game face (start, goal, static excluded)."""
        if self.uses_region:
            return np.flatnonzero(model.region_cells & ~model.protected)
        return np.flatnonzero(~model.protected)

    def abstract_state(self, model, env: EnvModel, state: EnvState) -> int:
        # The placement holding exactly the state's cells.
        return env.components[0].value_of(tuple(sorted(int(c) for c in state.cells)))

    def replay_change(self, model, env, old, new, covered, context, n_change):
        # The face states' cells as simulator states, judged by the simulator's rule (check_change).
        movers = np.zeros((0, model.world.ndim, 2))
        before = EnvState(np.asarray(sorted(cells_of_state(env, old)), dtype=np.int64), movers, n_change - 1)
        after = EnvState(np.asarray(sorted(cells_of_state(env, new)), dtype=np.int64), movers, n_change)
        violation = self.check_change(model, before, after, covered, n_change)
        return ReplayStep(violation is None, violation, context, after if violation is None else None)

"""Case 4's structural methods: sufficient conditions for a win, each with an upper bound on the moves.

Each is a :class:`cases.methods.SolvingMethod` of the registry; case 4
lists them after the explicit game (which is exact but fits small worlds
only) and before the product on its face:

* ``outrun`` (any schedule): the earliest route that no mover position
  reachable by the time of each move can block
  (:func:`abstraction.grid_games.outrun.outrun_route` on the movers' anchor faces);
* ``wait-frozen`` (a schedule whose periods grow): wait at the start until
  the change after which the movers stand still long enough, then walk
  the shortest path among them; the bound is that change's step plus the
  longest shortest path over every joint mover position reachable by then
  (:func:`abstraction.grid_games.outrun.frozen_worst_distance`);
* ``gap-routes`` (the movers met one at a time): routes chosen at a
  decision cell in front of each mover's region for where it is
  (:func:`abstraction.grid_games.gap_routes.gap_routes`);
* ``joint-routes`` (two movers whose cells touch): seen both from one
  decision cell, a first leg for both values through the first mover's
  cells, a second leg for the second's value at its end
  (:func:`abstraction.grid_games.joint_routes.joint_routes`).

All four prove a win with an upper bound of the moves (the static
shortest path is the lower bound; they meet when the route is that
short).
"""

from __future__ import annotations

import itertools
import time

import numpy as np

from abstraction import MemoryCeilingExceeded
from abstraction.grid_games.cell_strategies import TimedRoute, WaitThenDescend
from abstraction.grid_games.gap_routes import ObservedRoutes, gap_routes, gap_routes_bytes
from abstraction.grid_games.joint_routes import JointObservedRoutes, joint_routes, joint_routes_bytes
from abstraction.grid_games.mover_bits import (
    MoverAxes, MoverBitsStrategy, mover_bits_bytes, solve_mover_bits, trap_cells, trapping_move,
)
from abstraction.grid_games.outrun import ReachableOccupancy, frozen_worst_distance, outrun_route
from cases.kinds.case4.faces import anchor_face, gap_face, step_face_bytes
from cases.kinds.case4.rules import Case4
from cases.methods.driver import static_lower_bound
from cases.methods.explicit import explicit_rule_of
from cases.methods.protocol import (
    Budget, MemoryRefused, MethodResult, NoCertificate, ParameterRefused, Proves, ScheduleRefused, ShapeRefused,
    SolvingMethod, Status, WorkRefused,
)
from abstraction import InputError
from cases.methods.registry import register_method
from cases.spec import change_times

__all__ = ["Outrun", "WaitFrozen", "GapRoutes", "JointRoutes", "BitRows", "MoverScript", "reachable_occupancy",
           "next_period_start", "mover_axes"]

_WIN = Proves(frozenset({"winnable"}), "upper bound")


def reachable_occupancy(model, keep_off_goal: bool = True) -> ReachableOccupancy:
    """Where the movers may be after k changes (their one-cell anchor faces, each mover on its own).

    Parameters
    ----------
    model : CaseModel
        The world and case.
    keep_off_goal : bool
        The simulator's movers never cover the goal cell, so it is removed
        from every footprint; False keeps the face's footprints as they are.

    Returns
    -------
    ReachableOccupancy
    """
    never = np.zeros(model.grid.n_cells, dtype=bool)
    never[model.world.goal_cell] = keep_off_goal
    return ReachableOccupancy(anchor_face(model, check=False), never)


def next_period_start(model):
    """``f(t)``: the first period start at or after move t (the planner sees the movers there).

    Parameters
    ----------
    model : CaseModel
        The world and case.

    Returns
    -------
    callable
    """
    spec = model.spec

    def at_or_after(t: int) -> int:
        n = 2
        times = change_times(spec.period, spec.schedule, n)
        while times[-1] < t:
            n *= 2
            times = change_times(spec.period, spec.schedule, n)
        return min(x for x in [0] + list(times) if x >= t)
    return at_or_after


class _Case4Method(SolvingMethod):
    """A case-4 structural method: it applies to case 4 only."""

    proves = _WIN

    def applies(self, model):
        # Case 4's movers.
        if not isinstance(model.rules, Case4):
            return ShapeRefused(self.name, needs="case 4's movers")
        return None

    def won(self, model, steps: int, strategy, reason: str, t0: float, observe=None) -> MethodResult:
        """A win with ``steps`` as its upper bound (exact when it is the static shortest path).

        Parameters
        ----------
        model : CaseModel
            The world and case.
        steps : int
            The strategy's bound.
        strategy : Strategy
            The strategy.
        reason : str
            How it was proved.
        t0 : float
            When the method started.
        observe : callable, optional
            The strategy's observation of the simulator.

        Returns
        -------
        MethodResult
        """
        lower = static_lower_bound(model)
        return self.result(Status.WINNABLE, steps_lower=lower, steps_upper=int(steps), strategy=strategy,
                           observe=observe, reason=reason, solve_seconds=time.perf_counter() - t0)


class Outrun(_Case4Method):
    """A route no reachable mover can block in time (module docstring)."""

    name = "outrun"
    description = "case 4: a route whose every move enters only cells no mover can reach by then"

    def solve(self, model, budget: Budget) -> MethodResult:
        # The earliest such route, waits included.
        t0 = time.perf_counter()
        world, spec = model.world, model.spec
        reach = reachable_occupancy(model)
        times = change_times(spec.period, spec.schedule, 1)

        def changes_before(j: int) -> int:
            nonlocal times
            while times[-1] < j:  # enough change times to cover move j
                times = change_times(spec.period, spec.schedule, 2 * len(times))
            return int(np.searchsorted(times, j - 1, side="right"))

        route = outrun_route(world.grid, world.static_blocked, world.start_cell, world.goal_cell, reach,
                             changes_before)
        if route is None:
            return self.unknown(NoCertificate(self.name, "no route outruns the movers' reach"),
                                solve_seconds=time.perf_counter() - t0)
        moves = len(route) - 1
        n = max(1, changes_before(moves + 1))
        return self.won(model, moves, TimedRoute(tuple(route), tuple(times[:n])),
                        f"a route of {moves} moves (waits included) that no mover can block: every move enters only "
                        "cells no mover can reach by then", t0)


class WaitFrozen(_Case4Method):
    """Wait for a still period long enough to walk through the movers wherever they are (module docstring)."""

    name = "wait-frozen"
    description = "case 4: wait at the start for a still period long enough to walk past every reachable position"
    #: The latest change considered.
    max_changes = 12

    def solve(self, model, budget: Budget) -> MethodResult:
        # The first change after which the period outlasts the worst shortest path.
        t0 = time.perf_counter()
        world, spec = model.world, model.spec
        reach = reachable_occupancy(model)
        times = change_times(spec.period, spec.schedule, self.max_changes + 1)
        nearest = static_lower_bound(model)
        no = self.unknown(NoCertificate(self.name, "no wait outlasts the movers"), solve_seconds=0.0)
        if nearest < 0:
            return no
        for k in range(0, self.max_changes + 1):
            now = 0 if k == 0 else times[k - 1]
            still = times[k] - now
            if still < nearest:
                continue  # no walk fits in this still period, whatever the movers do
            bound = frozen_worst_distance(world.grid, world.static_blocked, world.start_cell, world.goal_cell,
                                          reach, k)
            if bound is None:
                return no  # a reachable position cuts the start off (it stays reachable) or too many positions
            if bound.distance <= still:
                steps = now + bound.distance
                return self.won(
                    model, steps, WaitThenDescend(k),
                    f"the robot waits at the start until change {k} (after step {now}); the movers then stand "
                    f"still for {still} moves, and every one of their {bound.states:,} joint positions reachable "
                    f"by then leaves a path of at most {bound.distance} moves", t0)
        return no


class _RoutesMethod(_Case4Method):
    """The shared skeleton of gap-routes and joint-routes: routes on the step face, chosen for the movers' values."""

    def tables_bytes(self, env) -> int:
        """The method's tables on ``env``, before the routes are searched.

        Parameters
        ----------
        env : EnvModel
            The step face.

        Returns
        -------
        int

        Raises
        ------
        NotImplementedError
            In the skeleton.
        """
        raise NotImplementedError

    def find(self, model, env, budget: Budget):
        """The routes, or None (the abstraction function).

        Parameters
        ----------
        model : CaseModel
            The world and case.
        env : EnvModel
            The step face.
        budget : Budget
            Its memory ceiling.

        Returns
        -------
        object or None

        Raises
        ------
        NotImplementedError
            In the skeleton.
        """
        raise NotImplementedError

    def play(self, model, found, env, t0: float) -> MethodResult:
        """The win the routes prove (its bound, its strategy).

        Parameters
        ----------
        model : CaseModel
            The world and case.
        found : object
            The routes.
        env : EnvModel
            The step face.
        t0 : float
            When the method started.

        Returns
        -------
        MethodResult

        Raises
        ------
        NotImplementedError
            In the skeleton.
        """
        raise NotImplementedError

    def estimate_bytes(self, model) -> int:
        # The step face's footprints and cores (its tables are checked once the face exists).
        return step_face_bytes(model)

    def solve(self, model, budget: Budget) -> MethodResult:
        # The step face, the routes, the win (or why not).
        t0 = time.perf_counter()
        env = gap_face(model)
        need = self.tables_bytes(env)
        if need > budget.max_bytes:
            return self.unknown(MemoryRefused(self.name, need, budget.max_bytes, "its tables"))
        try:
            found = self.find(model, env, budget)
        except MemoryCeilingExceeded as exc:
            return self.unknown(MemoryRefused(self.name, exc.need, exc.max_bytes, "its tables"))
        if found is None:
            return self.unknown(NoCertificate(self.name, self.no_routes), solve_seconds=time.perf_counter() - t0)
        return self.play(model, found, env, t0)

    no_routes = "no routes"


def _face_values(env):
    """``observe(model, state, history)``: every mover's value on the face ``env``."""
    def observe(model, state, history):
        return env.decode(np.array([model.rules.abstract_state(model, env, state)]))[0]
    return observe


class GapRoutes(_RoutesMethod):
    """Routes chosen at decision cells, outrunning one mover at a time (module docstring)."""

    name = "gap-routes"
    description = "case 4: at a decision cell before each mover's region, a route chosen for where it is"
    no_routes = "no routes chosen at decision cells outrun the movers one at a time"

    def tables_bytes(self, env) -> int:
        # Arrival times and hop tables per mover.
        return gap_routes_bytes(env)

    def find(self, model, env, budget):
        # abstraction.grid_games.gap_routes.
        world = model.world
        return gap_routes(world.grid, world.static_blocked, world.start_cell, world.goal_cell, env,
                          max_bytes=budget.max_bytes)

    def play(self, model, found, env, t0):
        # The bound adds the waits at decision cells until a period starts (where the robot sees the movers).
        moves, next_start = len(found.prefix) - 1, next_period_start(model)
        for phase in found.phases:
            moves = next_start(moves) + phase.longest
        return self.won(
            model, moves, ObservedRoutes(found, env),
            f"a prefix of {len(found.prefix) - 1} moves to a decision cell, then at each of {len(found.phases)} "
            f"decision cells a route chosen for where its mover is, safe against every mover value: at most "
            f"{moves} moves, an upper bound", t0, observe=_face_values(env))


class JointRoutes(_RoutesMethod):
    """Routes through two movers met together (module docstring)."""

    name = "joint-routes"
    description = "case 4: two movers seen together, a first leg for both and a second for the second's value"
    no_routes = "no routes chosen at decision cells outrun the two movers together"

    def applies(self, model):
        # Case 4 with exactly two movers.
        refusal = super().applies(model)
        if refusal is None and len(model.spec.movers) != 2:
            return ParameterRefused(self.name, "movers", len(model.spec.movers), "exactly two movers")
        return refusal

    def tables_bytes(self, env) -> int:
        # Its first stage's tables (checked again once the tails and the deadline are known).
        return joint_routes_bytes(env)

    def find(self, model, env, budget):
        # abstraction.grid_games.joint_routes, paced by a constant period (T = 1 under any other schedule).
        world, spec = model.world, model.spec
        return joint_routes(world.grid, world.static_blocked, world.start_cell, world.goal_cell, env,
                            max_bytes=budget.max_bytes, change_at=next_period_start(model),
                            period=spec.period if spec.schedule == "constant" else 1)

    def play(self, model, found, env, t0):
        # The bound is the routes' own (their waits for a period's start included).
        return self.won(
            model, found.bound, JointObservedRoutes(found, env),
            f"a prefix of {len(found.prefix) - 1} moves to a decision cell that sees both movers, a first leg "
            f"of at most {found.first_leg} moves chosen for both through mover {found.first}'s cells, then a "
            f"second leg chosen for mover {found.second} that reaches the goal within {found.deadline} moves: "
            f"at most {found.bound} moves, an upper bound", t0, observe=_face_values(env))


def mover_axes(model) -> tuple[MoverAxes, ...]:
    """Every mover's exact positions as the bit game reads them (:mod:`cases.kinds.case4.lattice`).

    Parameters
    ----------
    model : CaseModel
        The world and case.

    Returns
    -------
    tuple of MoverAxes
    """
    n = model.grid.n_cells
    out = []
    for lat in explicit_rule_of(model).lattices:
        occ = np.zeros((lat.n_positions, n + 1), dtype=bool)
        occ[np.repeat(np.arange(lat.n_positions), lat.cells.shape[1]), lat.cells.reshape(-1)] = True
        out.append(MoverAxes(lat.shape, lat.reach, occ[:, :n], lat.allowed, lat.initial))
    return tuple(out)


class MoverScript:
    """The bit game's environment strategy, for the replay: every mover's box at the next change.

    Parameters
    ----------
    solved : MoverBits
        The solved (restricted) bit game of the movers that move, the start not won.
    rule : MoverRule
        The exact positions of every mover (encoding a state, realising a box).
    keep_off : bool[n_cells]
        The cells the moving movers were kept off.
    moving : tuple of int
        The movers that move (the others stay where they are).
    """

    holds_after = None

    def __init__(self, solved, rule, keep_off: np.ndarray, moving: tuple[int, ...]) -> None:
        self.solved, self.rule, self.keep_off, self.moving = solved, rule, keep_off, tuple(moving)

    def choose(self, cell: int, state, covered) -> np.ndarray | None:
        """Every mover's box after the change (None when the movers have no trapping move).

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
        float[k, n, 2] or None
        """
        positions = self.rule.positions(self.rule.encode(state)[None, :])[0].tolist()
        nxt = trapping_move(self.solved, [positions[i] for i in self.moving], int(cell), keep_off=self.keep_off)
        if nxt is None:
            return None
        for i, p in zip(self.moving, nxt):
            positions[i] = p
        return self.rule.boxes(self.rule.words_of(np.asarray([positions]))[0])


class BitRows(_Case4Method):
    """The game on the movers' exact positions as bit rows, any number of movers (module docstring).

    The game's environment may move onto the covered path (the simulator's
    movers may not): a win there is a real win within its bound.  A loss is
    proved real by solving again with the movers kept off every cell the
    robot can stand on while trapped (:func:`abstraction.grid_games.mover_bits.trap_cells`):
    such an environment never needs a covered cell, so when it still wins,
    the real one does, by the same strategy.  Where the movers' joint
    positions are too many for the memory ceiling, a loss may still be
    proved by a subset of them, the others staying where they start (staying
    is always a move): subsets are tried from the largest that fits.
    """

    name = "bit-rows"
    description = "case 4: the movers' exact positions as bit rows over the cells, any number of movers (T const.)"
    proves = Proves(frozenset({"winnable", "not winnable"}), "upper bound")

    def applies(self, model):
        # Case 4, a constant period, and exact positions that fit the lattice.
        refusal = super().applies(model)
        if refusal is not None:
            return refusal
        if model.spec.schedule != "constant":
            return ScheduleRefused(self.name, model.spec.schedule, "a constant period")
        try:
            explicit_rule_of(model)
        except InputError as exc:
            return ShapeRefused(self.name, needs=f"exact mover positions ({exc})")
        return None

    #: Word operations one work unit of the budget stands for (the default budget: about 30 s on this machine).
    WORD_OPS_PER_WORK = 400

    @staticmethod
    def _bytes(model, lattices, ranks: bool, max_bytes: int) -> int:
        """One attempt's memory: its sets (and ranks), the swept-cell masks it may keep, the position tables."""
        tables = sum(lat.n_positions for lat in lattices) * model.grid.n_cells
        sets = mover_bits_bytes(model.grid.n_cells, lattices, model.spec.period, ranks=ranks)
        return sets + tables + max_bytes // 4

    def estimate_bytes(self, model) -> int:
        # Its smallest attempt: one mover, no ranks (the others checked before each runs); masks within a quarter.
        lattices = explicit_rule_of(model).lattices
        return min(self._bytes(model, [lat], False, 0) for lat in lattices)

    def solve(self, model, budget: Budget) -> MethodResult:
        # The whole game where it fits (a win or a proved loss); else subsets of the movers for a proved loss.
        t0 = time.perf_counter()
        world, spec = model.world, model.spec
        rule = explicit_rule_of(model)
        movers = mover_axes(model)
        k = len(movers)
        left = budget.max_work * self.WORD_OPS_PER_WORK
        attempts = [s for size in range(k, 0, -1) for s in itertools.combinations(range(k), size)
                    if self._bytes(model, [rule.lattices[i] for i in s], False, budget.max_bytes) <= budget.max_bytes]
        ran_out = False
        for moving in attempts:
            whole = len(moving) == k
            with_ranks = whole and self._bytes(model, rule.lattices, True, budget.max_bytes) <= budget.max_bytes
            frozen = np.zeros(world.grid.n_cells, dtype=bool)
            for i in set(range(k)) - set(moving):
                cells = rule.lattices[i].cells[rule.lattices[i].initial]
                frozen[cells[cells >= 0]] = True
            static = world.static_blocked | frozen
            args = (world.grid, static, world.start_cell, world.goal_cell, [movers[i] for i in moving], spec.period)
            options = dict(max_word_ops=left, mask_bytes=budget.max_bytes // 4)
            solved = solve_mover_bits(*args, ranks=with_ranks, **options)
            left -= solved.word_ops
            common = dict(vertices=int(np.prod([movers[i].n_positions for i in moving])) * world.grid.n_cells
                          * (spec.period + len(moving)), solve_seconds=time.perf_counter() - t0,
                          work=(budget.max_work * self.WORD_OPS_PER_WORK - left) // self.WORD_OPS_PER_WORK)
            if solved.start_value >= 0:
                if not whole:
                    continue  # the other movers may still matter: a subset's win proves nothing
                if not with_ranks:
                    return self.unknown(MemoryRefused(self.name, self._bytes(model, rule.lattices, True, 0),
                                                      budget.max_bytes, "the values its strategy plays"),
                                        reason=f"{self.name}: the robot wins the bit game within "
                                               f"{solved.start_value} moves, but the values its strategy plays would "
                                               "not fit", **common)
                observe = (lambda m, state, history: rule.positions(rule.encode(state)[None, :])[0].tolist())
                return self.result(Status.WINNABLE, steps_lower=static_lower_bound(model),
                                   steps_upper=solved.start_value,
                                   strategy=MoverBitsStrategy(solved, world.grid, world.static_blocked),
                                   observe=observe,
                                   reason=f"the bit game on the movers' exact positions ({solved.iterations} "
                                          f"iterations): at most {solved.start_value} moves; its movers may take "
                                          "covered cells, so this is an upper bound", **common)
            if not solved.complete:
                ran_out = True
                if left <= 0:
                    break
                continue  # fewer movers may still trap the robot, in a smaller game
            trap = trap_cells(world.grid, static, world.start_cell, world.goal_cell, solved)
            kept = solve_mover_bits(*args, keep_off=trap, ranks=False, **dict(options, max_word_ops=left))
            left -= kept.word_ops
            if kept.start_value >= 0 or not kept.complete:
                ran_out = ran_out or (kept.start_value < 0 and not kept.complete)  # a win found early is complete
                continue
            who = "the movers" if whole else \
                f"mover{'s' if len(moving) > 1 else ''} {', '.join(map(str, moving))} (the others staying put)"
            common["solve_seconds"] = time.perf_counter() - t0
            return self.result(Status.NOT_WINNABLE, env_script=MoverScript(kept, rule, trap, moving),
                               reason=f"{who} keep the robot from the goal on their exact positions, never moving "
                                      f"onto any of the {int(trap.sum())} cells the robot can stand on while trapped "
                                      "(so never onto its covered path)", **common)
        if not attempts:
            return self.unknown(MemoryRefused(self.name, self.estimate_bytes(model), budget.max_bytes,
                                              "its smallest game"))
        if ran_out:
            return self.unknown(WorkRefused(self.name, budget.max_work, budget.max_work, f"work units ({self.WORD_OPS_PER_WORK} word operations each)"),
                                solve_seconds=time.perf_counter() - t0)
        whole = "" if attempts[0] == tuple(range(k)) else "; the movers' joint positions do not fit together"
        return self.unknown(NoCertificate(self.name, "no set of movers keeps the robot out without moving onto cells "
                                                     f"it may have covered{whole}"),
                            solve_seconds=time.perf_counter() - t0)


for _method in (Outrun, WaitFrozen, GapRoutes, JointRoutes, BitRows):
    register_method(_method)

"""Solve a mission on a scenario: the explicit game, its product with the monitor, the matching solver.

1. The scenario's game under the kind's own rule
   (:meth:`cases.CaseKind.explicit_rule`), explored from the start with no
   goal (:func:`abstraction.explore_game`), the schedule in the state.
   Under the constant schedule every period is kept whole; under the
   paper's (T <- T * i) the periods grow without bound, so a mission's game
   is finite only when the environment settles (can no longer change)
   before the periods pass :data:`PAPER_SCHEDULE_CAP` moves: a play that
   reaches a longer period unsettled makes the game infinite, and three
   finite games bound it, each of which gives a real answer when it
   decides: the robot *restricted* (after the kept moves of a longer period
   it stands still, as long as the environment chooses, which also picks
   the inputs meanwhile: :func:`abstraction.phases.waiting_long_periods`):
   its win is a real win, played so; the environment restricted where
   "no change" is always one of the rule's moves (2a, movers, chasers):
   its first changes, then standing still (its win, with a counterexample
   that replays, is a real win); and the robot made *stronger* (every
   longer period ends when it chooses, and it picks the inputs there:
   :func:`abstraction.phases.free_long_periods`): the environment's win
   there is a real win (its counterexample's long periods are shorter than
   the schedule's: ``shortened``).  A period that may end is a region its
   owner may not stay in for ever, contracted into one choice per stay
   (:func:`solvers.contraction.contract_player0_regions`).  What none of
   them decides is *unknown*.
   ``F goal`` alone is the case's reachability game: the kind's solving
   methods decide it (:mod:`cases.methods`, both schedules, past the
   explicit game).  A kind may decide a mission its own way first
   (:meth:`cases.CaseKind.solve_mission`: the chasing obstacle's symbolic
   evasion fixpoint, :mod:`cases.chasers`); it answers None where it does not.
2. The product with the mission's monitor (:mod:`cases.missions.product`).
3. The solver of the condition:

   * no ``F G`` guarantee: GR(1) by the Piterman–Pnueli–Sa'ar fixpoint
     (:func:`solvers.solve_gr1`; safety alone is GR(1) with no justice);
   * ``F G`` guarantees and no justice guarantee: co-Büchi
     (:func:`solvers.solve_cobuchi`);
   * both: a parity game on the product with a round-robin counter over
     the justice guarantees (priority 3 where a persistence fails, 2 where
     a round ends, 1 otherwise; :func:`solvers.solve_parity`);
   * ``F G`` guarantees under justice assumptions (and no justice
     guarantee): the environment's generalized Büchi condition ("every
     assumption and a failure of the persistence, infinitely often") as a
     parity game with a round-robin counter, priority 1 where its round ends;
   * ``F G`` and ``G F`` guarantees together under justice assumptions
     (a Streett condition): a parity game on two nested counter products,
     the inner one over the environment's "every assumption and a failure
     of the persistence" (priority 3 where its round ends), the outer the
     GR(1) counters (:func:`solvers.gr1_persistence_parity_game`).

Realizable: a strategy with memory (the GR(1) counter, or the parity
counter) that :class:`MissionStrategy` plays.  Unrealizable: the
environment's counter-strategy (positional on the counter product, so a
strategy with counters), and a lasso play that follows it, checked to
violate the mission on the product and, change by change, against the
kind's own rule (:meth:`cases.CaseKind.check_change`): a counterexample is
*real* only when every change of it passes.

Work is counted in vertices (the explored game's and the product's), so
the same input gives the same answer on every machine.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from abstraction import InputError
from abstraction.exploration import VERTEX_PLANNER, ExplorationBudgetExceeded, ExploredGame, explore_game
from abstraction.phases import build_phases
from cases.missions.compile import CompiledMission, compile_mission
from cases.missions.product import ENV_LOSES, ROBOT_LOSES, MissionProduct, ProductBudgetExceeded, \
    build_mission_product
from cases.missions.spec import Mission, MissionError
from solvers import GR1Solution, NO_MOVE, gr1_parity_game, gr1_persistence_parity_game, solve_cobuchi, solve_gr1, \
    solve_parity

__all__ = ["MissionResult", "MissionStrategy", "MissionCounterexample", "solve_mission", "mission_letters", "letters_of",
           "mission_phases", "reach_goal_only",
           "PAPER_SCHEDULE_CAP", "DEFAULT_MISSION_VERTICES"]

#: Under the paper's schedule, periods up to this many moves are kept whole.
PAPER_SCHEDULE_CAP = 1024
#: Changes tried beyond the rule's count to settle (its candidates may run out before its cap).
_EXTRA_CHANGES = 1
#: Default budget of vertices, for the explored game and for the product each.
DEFAULT_MISSION_VERTICES = 20_000_000
#: Bytes per product vertex while building and solving it (rows, hash table, edges, the solver's arrays).
_PRODUCT_BYTES_PER_VERTEX = 400


@dataclass(frozen=True, eq=False)
class MissionCounterexample:
    """An environment counter-strategy's play: a lasso of readings that violates the mission.

    Attributes
    ----------
    cells : list of int
        The robot's cell at each step of the prefix and then the cycle.
    obstacles : list of list of int
        The obstacle cells at each step.
    inputs : list of int
        The inputs' valuation at each step (bit k: input k).
    cycle_start : int
        The step where the cycle begins (the rest repeats forever); -1 when
        the play ends at a guarantee's failure.
    why : str
        What the play violates.
    real : bool
        Every environment change of it passes the kind's own rule.
    words : list of uint64[n_words]
        The environment's words at each step (what the simulator state is made from).
    shortened : bool
        The play's long periods are shorter than the schedule's: it is a play
        of the game where the robot ends every long period when it chooses
        (the environment's win there is a win against every length; see
        :func:`solve_mission`), each period's walk one the robot may make.
    """

    cells: list[int]
    obstacles: list[list[int]]
    inputs: list[int]
    cycle_start: int
    why: str
    real: bool
    words: list = field(default_factory=list, repr=False)
    shortened: bool = False


@dataclass(eq=False)
class MissionStrategy:
    """The robot's winning strategy with memory, on the product (played by :func:`otg_games.missions.run_mission`).

    Attributes
    ----------
    product : MissionProduct
    route : {"gr1", "cobuchi", "parity"}
        The solver that produced it.
    gr1 : GR1Solution or None
        The GR(1) solution (counter: the guarantee being pursued).
    positional : int32[N] or None
        The co-Büchi strategy (no memory).
    parity : object or None
        ``(counter product, strategy)`` for the parity route: a
        :class:`solvers.GR1ParityGame` or :class:`solvers.PersistenceParityGame`
        (``start_memory``, ``locate``, ``read_memory``, ``vertex_of``), the
        memory its counters.
    waits : bool
        The paper's schedule on :func:`abstraction.phases.waiting_long_periods`:
        in a waiting phase the robot stands still and the schedule (not the
        strategy) says when the period ends.
    """

    product: MissionProduct
    route: str
    gr1: GR1Solution | None = None
    waits: bool = False
    positional: np.ndarray | None = field(default=None, repr=False)
    parity: Any = None

    def initial_memory(self, vertex: int) -> Any:
        """The memory on first reaching product vertex ``vertex``.

        Parameters
        ----------
        vertex : int
            The first reading.

        Returns
        -------
        object
        """
        if self.route == "parity":
            pg, _ = self.parity
            return pg.start_memory(vertex)
        return 0

    def choose(self, vertex: int, memory: Any) -> int:
        """The robot's move at reading ``vertex``: the next product vertex (-1 when none is owed).

        Parameters
        ----------
        vertex : int
            A product vertex of the robot's.
        memory : object
            The strategy's memory on arriving there.

        Returns
        -------
        int
        """
        if self.route == "gr1":
            return int(self.gr1.move[memory, vertex])
        if self.route == "cobuchi":
            return int(self.positional[vertex])
        pg, strategy = self.parity
        nxt = int(strategy[int(pg.locate(vertex, memory))])
        return -1 if nxt == NO_MOVE else int(pg.vertex_of[nxt])

    def update(self, vertex: int, memory: Any) -> Any:
        """The memory after visiting ``vertex`` (the next vertex's memory on arrival: call on each reading).

        Parameters
        ----------
        vertex : int
            The product vertex left.
        memory : object
            Its memory.

        Returns
        -------
        object
        """
        if self.route == "gr1":
            return self.gr1.next_counter(vertex, memory)
        return memory

    def arrive(self, vertex: int, memory: Any) -> Any:
        """The memory on arriving at a new reading ``vertex`` (the parity route reads it into its counter).

        Parameters
        ----------
        vertex : int
            The new reading.
        memory : object
            The memory before.

        Returns
        -------
        object
        """
        if self.route == "parity":
            pg, _ = self.parity
            return pg.read_memory(vertex, memory)
        return memory


@dataclass(eq=False)
class MissionResult:
    """A mission's verdict on a scenario.

    Attributes
    ----------
    realizable : bool or None
        None: unknown (``reason`` says why).
    reason : str
    route : str
        ``"gr1"``, ``"cobuchi"``, ``"parity"`` (or ``""`` when not solved).
    compiled : CompiledMission or None
    product : MissionProduct or None
    strategy : MissionStrategy or None
        Realizable: the robot's strategy.
    counterexample : MissionCounterexample or None
        Unrealizable: the environment's play.
    explored_vertices, product_vertices, product_edges, monitor_states : int
    seconds : float
    """

    realizable: bool | None
    reason: str
    route: str = ""
    compiled: CompiledMission | None = None
    product: MissionProduct | None = None
    strategy: MissionStrategy | None = None
    counterexample: MissionCounterexample | None = None
    explored_vertices: int = 0
    product_vertices: int = 0
    product_edges: int = 0
    monitor_states: int = 0
    seconds: float = 0.0

    def summary(self) -> dict[str, Any]:
        """The verdict as JSON-ready data.

        Returns
        -------
        dict
        """
        out = {"realizable": self.realizable, "reason": self.reason, "route": self.route,
               "explored_vertices": self.explored_vertices, "product_vertices": self.product_vertices,
               "product_edges": self.product_edges, "monitor_states": self.monitor_states,
               "seconds": round(self.seconds, 6)}
        if self.compiled is not None:
            out["mission"] = self.compiled.mission.text
        if self.counterexample is not None:
            ce = self.counterexample
            out["counterexample"] = {"cells": ce.cells, "inputs": ce.inputs, "cycle_start": ce.cycle_start,
                                     "why": ce.why, "real": ce.real}
        return out


def letters_of(model, rule, compiled: CompiledMission, cells: np.ndarray, words: np.ndarray, *,
               chunk: int = 4096) -> np.ndarray:
    """The base atoms (regions, events, goal, start, hit) of the robot on ``cells`` in environment states ``words``.

    Parameters
    ----------
    model : CaseModel
        The world and case.
    rule : object
        The explicit rule whose words these are.
    compiled : CompiledMission
        The mission.
    cells : int64[m]
        The robot's cells.
    words : uint64[m, n_words]
        The environment's states.
    chunk : int
        Distinct environment states rasterised at once (bounds the memory).

    Returns
    -------
    bool[m, n_base]

    Notes
    -----
    A mover event needs the rule's ``mover_occupancy`` (checked by :func:`solve_mission`).
    """
    world = model.world
    grid = world.grid
    mission = compiled.mission
    cells = np.asarray(cells, dtype=np.int64)
    out = np.zeros((cells.shape[0], len(compiled.base_atoms)), dtype=bool)
    if not cells.shape[0]:
        return out
    col = {name: k for k, name in enumerate(compiled.base_atoms)}
    for name, box in mission.regions.items():
        out[:, col[name]] = grid.blocked_by_boxes([box])[cells]
    out[:, col["goal"]] = cells == world.goal_cell
    out[:, col["start"]] = cells == world.start_cell
    uniq, which = np.unique(np.asarray(words, dtype=np.uint64).reshape(cells.shape[0], -1), axis=0,
                            return_inverse=True)
    which = which.reshape(-1)
    boxes = {name: grid.blocked_by_boxes([e.box]) for name, e in mission.events.items()}
    per_state = np.zeros((uniq.shape[0], len(mission.events)), dtype=bool)
    hit = np.zeros(cells.shape[0], dtype=bool)
    for lo in range(0, uniq.shape[0], chunk):
        part = uniq[lo : lo + chunk]
        occ = np.asarray(rule.occupancy(part), dtype=bool)
        sel = np.flatnonzero((which >= lo) & (which < lo + part.shape[0]))
        hit[sel] = occ[which[sel] - lo, cells[sel]]
        for k, (name, e) in enumerate(mission.events.items()):
            if e.what == "obstacle":
                per_state[lo : lo + part.shape[0], k] = (occ & boxes[name]).any(axis=1)
            else:
                mine = np.asarray(rule.mover_occupancy(part, e.mover), dtype=bool)
                per_state[lo : lo + part.shape[0], k] = ~(mine & ~boxes[name]).any(axis=1)
    out[:, col["hit"]] = hit
    for k, name in enumerate(mission.events):
        out[:, col[name]] = per_state[which, k]
    return out


def mission_letters(model, rule, explored: ExploredGame, compiled: CompiledMission, *, chunk: int = 4096
                    ) -> np.ndarray:
    """The base atoms of every explored planner vertex (:func:`letters_of` on their cells and words).

    Parameters
    ----------
    model : CaseModel
        The world and case.
    rule : object
        The explicit rule the game was explored with.
    explored : ExploredGame
        The game.
    compiled : CompiledMission
        The mission.
    chunk : int
        Distinct environment states rasterised at once (bounds the memory).

    Returns
    -------
    bool[n_explored, n_base]
    """
    n = explored.n_vertices
    out = np.zeros((n, len(compiled.base_atoms)), dtype=bool)
    ids = np.flatnonzero(explored.kind(np.arange(n)) == VERTEX_PLANNER)
    out[ids] = letters_of(model, rule, compiled, explored.cell(ids), explored.words(ids), chunk=chunk)
    return out


def _unsettled_tail(explored) -> bool:
    """Some play reaches the last period type (not kept whole) with an environment that can still change."""
    planner = np.flatnonzero(explored.kind(np.arange(explored.n_vertices)) == VERTEX_PLANNER)
    phase = explored.phase(planner)
    return bool(((phase != explored.phases.settled) & (phase >= explored.phases.offset[-1])).any())


def mission_phases(rule, schedule: str, period: int, *, extra_changes: int = 0):
    """The phase table of a mission's game: every period kept whole (no compression, no merged tail that matters).

    Parameters
    ----------
    rule : object
        The explicit rule (its optional ``changes_until_settled()`` says how
        many changes it takes the environment to settle).
    schedule : {"constant", "paper"}
        The schedule.
    period : int
        The first period T.
    extra_changes : int
        Keep this many more periods whole than the rule says it needs.

    Returns
    -------
    phases : PhaseTable or None
        None: the paper's periods cannot be kept whole for this environment.
    why : str
        Why not ("" otherwise).

    Examples
    --------
    >>> mission_phases(None, "constant", 3)[0].n_phases       # three moves a period, and "settled"
    4
    """
    if schedule == "constant":
        return build_phases(period, "constant", period), ""
    limit = getattr(rule, "changes_until_settled", None)
    changes = limit() if callable(limit) else -1
    if changes is None:
        return None, "this environment never settles"
    if changes < 0:  # the rule does not say: keep periods up to the cap, and check what the plays reach
        return build_phases(period, "paper", PAPER_SCHEDULE_CAP), ""
    changes += extra_changes
    lengths, length = [], period
    for i in range(1, changes + 1):  # the periods before the last change: T, T, 2T, 6T, ...
        lengths.append(length)
        length *= i
    cap = (max(lengths) if lengths else period) + 1
    if cap > PAPER_SCHEDULE_CAP:
        return None, f"it settles only after {changes} changes, past periods of {PAPER_SCHEDULE_CAP} moves"
    return build_phases(period, "paper", cap), ""


def reach_goal_only(compiled: CompiledMission) -> bool:
    """Whether the mission is exactly ``F goal``: the reachability game the case kind's methods decide.

    Parameters
    ----------
    compiled : CompiledMission
        The mission.

    Returns
    -------
    bool
    """
    from cases.missions.ltl import Formula

    c = compiled
    return (len(c.monitors) == 1 and c.monitors[0].shape == "seen" and c.monitors[0].parts == (Formula("atom",
                                                                                                       name="goal"),)
            and c.guarantee_justice == [("monitor", 0)] and not c.assumption_justice and not c.guarantee_persist
            and not (c.guarantee_init or c.guarantee_now or c.guarantee_next or c.assumption_init
                     or c.assumption_now or c.assumption_next or c.inputs or c.flags))


def _by_the_registry(model, compiled: CompiledMission, max_vertices: int, max_bytes: int | None, t0: float
                     ) -> MissionResult:
    """``F goal`` decided by the case kind's solving methods (:mod:`cases.methods`), in its order."""
    from cases.methods.protocol import DEFAULT_MAX_BYTES, Budget

    budget = Budget(max_bytes=int(max_bytes) if max_bytes is not None else DEFAULT_MAX_BYTES,
                    max_work=int(max_vertices))
    res = model.rules.solve_game(model, budget=budget)
    realizable = res.status.winnable
    reason = (f"F goal is the case's reachability game, decided by the method {res.method!r}: {res.reason}"
              + ("" if realizable is not True else " (its strategy is the reachability game's: otg simulate "
                                                   "--planner game plays it without the mission)"))
    return MissionResult(realizable, reason, route=f"method registry: {res.method}", compiled=compiled,
                         explored_vertices=int(res.vertices or 0), seconds=time.perf_counter() - t0)


def solve_mission(model, mission: Mission, *, max_vertices: int = DEFAULT_MISSION_VERTICES,
                  max_bytes: int | None = None, counterexample: bool = True,
                  use_registry: bool = True) -> MissionResult:
    """Decide whether the robot can achieve ``mission`` on ``model``'s scenario (module docstring).

    Parameters
    ----------
    model : CaseModel
        The world and case (every kind, both schedules).
    mission : Mission
        The mission.
    max_vertices : int
        Budget of vertices for the explored game and for the product.
    max_bytes : int, optional
        Memory ceiling (default: none beyond the budget).
    counterexample : bool
        Compute the environment's counter-strategy and play when unrealizable.
    use_registry : bool
        A mission that is exactly ``F goal`` is the case's reachability game:
        decide it with the kind's solving methods (:mod:`cases.methods`, every
        schedule, the structural methods past the explicit game); its answer
        then carries no mission strategy.  False: the explicit product
        (which plays).

    Returns
    -------
    MissionResult

    Raises
    ------
    MissionError
        For a mission outside the translation (naming the part).

    Examples
    --------
    >>> from cases import build_case, build_world, build_case_spec
    >>> from cases.missions.spec import build_mission
    >>> world = build_world(bounds=[[0, 1.2], [0, 0.8]], h=0.2, start=[0.1, 0.1], goal=[1.1, 0.7])
    >>> model = build_case(world, build_case_spec(world, "static"))
    >>> m = build_mission(world, regions={"left": [[0, 0.2], [0, 0.8]], "right": [[1.0, 1.2], [0, 0.8]]},
    ...                   patrol=["left", "right"])
    >>> solve_mission(model, m).realizable
    True
    """
    from cases.methods.explicit import explicit_rule_of

    t0 = time.perf_counter()
    compiled = compile_mission(mission)
    world, spec = model.world, model.spec
    if use_registry and reach_goal_only(compiled):
        return _by_the_registry(model, compiled, max_vertices, max_bytes, t0)
    own = model.rules.solve_mission(model, compiled, max_vertices, max_bytes)
    if own is not None:
        realizable, reason, work = own
        return MissionResult(realizable, reason, route=f"{model.rules.name}: own method", compiled=compiled,
                             explored_vertices=int(work), seconds=time.perf_counter() - t0)
    try:
        rule = explicit_rule_of(model)
    except (InputError, NotImplementedError) as exc:
        return MissionResult(None, f"the kind has no finite rule to explore ({exc})", compiled=compiled,
                             seconds=time.perf_counter() - t0)
    for name, e in mission.events.items():
        if e.what == "mover" and e.mover >= len(spec.movers):
            raise MissionError(f"mission.events.{name}: mover {e.mover + 1}, but the case has {len(spec.movers)} "
                               "mover(s)")
        if e.what == "mover" and not callable(getattr(rule, "mover_occupancy", None)):
            raise MissionError(f"mission.events.{name}: {model.rules.title} does not say where its movers are "
                               "(its rule has no mover_occupancy); use an obstacle event instead")
    explored = None
    restricted = ""
    for extra in range(_EXTRA_CHANGES + 1):
        # the rule's count of changes to settle is a hint (candidates may run out first): a few more are tried
        phases, why_not = mission_phases(rule, spec.schedule, spec.period, extra_changes=extra)
        if phases is None or (extra == _EXTRA_CHANGES and explored is not None):
            restricted = why_not or "this environment has not settled when its periods are no longer kept whole"
            break
        try:
            explored = explore_game(rule, world.grid, world.static_blocked, world.start_cell, None, phases,
                                    max_states=max_vertices, max_bytes=max_bytes)
        except ExplorationBudgetExceeded as exc:
            return MissionResult(None, f"the scenario's game passed its budget of {max_vertices:,} vertices "
                                       f"({exc.explored:,} found)", compiled=compiled,
                                 explored_vertices=exc.explored, seconds=time.perf_counter() - t0)
        if spec.schedule != "paper" or not _unsettled_tail(explored):
            break
        if not callable(getattr(rule, "changes_until_settled", None)):
            restricted = "this environment has not settled when its periods are no longer kept whole"
            break
    if restricted:
        return _infinite_schedule(model, rule, compiled, restricted, max_vertices, max_bytes, counterexample, t0)
    letters = mission_letters(model, rule, explored, compiled)
    budget = max_vertices if max_bytes is None else min(max_vertices, max_bytes // _PRODUCT_BYTES_PER_VERTEX)
    try:
        product = build_mission_product(explored, letters, compiled, max_vertices=budget)
    except ProductBudgetExceeded as exc:
        return MissionResult(None, f"{exc} (monitor: {compiled.n_states:,} states)", compiled=compiled,
                             explored_vertices=explored.n_vertices, monitor_states=compiled.n_states,
                             seconds=time.perf_counter() - t0)
    result = _solve_product(product, compiled, rule, model, counterexample, max_bytes)
    result.explored_vertices = explored.n_vertices
    result.product_vertices = product.n_vertices
    result.product_edges = product.game.n_edges
    result.monitor_states = compiled.n_states
    result.seconds = time.perf_counter() - t0
    return result


def _infinite_schedule(model, rule, compiled: CompiledMission, why: str, max_vertices: int, max_bytes: int | None,
                       counterexample: bool, t0: float) -> MissionResult:
    """The paper's ever longer periods for an environment that does not settle (the game is infinite): the robot
    restricted (it waits after its kept moves, as long as the environment chooses), then the environment
    restricted (frozen after its first changes), then the robot made stronger (it ends every long period when it
    chooses); the first that decides answers, each a real answer (module docstring)."""
    from cases.methods.explicit import phase_cap

    spec = model.spec
    infinite = (f"under the paper's schedule the periods grow without bound (T <- T * i) and {why}, so the "
                "mission's game is infinite")
    cap = phase_cap(model, rule)
    why_not = []
    for name, route in (("the waiting robot's game", lambda: _waiting_robot(model, rule, compiled, cap, max_vertices,
                                                                           max_bytes, infinite)),
                        ("the frozen environment's", lambda: _frozen_environment(
                            model, rule, compiled, build_phases(spec.period, "paper", cap), max_vertices, max_bytes,
                            counterexample, infinite)),
                        ("the stronger robot's", lambda: _free_robot(model, rule, compiled, cap, max_vertices,
                                                                     max_bytes, counterexample, infinite))):
        result = route()
        if isinstance(result, MissionResult):
            break
        why_not.append(f"{name}: {result}")
    else:
        result = MissionResult(None, f"{infinite}, and no finite game that bounds it decides ({'; '.join(why_not)})",
                               compiled=compiled)
    result.seconds = time.perf_counter() - t0
    return result


def _frozen_environment(model, rule, compiled: CompiledMission, phases, max_vertices: int, max_bytes: int | None,
                        counterexample: bool, infinite: str) -> MissionResult | str:
    """The environment restricted: its first changes as the schedule makes them, then standing still for ever.

    Where "no change" is always one of the rule's moves (``can_stand_still``),
    that is a real behaviour of the environment: a win of the environment
    there, with a counterexample that replays, is a win in the real game.
    Otherwise why not (a str): it does not apply, passes its budget, or the environment does not win there.
    """
    from abstraction.phases import frozen_after

    if not bool(getattr(rule, "can_stand_still", False)):
        return "does not apply ('no change' is not always one of the rule's moves)"
    whole = 0
    while whole < phases.n_types and phases.kept[whole] == phases.lengths[whole] and not (
            phases.tail_merged and whole == phases.n_types - 1):
        whole += 1
    if whole < 1:
        return "does not apply (no period is kept whole)"
    world = model.world
    try:
        explored = explore_game(rule, world.grid, world.static_blocked, world.start_cell, None,
                                frozen_after(phases, whole), max_states=max_vertices, max_bytes=max_bytes)
        letters = mission_letters(model, rule, explored, compiled)
        budget = max_vertices if max_bytes is None else min(max_vertices, max_bytes // _PRODUCT_BYTES_PER_VERTEX)
        product = build_mission_product(explored, letters, compiled, max_vertices=budget)
    except (ExplorationBudgetExceeded, ProductBudgetExceeded) as exc:
        return f"{exc}"
    result = _solve_product(product, compiled, rule, model, counterexample, max_bytes)
    if result.realizable is not False:
        return "the environment does not win it"
    result.reason = (f"{infinite}; the environment wins even standing still after its first {whole} changes (each "
                     "later change leaving the state as it is, a move its rule always has), so it wins the real "
                     f"game: {result.reason}")
    result.explored_vertices = explored.n_vertices
    result.product_vertices = product.n_vertices
    result.product_edges = product.game.n_edges
    return result


@dataclass(frozen=True, eq=False)
class _LongPeriodGame:
    """A mission's parity game whose long periods' stays are contracted (:func:`_long_period_game`)."""

    explored: ExploredGame
    product: MissionProduct
    game: Any              # the parity game over the product (GameGraph)
    priority: np.ndarray
    vertex_of: np.ndarray  # parity vertex -> product vertex
    route: str
    counters: Any          # the counter product (GR1ParityGame, PersistenceParityGame) or None
    contracted: Any        # solvers.contraction.Contracted
    winner: int            # of the start: 0 the robot, 1 the environment
    robot_strategy: np.ndarray
    env_strategy: np.ndarray
    start: int             # the contracted game's start


def _long_period_game(model, rule, compiled: CompiledMission, phases, max_vertices: int, max_bytes: int | None,
                      player: int) -> _LongPeriodGame | str:
    """The mission's parity game on ``phases`` with the long periods' stays (its ``may_end`` phases) given to
    ``player`` and contracted (:func:`solvers.contraction.contract_player0_regions`; player 1's through the dual
    game), so that ``player`` may not stay in one for ever.  Why not (a str) under a constant period or past a
    budget."""
    from solvers import GameGraph
    from solvers.contraction import ContractionBudgetExceeded, contract_player0_regions

    if model.spec.schedule != "paper":
        return "does not apply (a constant period)"
    world = model.world
    budget = max_vertices if max_bytes is None else min(max_vertices, max_bytes // _PRODUCT_BYTES_PER_VERTEX)
    try:
        explored = explore_game(rule, world.grid, world.static_blocked, world.start_cell, None, phases,
                                max_states=max_vertices, max_bytes=max_bytes)
        letters = mission_letters(model, rule, explored, compiled)
        product = build_mission_product(explored, letters, compiled, max_vertices=budget)
        pgame, priority, entry, vertex_of, route, counters = _parity_of(product, compiled, max_bytes)
    except (ExplorationBudgetExceeded, ProductBudgetExceeded, _ParityTooLarge) as exc:
        return f"{exc}"
    # the stays: readings (and input vertices) over planner vertices of a phase that may end
    ev = np.maximum(product.vertex, 0)
    planner = (product.vertex >= 0) & (explored.kind(ev) == VERTEX_PLANNER)
    stay = planner & phases.may_end[np.where(planner, explored.phase(ev), phases.settled)]
    region = stay[vertex_of]
    owner = pgame.owner.copy()
    owner[region] = player
    if player == 1:  # the dual game: its player 0 is the environment, its parity shifted by one
        owner, shifted = 1 - owner, np.asarray(priority, dtype=np.int64) + 1
    else:
        shifted = priority
    game = GameGraph(owner=owner.astype(np.int8), indptr=pgame.indptr, indices=pgame.indices)
    try:
        contracted = contract_player0_regions(game, shifted, region, sources=[entry], max_work=budget)
    except ContractionBudgetExceeded as exc:
        return f"{exc}"
    par = solve_parity(contracted.game, contracted.priority)
    start = int(contracted.vertex_of_original[entry])
    winner = int(par.winner[start]) if player == 0 else 1 - int(par.winner[start])
    robot, env = (par.strategy[0], par.strategy[1]) if player == 0 else (par.strategy[1], par.strategy[0])
    return _LongPeriodGame(explored, product, pgame, priority, vertex_of, route, counters, contracted, winner,
                           robot, env, start)


def _free_robot(model, rule, compiled: CompiledMission, keep: int, max_vertices: int, max_bytes: int | None,
                counterexample: bool, infinite: str) -> MissionResult | str:
    """The robot made stronger: every period longer than ``keep`` moves ends when it chooses.

    The schedule of :func:`abstraction.phases.free_long_periods`: a real
    period of any length is one of the robot's choices there, and inside a
    long period the robot also chooses the inputs' valuations, so an
    environment that wins against it wins the real game.  The plays that
    never end a long period are no real plays: the parity game is solved
    with every stay in a long period contracted into one choice of the
    robot (:func:`solvers.contraction.contract_player0_regions`), which
    counts an endless stay as the robot's loss.  Otherwise why not (a
    str): it does not apply, passes its budget, or the environment does not win.
    """
    from abstraction.phases import free_long_periods

    solved = _long_period_game(model, rule, compiled, free_long_periods(model.spec.period, "paper", keep),
                               max_vertices, max_bytes, player=0)
    if isinstance(solved, str):
        return solved
    if solved.winner != 1:
        return "the environment does not win it"
    explored, product, route = solved.explored, solved.product, solved.route
    sizes = (f"{product.n_vertices:,} product vertices ({compiled.n_states:,} monitor states), "
             f"{solved.contracted.game.n_vertices:,} after contracting the long periods")
    ce = None
    if counterexample:
        path, cycle_at = _contracted_lasso(solved.contracted, solved.env_strategy, solved.start)
        ce = _report_play(product, path, cycle_at, solved.priority, solved.vertex_of, rule=rule, shortened=True)
    if not bool(getattr(rule, "exact", False)):
        return "its environment wins, but the kind's rule over-approximates the case"
    if ce is not None and not ce.real:
        return "its environment wins, but its play breaks the kind's own rule"
    return MissionResult(False, f"{infinite}; the environment wins even against a robot that ends every period "
                                f"longer than {keep:,} moves when it chooses (and chooses the inputs there), so it "
                                f"wins the real game: {route} on the product, {sizes}; the environment's "
                                "counter-strategy wins", route=route, compiled=compiled, product=product,
                         counterexample=ce, explored_vertices=explored.n_vertices,
                         product_vertices=product.n_vertices, product_edges=product.game.n_edges,
                         monitor_states=compiled.n_states)


def _waiting_robot(model, rule, compiled: CompiledMission, cap: int, max_vertices: int, max_bytes: int | None,
                   infinite: str) -> MissionResult | str:
    """The robot restricted, the environment made stronger: after ``cap`` moves of a longer period the robot
    stands still, and the environment chooses how long (and the inputs at every step).

    The schedule of :func:`abstraction.phases.waiting_long_periods`; the
    waits are the environment's and contracted (it may not wait for ever:
    the real period ends).  A real period's length is one of the
    environment's choices, so a robot that wins here wins the real game,
    playing its strategy and standing still through each wait
    (:func:`otg_games.missions.run_mission` ends the wait when the schedule
    does).  Otherwise why not (a str): it does not apply, passes its
    budget, or the robot does not win.
    """
    from abstraction.phases import waiting_long_periods

    solved = _long_period_game(model, rule, compiled, waiting_long_periods(model.spec.period, "paper", cap),
                               max_vertices, max_bytes, player=1)
    if isinstance(solved, str):
        return solved
    if solved.winner != 0:
        return "the robot does not win it"
    explored, product, route, contracted = solved.explored, solved.product, solved.route, solved.contracted
    pgame, pg, robot_strategy = solved.game, solved.counters, solved.robot_strategy
    # the robot's positional strategy on the parity game: the contracted one, read back (its vertices lie outside
    # the waits, which are the environment's)
    plays = np.full(pgame.n_vertices, NO_MOVE, dtype=np.int64)
    kept = contracted.vertex_of_original
    mine = np.flatnonzero((kept >= 0) & ~contracted.region & (pgame.owner == 0))
    choice = np.asarray(robot_strategy)[kept[mine]]
    ok = choice >= 0
    plays[mine[ok]] = contracted.origin[choice[ok]]
    if pg is not None:
        strategy = MissionStrategy(product, "parity", parity=(pg, plays))
    else:
        strategy = MissionStrategy(product, "cobuchi", positional=plays)
    strategy.waits = True
    sizes = (f"{product.n_vertices:,} product vertices ({compiled.n_states:,} monitor states), "
             f"{contracted.game.n_vertices:,} after contracting the waits")
    return MissionResult(True, f"{infinite}; the robot wins making the first {cap:,} moves of every longer period "
                               "and then standing still for as long as the environment chooses (which also chooses "
                               f"the inputs meanwhile), so it wins the real game, playing that: {route} on the "
                               f"product, {sizes}", route=route, compiled=compiled, product=product,
                         strategy=strategy, explored_vertices=explored.n_vertices,
                         product_vertices=product.n_vertices, product_edges=product.game.n_edges,
                         monitor_states=compiled.n_states)


def _parity_of(product: MissionProduct, compiled: CompiledMission, max_bytes: int | None = None):
    """The mission's condition as one parity game over the product: (game, priority, entry, vertex_of, route,
    the GR1ParityGame it is, or None when it is the product itself)."""
    game = product.game
    assume = product.justice("assumption")
    guarantee = product.justice("guarantee")
    if not compiled.guarantee_persist:
        _check_parity_fits(game, len(assume), len(guarantee), max_bytes, product)
        pg = gr1_parity_game(game, assume, guarantee)
        return pg.game, pg.priority, pg.entry(product.initial), pg.vertex_of, "gr1 (parity)", pg
    rejecting = product.persist_fails()
    if assume and guarantee:
        _check_parity_fits(game, len(assume), len(guarantee) * (len(assume) + 1) * 3, max_bytes, product)
        pp = gr1_persistence_parity_game(game, assume, guarantee, rejecting)
        return pp.game, pp.priority, pp.entry(product.initial), pp.vertex_of, "parity", pp
    if assume:
        _check_parity_fits(game, 0, len(assume) + 1, max_bytes, product)
        pg = gr1_parity_game(game, [], [*assume, rejecting])
        priority = np.where(pg.priority == 2, 1, 0).astype(np.int64)
        return pg.game, priority, pg.entry(product.initial), pg.vertex_of, "parity", pg
    if not guarantee:
        priority = np.where(rejecting, 1, 0).astype(np.int64)
        return game, priority, product.initial, np.arange(game.n_vertices), "cobuchi (parity)", None
    _check_parity_fits(game, 0, len(guarantee), max_bytes, product)
    pg = gr1_parity_game(game, [], guarantee)
    priority = np.maximum(pg.priority, 3 * rejecting[pg.vertex_of])
    return pg.game, priority, pg.entry(product.initial), pg.vertex_of, "parity", pg


def _contracted_lasso(contracted, env_strategy, start: int) -> tuple[list[int], int]:
    """A lasso of the contracted game (the environment on its strategy, the robot on its first choice), expanded
    into the original game's vertices: (path, index where the cycle starts, -1 when it ends)."""
    game = contracted.game
    seen: dict[int, int] = {}
    steps: list[int] = []
    v = int(start)
    while v not in seen:
        seen[v] = len(steps)
        steps.append(v)
        succ = game.successors(v)
        if succ.shape[0] == 0:
            break
        nxt = int(env_strategy[v]) if game.owner[v] == 1 else NO_MOVE
        v = nxt if nxt >= 0 else int(succ[0])
    ended = game.successors(steps[-1]).shape[0] == 0
    cycle_from = -1 if ended else seen[v]
    path: list[int] = []
    cycle_at = -1
    for k, u in enumerate(steps):
        if k == cycle_from:
            cycle_at = len(path)
        level = int(contracted.level[u])
        if level >= 0:  # a stay: its walk in the original game, to the exit the play takes next
            after = steps[k + 1] if k + 1 < len(steps) else v
            path.extend(contracted.stay(int(contracted.origin[u]), level, int(contracted.origin[after])))
        elif contracted.region[int(contracted.origin[u])]:
            continue  # an entry: its stay follows
        else:
            path.append(int(contracted.origin[u]))
    return path, cycle_at


class _ParityTooLarge(RuntimeError):
    """A counter product as a parity game would not fit the memory ceiling (refused before it is built)."""


def _held_bytes(product: MissionProduct | None) -> int:
    """What the explored game and the product keep while a counter product is built: four times their arrays (the
    row tables' hashes, the letters, a solver's result)."""
    if product is None:
        return 0
    explored = product.explored
    return 4 * (product.game.nbytes + product.table.rows.nbytes + explored.game.nbytes + explored.rows.nbytes)


def _check_parity_fits(game, n_assumptions: int, n_guarantees: int, max_bytes: int | None,
                       product: MissionProduct | None = None) -> None:
    """Refuse (raise :class:`_ParityTooLarge`) a counter product whose parity game, solved, would pass ``max_bytes``
    beside what ``product`` holds."""
    from solvers import gr1_parity_game_bytes

    need = gr1_parity_game_bytes(game, n_assumptions, n_guarantees) + _held_bytes(product)
    if max_bytes is not None and need > max_bytes:
        raise _ParityTooLarge(f"its counter product as a parity game, solved, needs about {need / 2**30:.2f} GiB "
                              f"(an upper bound), over the ceiling of {max_bytes / 2**30:.2f} GiB")


def gr1_violating_lasso(game, assume: list[np.ndarray], guarantee: list[np.ndarray], env_region: np.ndarray,
                        initial: int) -> tuple[list[int], int]:
    """A play from ``initial`` inside the environment's GR(1) winning region that the robot loses, the robot on its
    first move everywhere: (vertices, index where its cycle starts, or -1 when it ends at a dead end of the robot).

    The robot's positional strategy "first successor" is one of its strategies, so the environment, which wins
    against all, wins against it: with the robot's moves fixed the game is a graph, and a losing play is a path to
    one of the robot's dead ends or a lasso whose cycle meets every assumption set and misses some guarantee set
    (strongly connected components, one search per guarantee).  Linear in the graph: no counter product.

    Parameters
    ----------
    game : GameGraph
        The product game.
    assume, guarantee : list of bool[n]
        Justice sets.
    env_region : bool[n]
        The environment's winning region (a trap for the robot), holding ``initial``.
    initial : int
        Where the play starts.

    Returns
    -------
    list of int, int
    """
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import breadth_first_order, connected_components

    n = game.n_vertices
    src = np.repeat(np.arange(n, dtype=np.int64), np.diff(game.indptr))
    dst = game.indices.astype(np.int64)
    first = np.zeros(src.shape[0], dtype=bool)
    has = np.diff(game.indptr) > 0
    first[game.indptr[:-1][has]] = True
    keep = env_region[src] & env_region[dst] & ((game.owner[src] == 1) | first)
    s_all, d_all = src[keep], dst[keep]

    def restricted(mask: np.ndarray | None):
        ok = slice(None) if mask is None else (mask[s_all] & mask[d_all])
        s, d = s_all[ok], d_all[ok]
        return csr_matrix((np.ones(s.shape[0], dtype=np.int8), (s, d)), shape=(n, n))

    graph = restricted(None)

    def path_to(start: int, targets: np.ndarray, g=graph) -> list[int] | None:
        order, pred = breadth_first_order(g, start, directed=True, return_predecessors=True)
        hit = order[targets[order]]
        if not hit.shape[0]:
            return None
        v, out = int(hit[0]), []
        while v != start:
            out.append(v)
            v = int(pred[v])
        return [start] + out[::-1]

    def cycle_through(c: int, legs: list[np.ndarray], g) -> list[int]:
        """A closed walk from ``c`` back to ``c`` (at least one edge) meeting each set of ``legs`` in turn."""
        walk, at = [c], c
        for targets in legs:
            leg = path_to(at, targets, g)
            walk.extend(leg[1:])
            at = walk[-1]
        row = g.indices[g.indptr[at]:g.indptr[at + 1]]
        if at == c and len(walk) == 1:  # no leg moved: one step out, then back
            walk.append(int(row[0]))
            at = walk[-1]
        if at != c:
            walk.extend(path_to(at, np.eye(1, n, c, dtype=bool)[0], g)[1:])
        return walk

    reach = np.zeros(n, dtype=bool)
    reach[breadth_first_order(graph, initial, directed=True, return_predecessors=False)] = True
    dead = reach & (np.diff(game.indptr) == 0) & (game.owner == 0)
    if dead.any():
        return path_to(initial, dead), -1
    for g_set in guarantee or [np.zeros(n, dtype=bool)]:
        allowed = reach & ~g_set
        sub = restricted(allowed)
        n_comp, label = connected_components(sub, directed=True, connection="strong")
        sizes = np.bincount(label[allowed], minlength=n_comp)
        cyclic = sizes > 1
        cyclic[label[allowed & (np.asarray(sub.diagonal()) > 0)]] = True
        for a in assume:
            has = np.zeros(n_comp, dtype=bool)
            has[label[allowed & a]] = True
            cyclic &= has
        found = np.flatnonzero(cyclic)
        if not found.shape[0]:
            continue
        inside = allowed & (label == found[0])
        entry_path = path_to(initial, inside)
        c = entry_path[-1]
        cycle = cycle_through(c, [inside & a for a in assume], restricted(inside))
        return entry_path[:-1] + cycle[:-1], len(entry_path) - 1
    raise AssertionError("the environment wins but no play of the robot's first moves loses (a solver bug)")


def _solve_product(product: MissionProduct, compiled: CompiledMission, rule, model, want_counterexample: bool,
                   max_bytes: int | None = None) -> MissionResult:
    try:
        return _solve_product_within(product, compiled, rule, model, want_counterexample, max_bytes)
    except _ParityTooLarge as exc:
        return MissionResult(None, f"the mission's product ({product.n_vertices:,} vertices) is built, but {exc}",
                             compiled=compiled, product=product)


def _solve_product_within(product: MissionProduct, compiled: CompiledMission, rule, model, want_counterexample: bool,
                          max_bytes: int | None) -> MissionResult:
    game = product.game
    assume = product.justice("assumption")
    guarantee = product.justice("guarantee")
    exact = bool(getattr(rule, "exact", False))
    sizes = f"{product.n_vertices:,} product vertices ({compiled.n_states:,} monitor states)"
    if not compiled.guarantee_persist:
        sol = solve_gr1(game, assume, guarantee)
        won = bool(sol.region0[product.initial])
        route = "gr1"
        strategy = MissionStrategy(product, route, gr1=sol) if won else None
        counter_game = None
        lasso = None
        if not won and want_counterexample:
            lasso = gr1_violating_lasso(game, assume, guarantee, ~sol.region0, product.initial)
    else:
        rejecting = product.persist_fails()
        if assume and guarantee:
            # (/\ G F A_i) -> (/\ G F G_j & F G P): a Streett condition, two nested counter products
            _check_parity_fits(game, len(assume), len(guarantee) * (len(assume) + 1) * 3, max_bytes, product)
            pg = gr1_persistence_parity_game(game, assume, guarantee, rejecting)
            priority = pg.priority
            par = solve_parity(pg.game, priority)
            entry = pg.entry(product.initial)
            won = bool(par.winner[entry] == 0)
            route = "parity"
            strategy = MissionStrategy(product, route, parity=(pg, par.strategy[0])) if won else None
            counter_game = (pg.game, priority, par.strategy[1], entry, pg.vertex_of)
        elif assume:
            # (/\ G F A_i) -> F G P is won by the robot iff the environment fails its generalized Buchi condition
            # G F A_1 & ... & G F A_m & G F !P: a round-robin counter over those sets, priority 1 where a round ends
            _check_parity_fits(game, 0, len(assume) + 1, max_bytes, product)
            pg = gr1_parity_game(game, [], [*assume, rejecting])
            priority = np.where(pg.priority == 2, 1, 0).astype(np.int64)
            par = solve_parity(pg.game, priority)
            entry = pg.entry(product.initial)
            won = bool(par.winner[entry] == 0)
            route = "parity"
            strategy = MissionStrategy(product, route, parity=(pg, par.strategy[0])) if won else None
            counter_game = (pg.game, priority, par.strategy[1], entry, pg.vertex_of)
        elif not guarantee:
            sol = solve_cobuchi(game, rejecting)
            won = bool(sol.winner[product.initial] == 0)
            route = "cobuchi"
            strategy = MissionStrategy(product, route, positional=sol.strategy[0]) if won else None
            priority = np.where(rejecting, 1, 0).astype(np.int64)
            counter_game = (game, priority, sol.strategy[1], product.initial, np.arange(game.n_vertices))
        else:
            _check_parity_fits(game, 0, len(guarantee), max_bytes, product)
            pg = gr1_parity_game(game, [], guarantee)
            priority = np.maximum(pg.priority, 3 * rejecting[pg.vertex_of])
            par = solve_parity(pg.game, priority)
            entry = pg.entry(product.initial)
            won = bool(par.winner[entry] == 0)
            route = "parity"
            strategy = MissionStrategy(product, route, parity=(pg, par.strategy[0])) if won else None
            counter_game = (pg.game, priority, par.strategy[1], entry, pg.vertex_of)
    if won:
        return MissionResult(True, f"realizable: {route} on the explicit product, {sizes}", route=route,
                             compiled=compiled, product=product, strategy=strategy)
    ce = None
    if want_counterexample and counter_game is not None:
        ce = _counterexample(product, *counter_game, rule=rule, model=model)
    elif want_counterexample and not compiled.guarantee_persist:
        path, cycle_at = lasso
        ce = _report_play(product, path, cycle_at, np.ones(game.n_vertices, dtype=np.int64), np.arange(game.n_vertices),
                          rule=rule)
    real = ce is not None and ce.real
    if not exact or (want_counterexample and not real):
        why = "its face over-approximates the case" if not exact else "its play breaks the kind's own rule"
        return MissionResult(None, f"the environment wins the product game ({sizes}), but {why}, so that is no "
                                   "proof", route=route, compiled=compiled, product=product, counterexample=ce)
    return MissionResult(False, f"unrealizable: {route} on the explicit product, {sizes}; the environment's "
                                "counter-strategy wins", route=route, compiled=compiled, product=product,
                         counterexample=ce)


def _counterexample(product: MissionProduct, game, priority, env_strategy, entry: int, vertex_of, *, rule, model
                    ) -> MissionCounterexample:
    """A lasso play: the environment on its strategy, the robot on its first move everywhere."""
    seen: dict[int, int] = {}
    path: list[int] = []
    v = int(entry)
    while v not in seen:
        seen[v] = len(path)
        path.append(v)
        succ = game.successors(v)
        if succ.shape[0] == 0:
            break
        if game.owner[v] == 1:
            nxt = int(env_strategy[v])
            v = nxt if nxt >= 0 else int(succ[0])
        else:
            v = int(succ[0])
    ended = game.successors(path[-1]).shape[0] == 0
    return _report_play(product, path, -1 if ended else seen[v], priority, vertex_of, rule=rule)


def _report_play(product: MissionProduct, path: list[int], cycle_at: int, priority, vertex_of, *, rule,
                 shortened: bool = False) -> MissionCounterexample:
    """The counterexample of a play of a game over the product (``vertex_of``: its vertex -> product vertex):
    checked to violate the mission on ``priority``, its readings, and whether every change replays."""
    ended = cycle_at < 0
    pv = [int(vertex_of[p]) for p in path]
    if ended:
        last = pv[-1]
        why = ("a guarantee's safety or initial condition fails" if last == ROBOT_LOSES else
               "the robot has no move")
        if last == ENV_LOSES:
            raise AssertionError("the counter-strategy's play ends at an assumption's failure")  # a solver bug
    else:
        top = int(max(priority[p] for p in path[cycle_at:]))
        if top % 2 == 0:
            raise AssertionError("the counter-strategy's cycle is won by the robot")  # a solver bug
        why = ("the cycle meets every assumption but misses a guarantee's justice" if top == 1 else
               "the cycle leaves a persistence guarantee's region")
    # the readings along the play: the robot's cell, obstacles and inputs per step
    readings = [(k, p) for k, p in enumerate(pv) if p >= 2 and product.reading[p]]
    explored = product.explored
    cells = [int(explored.cell([product.vertex[p]])[0]) for _, p in readings]
    words = [explored.words([product.vertex[p]])[0] for _, p in readings]
    occ = np.asarray(rule.occupancy(np.array(words).reshape(-1, explored.n_words)), dtype=bool) if words else \
        np.zeros((0, 0), bool)
    obstacles = [np.flatnonzero(o).tolist() for o in occ]
    inputs = _valuations(product, readings)
    cycle_start = -1 if ended else next((i for i, (k, _) in enumerate(readings) if k >= cycle_at), len(readings))
    real = _replays(rule, cells, words)
    return MissionCounterexample(cells, obstacles, inputs, cycle_start, why, real, words, shortened)


def _valuations(product: MissionProduct, readings) -> list[int]:
    """The inputs' valuation at every reading of a play: the one whose reading leads to the next state."""
    compiled = product.compiled
    k = len(compiled.inputs)
    if not k:
        return [0] * len(readings)
    out = []
    q_prev = compiled.initial_state
    for _, p in readings:
        q_new, robot, env = compiled.read_every_input(q_prev, product.letters[int(product.vertex[p])])
        fits = np.flatnonzero((q_new == product.state[p]) & ~robot & ~env)
        out.append(int(fits[0]) if fits.shape[0] else -1)
        q_prev = int(product.state[p])
    return out


def _replays(rule, cells, words) -> bool:
    """Every change along the play passes the kind's own rule (a real rule judges it; a face rule cannot)."""
    if not bool(getattr(rule, "exact", False)):
        return False
    judge = getattr(rule, "judge", None)
    if judge is None:
        return True  # an exact rule without a judge: its moves are the kind's by construction
    context = rule.start_context()
    n_change = 0
    for k in range(1, len(cells)):
        if not (words[k] == words[k - 1]).all():
            n_change += 1
            violation, _, context = judge(words[k - 1], words[k], list(cells[: k + 1]), context, n_change)
            if violation is not None:
                return False
    return True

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
   The bounding games are :mod:`cases.missions.long_periods`.
2. The product with the mission's monitor (:mod:`cases.missions.product`).
3. The solver of the condition (:mod:`cases.missions.conditions`):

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
counter) that :class:`cases.missions.results.MissionStrategy` plays.
Unrealizable: a lasso the environment plays against the robot's first
moves (:mod:`cases.missions.counterexample`: for GR(1) found on the
product graph, otherwise by the environment's counter-strategy on the
counter product), checked to violate the mission and, change by change,
against the kind's own rule (:meth:`cases.CaseKind.check_change`): a
counterexample is *real* only when every change of it passes.

Work is counted in vertices (the explored game's and the product's), so
the same input gives the same answer on every machine.
"""

from __future__ import annotations

import time

import numpy as np

from abstraction import InputError
from abstraction.exploration import VERTEX_PLANNER, ExplorationBudgetExceeded, explore_game
from abstraction.phases import build_phases
from cases.missions.compile import CompiledMission, compile_mission
from cases.missions.conditions import solve_product
from cases.missions.letters import mission_letters
from cases.missions.long_periods import solve_infinite_schedule
from cases.missions.product import PRODUCT_BYTES_PER_VERTEX, ProductBudgetExceeded, build_mission_product
from cases.missions.results import MissionResult
from cases.missions.spec import Mission, MissionError

__all__ = ["solve_mission", "mission_phases", "reach_goal_only", "PAPER_SCHEDULE_CAP", "DEFAULT_MISSION_VERTICES"]

#: Under the paper's schedule, periods up to this many moves are kept whole.
PAPER_SCHEDULE_CAP = 1024
#: Changes tried beyond the rule's count to settle (its candidates may run out before its cap).
_EXTRA_CHANGES = 1
#: Default budget of vertices, for the explored game and for the product each.
DEFAULT_MISSION_VERTICES = 20_000_000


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
        return solve_infinite_schedule(model, rule, compiled, restricted, max_vertices, max_bytes, counterexample, t0)
    letters = mission_letters(model, rule, explored, compiled)
    budget = max_vertices if max_bytes is None else min(max_vertices, max_bytes // PRODUCT_BYTES_PER_VERTEX)
    try:
        product = build_mission_product(explored, letters, compiled, max_vertices=budget)
    except ProductBudgetExceeded as exc:
        return MissionResult(None, f"{exc} (monitor: {compiled.n_states:,} states)", compiled=compiled,
                             explored_vertices=explored.n_vertices, monitor_states=compiled.n_states,
                             seconds=time.perf_counter() - t0)
    result = solve_product(product, compiled, rule, model, counterexample, max_bytes)
    result.explored_vertices = explored.n_vertices
    result.product_vertices = product.n_vertices
    result.product_edges = product.game.n_edges
    result.monitor_states = compiled.n_states
    result.seconds = time.perf_counter() - t0
    return result

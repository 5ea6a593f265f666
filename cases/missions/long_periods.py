"""Missions under the paper's schedule when the environment never settles: three finite games that bound it.

The periods grow without bound (T <- T * i), so the game is infinite;
each of these finite games gives a real answer when it decides:

* the robot *restricted* (:func:`waiting_robot`): after the kept moves of
  a longer period it stands still as long as the environment chooses
  (which picks the inputs meanwhile; :func:`abstraction.phases.waiting_long_periods`):
  its win is a real win, played so;
* the environment restricted (:func:`frozen_environment`), where "no
  change" is always one of the rule's moves: its first changes, then
  standing still: its win, with a counterexample that replays, is real;
* the robot made *stronger* (:func:`stronger_robot`): every longer period
  ends when it chooses, and it picks the inputs there
  (:func:`abstraction.phases.free_long_periods`): the environment's win
  there is a real win.

A period that may end is a region its owner may not stay in for ever,
each stay contracted into one choice
(:func:`solvers.contraction.contract_player0_regions`).

>>> # used by cases.missions.solve.solve_mission; see its tests
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from abstraction.exploration import VERTEX_PLANNER, ExplorationBudgetExceeded, ExploredGame, explore_game
from abstraction.phases import build_phases
from cases.missions.compile import CompiledMission
from cases.missions.conditions import ParityTooLarge, parity_game_of, solve_product
from cases.missions.counterexample import follow_strategy, report_play
from cases.missions.letters import mission_letters
from cases.missions.product import PRODUCT_BYTES_PER_VERTEX, MissionProduct, ProductBudgetExceeded, \
    build_mission_product
from cases.missions.results import MissionResult, MissionStrategy
from solvers import NO_MOVE, solve_parity

__all__ = ["solve_infinite_schedule", "waiting_robot", "frozen_environment", "stronger_robot"]


def solve_infinite_schedule(model, rule, compiled: CompiledMission, why: str, max_vertices: int, max_bytes: int | None,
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
    for name, route in (("the waiting robot's game", lambda: waiting_robot(model, rule, compiled, cap, max_vertices,
                                                                           max_bytes, infinite)),
                        ("the frozen environment's", lambda: frozen_environment(
                            model, rule, compiled, build_phases(spec.period, "paper", cap), max_vertices, max_bytes,
                            counterexample, infinite)),
                        ("the stronger robot's", lambda: stronger_robot(model, rule, compiled, cap, max_vertices,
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


def frozen_environment(model, rule, compiled: CompiledMission, phases, max_vertices: int, max_bytes: int | None,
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
        budget = max_vertices if max_bytes is None else min(max_vertices, max_bytes // PRODUCT_BYTES_PER_VERTEX)
        product = build_mission_product(explored, letters, compiled, max_vertices=budget)
    except (ExplorationBudgetExceeded, ProductBudgetExceeded) as exc:
        return f"{exc}"
    result = solve_product(product, compiled, rule, model, counterexample, max_bytes)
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
class LongPeriodGame:
    """A mission's parity game whose long periods' stays are contracted (:func:`long_period_game`)."""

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


def long_period_game(model, rule, compiled: CompiledMission, phases, max_vertices: int, max_bytes: int | None,
                      player: int) -> LongPeriodGame | str:
    """The mission's parity game on ``phases`` with the long periods' stays (its ``may_end`` phases) given to
    ``player`` and contracted (:func:`solvers.contraction.contract_player0_regions`; player 1's through the dual
    game), so that ``player`` may not stay in one for ever.  Why not (a str) under a constant period or past a
    budget."""
    from solvers import GameGraph
    from solvers.contraction import ContractionBudgetExceeded, contract_player0_regions

    if model.spec.schedule != "paper":
        return "does not apply (a constant period)"
    world = model.world
    budget = max_vertices if max_bytes is None else min(max_vertices, max_bytes // PRODUCT_BYTES_PER_VERTEX)
    try:
        explored = explore_game(rule, world.grid, world.static_blocked, world.start_cell, None, phases,
                                max_states=max_vertices, max_bytes=max_bytes)
        letters = mission_letters(model, rule, explored, compiled)
        product = build_mission_product(explored, letters, compiled, max_vertices=budget)
        pgame, priority, entry, vertex_of, route, counters = parity_game_of(product, compiled, max_bytes)
    except (ExplorationBudgetExceeded, ProductBudgetExceeded, ParityTooLarge) as exc:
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
    return LongPeriodGame(explored, product, pgame, priority, vertex_of, route, counters, contracted, winner,
                           robot, env, start)


def stronger_robot(model, rule, compiled: CompiledMission, keep: int, max_vertices: int, max_bytes: int | None,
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

    solved = long_period_game(model, rule, compiled, free_long_periods(model.spec.period, "paper", keep),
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
        path, cycle_at = contracted_lasso(solved.contracted, solved.env_strategy, solved.start)
        ce = report_play(product, path, cycle_at, solved.priority, solved.vertex_of, rule=rule, shortened=True)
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


def waiting_robot(model, rule, compiled: CompiledMission, cap: int, max_vertices: int, max_bytes: int | None,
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

    solved = long_period_game(model, rule, compiled, waiting_long_periods(model.spec.period, "paper", cap),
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


def contracted_lasso(contracted, env_strategy, start: int) -> tuple[list[int], int]:
    """A lasso of the contracted game (the environment on its strategy, the robot on its first choice), expanded
    into the original game's vertices: (path, index where the cycle starts, -1 when it ends)."""
    steps, cycle_from, v = follow_strategy(contracted.game, env_strategy, start)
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

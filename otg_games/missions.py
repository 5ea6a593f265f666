"""Missions played on the go: the winning strategy with memory, step by step, against a simulated environment.

:func:`solve_scenario_mission` decides a mission on a scenario
(:func:`cases.missions.solve.solve_mission`); :func:`run_mission` plays its
strategy in the simulator for ``max_steps`` steps (or until a finite
mission, made only of "eventually" goals, is accomplished) and records a
:class:`otg_games.trace.Trace` whose ``mission`` report says what the run
achieved (and keeps the regions, so ``otg plot`` draws them from the saved
trace): every region entered, in order, the visits per region, how often
each guarantee's justice set was met, and the violations (a winning
strategy has none: the report is checked, not assumed).

Every step the strategy moves the robot (one cell or a stay); every ``T``
steps (the schedule's) the environment changes, then it chooses the
mission's inputs; the monitor reads the new state; the strategy finds its
vertex of the product (the simulator's state must be one the game knows,
else the run stops with an error that says so).

Environments (``environment=``):

* ``"random"`` (default): the kind's own simulator (the paper's random
  process, or a registered kind's ``step``) and uniformly random inputs;
* ``"adversary"``: at every change and every input choice, among the moves
  the kind's rule allows, the one that leaves the robot farthest from its
  next guarantee by the strategy's own measure (its GR(1) rank), or, with
  probability :data:`ADVERSARY_RANDOM_SHARE`, a uniformly random legal move,
  so that liveness assumptions ("the mover returns to its box infinitely
  often") hold with probability one; the chosen move is realised in the
  simulator by the kind's rule (:meth:`state_of`).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from abstraction import InputError, check_seed, check_whole_number
from cases import CaseSpec, World, build_case, next_period
from cases.env_state import EnvState
from cases.missions.product import TAG_INPUT
from cases.missions.results import MissionResult
from cases.missions.solve import solve_mission
from cases.missions.spec import Mission
from otg_games.trace import Outcome, Trace

__all__ = ["run_mission", "solve_scenario_mission", "counterexample_trace", "ADVERSARY_RANDOM_SHARE",
           "MISSION_ENVIRONMENTS"]

#: The share of an adversary's choices made at random (keeps liveness assumptions true with probability one).
ADVERSARY_RANDOM_SHARE = 0.2
#: The environments :func:`run_mission` can play against.
MISSION_ENVIRONMENTS = ("random", "adversary")


def solve_scenario_mission(world: World, case: CaseSpec, mission: Mission, *, max_gib: float | None = None,
                           max_work: int | None = None, playable: bool = False) -> MissionResult:
    """Decide ``mission`` on the scenario (``world``, ``case``).

    Parameters
    ----------
    world : World
        The world.
    case : CaseSpec
        The case (every kind, both schedules).
    mission : Mission
        The mission.
    max_gib : float, optional
        Memory ceiling in GiB (default 4).
    max_work : int, optional
        Budget of vertices (default :data:`cases.missions.solve.DEFAULT_MISSION_VERTICES`).
    playable : bool
        Decide on the explicit product, whose strategy :func:`run_mission`
        plays, also for ``F goal`` (which the kind's methods decide faster,
        without a mission strategy).

    Returns
    -------
    MissionResult

    Examples
    --------
    >>> from cases import build_world, build_case_spec
    >>> from cases.missions import build_mission
    >>> world = build_world(bounds=[[0, 1.2], [0, 0.8]], h=0.2, start=[0.1, 0.1], goal=[1.1, 0.7])
    >>> m = build_mission(world, regions={"a": [[0, 0.4], [0, 0.4]]}, patrol=["a", "goal"])
    >>> solve_scenario_mission(world, build_case_spec(world, "static"), m).realizable
    True
    """
    from cases.missions.solve import DEFAULT_MISSION_VERTICES

    model = build_case(world, case)
    max_bytes = int((4.0 if max_gib is None else max_gib) * 2**30)
    budget = DEFAULT_MISSION_VERTICES if max_work is None else check_whole_number(max_work, "max_work")
    return solve_mission(model, mission, max_vertices=budget, max_bytes=max_bytes, use_registry=not playable)


def _finite(compiled) -> bool:
    """Only "eventually" goals (reach, sequence, until) and nothing to keep: done once all are met."""
    return (not compiled.assumption_justice and not compiled.guarantee_now and not compiled.guarantee_next
            and not compiled.guarantee_persist and bool(compiled.guarantee_justice)
            and all(how == "monitor" and compiled.monitors[k].shape in ("seen", "sequence", "until")
                    for how, k in compiled.guarantee_justice))


class _Reporter:
    """What the run achieved, read off every step's letter."""

    def __init__(self, compiled) -> None:
        self.compiled = compiled
        self.regions = list(compiled.mission.regions)
        self.inside = {name: False for name in self.regions}
        self.visits: list[dict[str, Any]] = []
        self.counts = {name: 0 for name in self.regions}
        self.justice_hits = [0] * len(compiled.guarantee_justice)
        self.violations: list[dict[str, Any]] = []

    def step(self, t: int, q: int, base: np.ndarray, robot_fail: bool, env_fail: bool) -> None:
        col = {name: k for k, name in enumerate(self.compiled.base_atoms)}
        for name in self.regions:
            now = bool(base[col[name]])
            if now and not self.inside[name]:
                self.visits.append({"region": name, "step": t})
                self.counts[name] += 1
            self.inside[name] = now
        sets = self.compiled.justice("guarantee", np.array([q]), base[None, :])
        for k, s in enumerate(sets):
            self.justice_hits[k] += int(s[0])
        if robot_fail:
            self.violations.append({"step": t, "what": "a guarantee's safety or initial condition failed"})
        if env_fail:
            self.violations.append({"step": t, "what": "the environment broke an assumption's safety"})

    def report(self, steps: int, text: str, environment: str) -> dict[str, Any]:
        names = [_justice_text(self.compiled, k) for k in range(len(self.compiled.guarantee_justice))]
        regions = {name: box.tolist() for name, box in self.compiled.mission.regions.items()}
        return {"mission": text, "environment": environment, "steps": steps, "regions": regions, "visits": self.visits,
                "visit_counts": self.counts,
                "justice": [{"guarantee": n, "met": h} for n, h in zip(names, self.justice_hits)],
                "violations": self.violations}


def _justice_text(compiled, k: int) -> str:
    how, what = compiled.guarantee_justice[k]
    if how == "formula":
        return f"G F {what}"
    mon = compiled.monitors[what]
    if mon.shape == "pending":
        return f"G ({mon.parts[0]} -> F {mon.parts[1]})"
    if mon.shape == "seen":
        return f"F {mon.parts[0]}"
    if mon.shape == "sequence":
        return "F (" + " then ".join(str(p) for p in mon.parts) + ")"
    return f"{mon.parts[0]} U {mon.parts[1]}"


def run_mission(world: World, case: CaseSpec, mission: Mission | None = None, *, result: MissionResult | None = None,
                seed: int | None = 0, max_steps: int = 1000, environment: str = "random",
                max_gib: float | None = None) -> Trace:
    """Play a mission's winning strategy on the go (module docstring).

    Parameters
    ----------
    world : World
        The world.
    case : CaseSpec
        The case.
    mission : Mission, optional
        The mission (solved here unless ``result`` is given).
    result : MissionResult, optional
        A realizable verdict of :func:`solve_scenario_mission` on this scenario.
    seed : int or None
        Seeds the environment's randomness.
    max_steps : int
        Steps to play (an infinite mission runs for exactly this many).
    environment : {"random", "adversary"}
        Who moves the environment.
    max_gib : float, optional
        Memory ceiling of the game (when solved here).

    Returns
    -------
    Trace
        Its ``mission`` field is the report.

    Raises
    ------
    InputError
        When the mission is not realizable (no strategy to play), for a bad
        argument, or when the simulator reaches a state the game does not know.

    Examples
    --------
    >>> from cases import build_world, build_case_spec
    >>> from cases.missions import build_mission
    >>> world = build_world(bounds=[[0, 1.2], [0, 0.8]], h=0.2, start=[0.1, 0.1], goal=[1.1, 0.7])
    >>> m = build_mission(world, regions={"a": [[0, 0.4], [0, 0.4]]}, patrol=["a", "goal"])
    >>> trace = run_mission(world, build_case_spec(world, "static"), m, max_steps=20)
    >>> trace.mission["visit_counts"]["a"] >= 3, trace.mission["violations"]
    (True, [])
    """
    seed = check_seed(seed)
    max_steps = check_whole_number(max_steps, "max_steps")
    if environment not in MISSION_ENVIRONMENTS:
        raise InputError(f"environment must be one of {', '.join(MISSION_ENVIRONMENTS)}, got {environment!r}")
    if result is None:
        if mission is None:
            raise InputError("run_mission needs a mission or a solved result")
        result = solve_scenario_mission(world, case, mission, max_gib=max_gib, playable=True)
    elif result.realizable and result.strategy is None and result.compiled is not None:
        # decided by the reachability methods (F goal): the explicit product gives the strategy to play
        result = solve_scenario_mission(world, case, result.compiled.mission, max_gib=max_gib, playable=True)
    if result.realizable is not True or result.strategy is None:
        raise InputError(f"the mission has no strategy to play: {result.reason}")
    strategy = result.strategy
    product = strategy.product
    compiled = product.compiled
    explored = product.explored
    model = build_case(world, case)
    from cases.methods.explicit import explicit_rule_of

    rule = explicit_rule_of(model)
    rng = np.random.default_rng(seed)
    trace = Trace(world=world.name, rules=world.rules, case=case.kind, planner="game (mission)", seed=seed,
                  period=case.period, schedule=case.schedule)
    started = time.perf_counter()
    state = model.reset()
    cell = int(world.start_cell)
    covered = [cell]
    changes, moves_since, period, i = 0, 0, case.period, 1
    n_inputs = len(compiled.inputs)
    reporter = _Reporter(compiled)
    phases = explored.phases

    def record(st: EnvState) -> None:
        occ = model.occupancy(st)
        trace.env_states.append(st.to_json())
        trace.obstacles.append(np.flatnonzero(occ).tolist())

    def locate(st: EnvState) -> int:
        words = np.asarray(rule.encode(st), dtype=np.uint64)
        settled = bool(rule.settled(words[None, :])[0])
        phase = phases.settled if settled else phases.phase_at(changes, moves_since)
        hist = np.zeros(world.grid.n_cells, dtype=bool)
        hist[np.asarray(covered, dtype=np.int64)] = True
        v = explored.planner_vertex(cell, phase, words, hist)
        if v < 0:
            raise InputError(f"step {trace.steps}: the simulator reached a state the mission's game does not know "
                             "(the kind's rule and its simulator disagree)")
        return v

    def pick_inputs(v: int, q: int) -> int:
        if not n_inputs:
            return 0
        if environment == "adversary" and rng.random() >= ADVERSARY_RANDOM_SHARE:
            q_new, robot, env = compiled.read_every_input(q, product.letters[v])
            scores = []
            for k in range(q_new.shape[0]):
                pv_k = product.find(v, int(q_new[k])) if not (robot[k] or env[k]) else -1
                scores.append(-1 if pv_k < 0 else _badness(strategy, pv_k, memory))
            return int(np.argmax(scores))
        return int(rng.integers(0, 1 << n_inputs))

    def read(v: int, q: int) -> tuple[int, int]:
        valuation = pick_inputs(v, q)
        q_new, robot_fail, env_fail = compiled.read(np.array([q]), product.letters[[v]], np.array([valuation]))
        reporter.step(trace.steps, int(q_new[0]), product.letters[v], bool(robot_fail[0]), bool(env_fail[0]))
        return int(q_new[0]), bool(robot_fail[0] or env_fail[0])

    memory: Any = 0
    record(state)
    trace.cells.append(cell)
    trace.positions.append(world.grid.flat_centre(cell).tolist())
    trace.env_index.append(0)
    v = locate(state)
    q, failed = read(v, compiled.initial_state)
    pv = product.find(v, q)
    memory = strategy.initial_memory(pv) if pv >= 0 else 0
    finite = _finite(compiled)
    outcome, message = Outcome.STEP_LIMIT, f"the mission held for {max_steps} steps"
    while True:
        if failed or pv < 0:
            outcome, message = Outcome.COLLISION, "the mission was violated (see the report)"
            break
        if finite and _accomplished(compiled, product.state[pv]):
            outcome, message = Outcome.REACHED, "mission accomplished"
            break
        if trace.steps >= max_steps:
            break
        if strategy.waits and _waiting(explored, int(product.vertex[pv])):
            # a long period's wait: the robot stands still, and the schedule (not the strategy) ends the period
            nxt = _wait_move(product, pv, ends=moves_since + 1 >= period)
        else:
            nxt = strategy.choose(pv, memory)
        memory = strategy.update(pv, memory)
        if nxt < 0:
            outcome, message = Outcome.BLOCKED, "the strategy owes no move here (outside its winning region)"
            break
        if nxt >= 2:
            cell = int(explored.cell([product.vertex[nxt]])[0])
        covered.append(cell)
        moves_since += 1
        trace.cells.append(cell)
        trace.positions.append(world.grid.flat_centre(cell).tolist())
        # the state the next reading starts from: the last reading's, or (a move into the period's end) the one the
        # product carries there (after the stay's letter, when the strategy stands still through a long period)
        q_before = int(product.state[pv]) if nxt < 2 or product.reading[nxt] or product.tag[nxt] == TAG_INPUT \
            else int(product.state[nxt])
        if moves_since >= period:
            if environment == "adversary":
                state = _adversary_change(strategy, product, rule, model, nxt, state, changes, rng, memory)
            else:
                state = model.step(rng, state, covered)
            changes += 1
            moves_since = 0
            period = next_period(period, i, case.schedule)
            i += 1
            record(state)
        trace.env_index.append(len(trace.env_states) - 1)
        v = locate(state)
        q, failed = read(v, q_before)
        pv = product.find(v, q) if not failed else -1
        if pv >= 0:
            memory = strategy.arrive(pv, memory)
    trace.outcome, trace.message = outcome, message
    trace.mission = reporter.report(trace.steps, compiled.mission.text, environment)
    trace.seconds = time.perf_counter() - started
    return trace


def _waiting(explored, vertex: int) -> bool:
    """Whether explored planner vertex ``vertex`` is in a waiting phase (:func:`abstraction.phases.waiting_long_periods`)."""
    stay_only = explored.phases.stay_only
    return stay_only is not None and bool(stay_only[int(explored.phase([vertex])[0])])


def _wait_move(product, vertex: int, *, ends: bool) -> int:
    """The product's successor of a waiting reading: the change when the period ends, else standing on."""
    from abstraction.exploration import VERTEX_ENVIRONMENT

    succ = product.game.successors(int(vertex))
    live = succ[succ >= 2]
    change = live[product.explored.kind(product.vertex[live]) == VERTEX_ENVIRONMENT]
    if ends:
        return int(change[0])
    stay = np.setdiff1d(succ, change)
    return int(stay[0]) if stay.shape[0] else -1


def _accomplished(compiled, q: int) -> bool:
    parts = compiled.decode(np.array([q]))
    nf = len(compiled.flags)
    return all(bool(compiled.monitors[k].accepting(parts[2 + nf + k])[0]) for _, k in compiled.guarantee_justice)


def _badness(strategy, vertex: int, memory: Any) -> int:
    """How far the robot is from its next guarantee at ``vertex`` (larger is worse for it)."""
    if strategy.route == "gr1":
        return int(strategy.gr1.rank[memory, vertex])
    return 0


def _worst_for_robot(strategy, successors: np.ndarray, memory: Any) -> int | None:
    live = [int(s) for s in successors if s >= 2]
    if not live:
        return None
    scores = [_badness(strategy, s, memory) for s in live]
    return live[int(np.argmax(scores))]


def _adversary_change(strategy, product, rule, model, vertex: int, state: EnvState, changes: int, rng, memory
                      ) -> EnvState:
    """The adversary's change from the product's environment vertex ``vertex``, realised in the simulator."""
    state_of = getattr(rule, "state_of", None)
    if state_of is None:
        raise InputError(f"the adversary needs a rule that realises its moves in the simulator; "
                         f"{model.rules.title}'s has none (use environment='random')")
    game = product.game
    v = vertex
    while game.owner[v] == 1 and product.tag[v] != TAG_INPUT and v >= 2:
        succ = game.successors(v)
        if not succ.shape[0]:
            break
        if rng.random() < ADVERSARY_RANDOM_SHARE:
            nxt = int(succ[int(rng.integers(0, succ.shape[0]))])
        else:
            nxt = _worst_for_robot(strategy, succ, memory)
            if nxt is None:
                break
        v = nxt
        if product.tag[v] == TAG_INPUT or (v >= 2 and product.reading[v]):
            break
    words = product.explored.words([product.vertex[v]])[0]
    return state_of(words, state, changes + 1)


def counterexample_trace(world: World, case: CaseSpec, result: MissionResult) -> Trace:
    """The environment's counter-strategy play of an unrealizable mission, as a trace (a lasso).

    Parameters
    ----------
    world : World
        The world.
    case : CaseSpec
        The case.
    result : MissionResult
        An unrealizable verdict with its counterexample.

    Returns
    -------
    Trace
        ``lasso`` gives the cycle (when the play is infinite); ``mission``
        the report of the play (what it violates under ``violations``).

    Raises
    ------
    InputError
        When the result has no counterexample.
    """
    from otg_games.trace import LassoRecord

    ce = result.counterexample
    if ce is None:
        raise InputError(f"the mission has no counterexample: {result.reason}")
    model = build_case(world, case)
    from cases.methods.explicit import explicit_rule_of

    rule = explicit_rule_of(model)
    trace = Trace(world=world.name, rules=world.rules, case=case.kind, planner="counterexample (mission)", seed=None,
                  period=case.period, schedule=case.schedule)
    state = model.reset()
    state_of = getattr(rule, "state_of", None)
    for k, cell in enumerate(ce.cells):
        if state_of is not None and k > 0 and not (ce.words[k] == ce.words[k - 1]).all():
            state = state_of(ce.words[k], state, state.changes + 1)
        trace.env_states.append(state.to_json() if state_of is not None else
                                {"cells": ce.obstacles[k], "movers": [], "changes": k})
        trace.obstacles.append(ce.obstacles[k])
        trace.env_index.append(len(trace.env_states) - 1)
        trace.cells.append(int(cell))
        trace.positions.append(world.grid.flat_centre(int(cell)).tolist())
    shortened = (" (a play of the game where the robot ends every long period when it chooses: its periods are "
                 "shorter than the schedule's, and the environment wins against every length)") if ce.shortened else ""
    if ce.cycle_start >= 0:
        trace.lasso = LassoRecord(prefix_moves=ce.cycle_start, cycle_moves=len(ce.cells) - ce.cycle_start,
                                  cycle_start_step=ce.cycle_start)
        trace.outcome, trace.message = Outcome.STEP_LIMIT, f"the cycle repeats forever: {ce.why}{shortened}"
    else:
        trace.outcome, trace.message = Outcome.COLLISION, f"{ce.why}{shortened}"
    trace.mission = {"mission": result.compiled.mission.text, "environment": "counter-strategy",
                     "steps": trace.steps, "visits": [], "visit_counts": {}, "justice": [],
                     "regions": {name: box.tolist() for name, box in result.compiled.mission.regions.items()},
                     "violations": [{"step": len(ce.cells) - 1, "what": ce.why}], "real": ce.real,
                     "periods_shortened": ce.shortened}
    return trace

"""Counterexample blockages: why the robot cannot always reach the goal.

When the planner does not win the game from the start, the environment
does: its strategy (from :func:`solvers.solve_reachability`) keeps every
play out of the planner's attractor.  :func:`find_counterexample` plays it
against the robot's *best effort*, which here is the paper's own planner:
greedy on the wavefront of the current (abstract) occupancy, waiting in
place when no path exists.  Both strategies are positional, so the play is
a lasso: a prefix and a cycle that repeats forever; the blockage is the set
of cells the environment occupies on the cycle.

The play is then replayed under the real case rules: the case kind itself
judges every environment change (:meth:`cases.CaseKind.replay_change`:
exact counts in cases 1-3, case 3 off the covered path, case-4 movers
realisable by a concrete box within ``step``, inside the region, off
static obstacles, the covered path and the goal).  A play that needs a
forbidden move is reported as *spurious*, naming the first change that
breaks a rule.

A structural solver (case 1's cuts, case 2a's period-one fixpoint) names
its environment strategy as a :class:`cases.PlacementScript` instead of a
game play.  :func:`replay_script` plays it in the simulator's own loop
against the same best-effort robot: every change goes through the case
kind's rule (:meth:`cases.AppearingKind.scripted_step`, the rule the
simulator samples from), padded to the exact number of cells the rule
draws.  The play is real when every change is legal and it ends in a trap
that can never open: the robot cut off in a settled environment, or a
repeated position (robot cell and obstacles at a change) under a constant
period.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from abstraction import KIND_ENVIRONMENT, KIND_PLANNER, check_seed, check_whole_number
from cases import CaseSpec, EnvState, World, build_case, next_period
from otg_games.planners import WavefrontPlanner
from otg_games.trace import LassoRecord, Outcome, PlanRecord, Trace
from otg_games.verdict import Verdict, solve_case

__all__ = ["Counterexample", "find_counterexample", "counterexample_of", "replay_script", "replay_under_case_rules"]


@dataclass(frozen=True, eq=False)
class Counterexample:
    """An environment strategy's play that keeps the robot from the goal.

    Attributes
    ----------
    verdict : Verdict
        The solved game (not winnable).
    vertices : list of int
        The game play, a lasso (empty for a structural solver's script).
    cycle_start : int
        Index in ``vertices`` where the cycle begins.
    trace : Trace
        The play as a trace the plotting layer draws (``trace.lasso``).
    blockage_cells : list of int
        Cells occupied by the environment on the cycle.
    spurious : bool
        The play needs a move the real case forbids.
    reason : str
        The first broken rule, or why the play is real.
    robot_policy : str
        Whom the environment's strategy was played against.
    """

    verdict: Verdict
    vertices: list[int]
    cycle_start: int
    trace: Trace
    blockage_cells: list[int]
    spurious: bool
    reason: str
    robot_policy: str = "greedy on the wavefront of the current occupancy (waits when blocked)"
    grid: object = None

    def summary(self) -> dict[str, Any]:
        """The headline facts (what ``otg counterexample --json`` prints).

        Returns
        -------
        dict
        """
        grid = self.grid
        lasso = self.trace.lasso
        return {
            "world": self.verdict.world, "case": self.verdict.case, "winnable": False,
            "spurious": self.spurious, "reason": self.reason, "robot_policy": self.robot_policy,
            "prefix_moves": lasso.prefix_moves, "cycle_moves": lasso.cycle_moves,
            "blockage_cells": self.blockage_cells,
            "blockage_centres": grid.flat_centre(np.asarray(self.blockage_cells, dtype=np.int64)).round(6).tolist()
            if self.blockage_cells else [],
            "vertices": self.verdict.vertices, "edges": self.verdict.edges,
        }

    def describe(self) -> str:
        """One sentence: the trap, its cells, real or spurious.

        Returns
        -------
        str
        """
        s = self.summary()
        if not s["blockage_cells"]:
            return ("The goal cannot be reached from the start at all: the static obstacles wall it off "
                    "(the environment needs no move).")
        kind = "SPURIOUS (" + self.reason + ")" if self.spurious else "real under the case rules"
        grid = self.grid
        where = ", ".join(f"{tuple(round(float(c), 6) for c in grid.flat_centre(cell))} "
                          f"[{', '.join(str(int(i)) for i in grid.unravel(cell))}]" for cell in s["blockage_cells"])
        return (f"The environment traps the robot after {_moves(s['prefix_moves'])} in a cycle of "
                f"{_moves(s['cycle_moves'])}, occupying the cells centred at {where} (grid indices in brackets); "
                f"the play is {kind}.")


def _moves(n: int) -> str:
    return f"{n} move" + ("" if n == 1 else "s")


def _greedy_moves(verdict: Verdict):
    """The robot's best-effort move at every planner vertex, as a function."""
    enc = verdict.encoding
    grid = enc.grid
    planner = WavefrontPlanner()
    cache: dict[int, np.ndarray] = {}

    def move(vertex: int) -> int:
        info = enc.decode([vertex])
        cell, state = int(info["cell"][0]), int(info["state"][0])
        if state not in cache:
            occ = enc.env.occupancy([state])[0] | (enc.free_index < 0)
            cache[state] = occ
        blocked = cache[state].copy()
        blocked[cell] = False
        path = planner.plan(grid, blocked, cell, enc.goal_cell)
        nxt = cell if path is None or len(path) < 2 else int(path[1])
        # the game vertex that this move leads to
        succ = verdict.game.successors(vertex)
        cells = enc.decode(succ)["cell"]
        hit = succ[cells == nxt]
        return int(hit[0]) if hit.shape[0] else int(succ[cells == cell][0])

    return move


def find_counterexample(world: World, case: CaseSpec, *, seed: int | None = 0, max_gib: float | None = None,
                        max_moves: int = 10_000) -> Counterexample | None:
    """The environment's blocking play against the robot, or None when winnable.

    Parameters
    ----------
    world : World
    case : CaseSpec
    seed : int or None
        Echoed in the trace (the play itself is deterministic).
    max_gib : float, optional
        Memory ceiling for the game.
    max_moves : int
        Longest play followed before the lasso must close.

    Returns
    -------
    Counterexample or None

    Raises
    ------
    GameTooLargeError
        When the game would not fit.
    InputError
        For a bad seed or ``max_moves``.

    Examples
    --------
    >>> from cases import build_case_spec, build_world
    >>> w = build_world([[0, 2.0], [0, 1.2]], 0.2, [0.2, 0.2], [1.8, 0.2], [[[0.8, 1.2], [0.4, 1.2]]])
    >>> spec = build_case_spec(w, "2a", region=[[0.8, 1.2], [0.0, 0.4]], count=1)
    >>> cx = find_counterexample(w, spec)
    >>> cx.blockage_cells, cx.spurious
    ([6], False)
    """
    seed = check_seed(seed)
    max_moves = check_whole_number(max_moves, "max_moves")
    verdict = solve_case(world, case, max_gib=max_gib)
    if verdict.winnable:
        return None
    script = verdict.product.env_script if verdict.product is not None else None
    if script is not None:
        return replay_script(world, case, verdict, script, seed=seed, max_moves=max_moves)
    if verdict.product is None or verdict.product.method != "explicit":
        verdict = solve_case(world, case, method="explicit", max_gib=max_gib)
        if verdict.winnable:
            return None
    return counterexample_of(verdict, world, case, seed=seed, max_moves=max_moves)


def counterexample_of(verdict: Verdict, world: World, case: CaseSpec, *, seed: int | None = 0,
                      max_moves: int = 10_000) -> Counterexample:
    """The environment's strategy of a solved explicit game, played and replayed under the real rules.

    Parameters
    ----------
    verdict : Verdict
        Explicit, the planner not winning from the start.
    world : World
    case : CaseSpec
    seed : int or None
        Echoed in the trace.
    max_moves : int
        Longest play followed before the lasso must close.

    Returns
    -------
    Counterexample
    """
    enc = verdict.encoding
    game = verdict.game
    env_strategy = verdict.solution.strategy[1]
    robot = _greedy_moves(verdict)
    v = enc.initial_vertex
    seen: dict[int, int] = {}
    play: list[int] = []
    while v not in seen and len(play) < max_moves:
        seen[v] = len(play)
        play.append(v)
        if game.owner[v] == 0:
            if v == enc.sink or game.out_degree[v] == 0:
                break
            v = robot(v)
        else:
            v = int(env_strategy[v])
    cycle_start = seen.get(v, len(play))
    trace, blockage = _play_to_trace(verdict, world, case, play, cycle_start, seed)
    spurious, reason = replay_under_case_rules(world, case, verdict, play)
    return Counterexample(verdict=verdict, vertices=play, cycle_start=cycle_start, trace=trace,
                          blockage_cells=blockage, spurious=spurious, reason=reason, grid=world.grid)


def replay_script(world: World, case: CaseSpec, verdict: Verdict, script, *, seed: int | None = 0,
                  max_moves: int = 10_000) -> Counterexample:
    """Play a structural solver's environment strategy in the simulator's loop (module docstring).

    Parameters
    ----------
    world : World
    case : CaseSpec
    verdict : Verdict
        Not winnable, from a structural solver.
    script : PlacementScript
    seed : int or None
        Echoed in the trace.
    max_moves : int
        Longest play before giving up on closing the trap.

    Returns
    -------
    Counterexample
    """
    model = build_case(world, case)
    rules = model.rules
    grid, goal = world.grid, world.goal_cell
    planner = WavefrontPlanner()
    trace = Trace(world=world.name, rules=world.rules,
                  case=case.kind, planner="counterexample", seed=seed, period=case.period,
                  schedule=case.schedule)
    state = model.reset()
    cell = world.start_cell
    covered = [cell]
    period, i = case.period, 1
    seen: dict[tuple, int] = {}
    spurious, reason, cycle_from = True, f"no trap closed within {max_moves} moves", None

    def record_env(st: EnvState) -> None:
        trace.env_states.append(st.to_json())
        trace.obstacles.append(np.flatnonzero(model.occupancy(st)).tolist())

    record_env(state)
    trace.cells.append(cell)
    trace.positions.append(grid.flat_centre(cell).round(9).tolist())
    trace.env_index.append(0)
    while len(trace.cells) <= max_moves:
        if cell == goal:
            reason = "the robot reached the goal: the script does not trap it"
            break
        blocked = world.static_blocked | model.occupancy(state)
        path = planner.plan(grid, blocked, cell, goal)
        settled = rules.settled(model, state) or ("no obstacle of " + (rules.title or rules.name) + " ever vanishes"
                                                  if rules.obstacles_persist else "")
        if not settled and script.holds_after is not None and state.changes >= script.holds_after:
            settled = "the environment places the same cells at every later change"
        if path is None and settled:
            spurious, reason = False, f"the robot is cut off from the goal and {settled}"
            break
        key = (cell, tuple(int(c) for c in state.cells))
        if case.schedule == "constant" and key in seen:
            spurious, reason, cycle_from = False, "the play repeats a position: the trap lasts forever", seen[key]
            break
        seen[key] = len(trace.cells) - 1
        trace.plans.append(PlanRecord(step=len(trace.cells) - 1, path=None if path is None else
                                      [int(c) for c in path], seconds=0.0))
        for k in range(period):
            if path is not None and k + 1 < len(path):
                cell = int(path[k + 1])
            covered.append(cell)
            trace.cells.append(cell)
            trace.positions.append(grid.flat_centre(cell).round(9).tolist())
            trace.env_index.append(len(trace.env_states) - 1)
            if cell == goal:
                break
        if cell == goal:
            continue
        wanted = script.placement(cell, state.changes)
        new_state, why = rules.scripted_step(model, state, covered, wanted)
        if new_state is None:
            reason = f"change {state.changes + 1}: {why}"
            break
        state = new_state
        record_env(state)
        trace.env_index[-1] = len(trace.env_states) - 1
        period = next_period(period, i, case.schedule)
        i += 1
    trace.outcome = Outcome.BLOCKED
    trace.message = "counterexample: the environment keeps the robot from the goal forever"
    start = cycle_from if cycle_from is not None else len(trace.cells) - 1
    trace.lasso = LassoRecord(prefix_moves=start, cycle_moves=len(trace.cells) - 1 - start, cycle_start_step=start)
    blockage = sorted({c for idx in trace.env_index[start:] for c in trace.obstacles[idx]})
    return Counterexample(verdict=verdict, vertices=[], cycle_start=start, trace=trace, blockage_cells=blockage,
                          spurious=spurious, reason=reason if spurious else "real under the case rules: " + reason,
                          grid=world.grid)


def _play_to_trace(verdict: Verdict, world: World, case: CaseSpec, play: list[int], cycle_start: int, seed):
    enc = verdict.encoding
    info = enc.decode(play)
    trace = Trace(world=world.name, rules=world.rules,
                  case=case.kind, planner="counterexample", seed=seed, period=case.period,
                  schedule=case.schedule)
    grid = world.grid
    last_state = None
    planner_idx = [i for i in range(len(play)) if info["kind"][i] == KIND_PLANNER]
    cycle_cells: set[int] = set()
    for i in planner_idx:
        state = int(info["state"][i])
        if state != last_state:
            occ = enc.env.occupancy([state])[0]
            trace.env_states.append({"game_state": state})
            trace.obstacles.append(np.flatnonzero(occ).tolist())
            last_state = state
        cell = int(info["cell"][i])
        trace.cells.append(cell)
        trace.positions.append(grid.flat_centre(cell).round(9).tolist())
        trace.env_index.append(len(trace.env_states) - 1)
        if i >= cycle_start:
            cycle_cells.update(trace.obstacles[-1])
    trace.plans.append(PlanRecord(step=0, path=list(trace.cells), seconds=0.0))
    trace.outcome = Outcome.BLOCKED
    trace.message = "counterexample: the environment keeps the robot from the goal forever"
    prefix = sum(1 for i in planner_idx if i < cycle_start)
    trace.lasso = LassoRecord(prefix_moves=max(0, prefix - 1) if prefix else 0,
                              cycle_moves=len(planner_idx) - prefix, cycle_start_step=prefix)
    return trace, sorted(cycle_cells)


def replay_under_case_rules(world: World, case: CaseSpec, verdict: Verdict, play: list[int]) -> tuple[bool, str]:
    """Check every environment change of a game play against the simulator's rules.

    The case kind judges each change (:meth:`cases.CaseKind.replay_change`).

    Parameters
    ----------
    world : World
    case : CaseSpec
    verdict : Verdict
        The solved explicit game the play belongs to.
    play : list of int
        Vertices of the play.

    Returns
    -------
    spurious : bool
    reason : str
        The first broken rule, or that every change is possible.
    """
    enc = verdict.encoding
    model = build_case(world, case)
    rules = model.rules
    info = enc.decode(play)
    covered: list[int] = []
    prev_state = None
    context = rules.replay_start(model)
    changes = 0
    env_turn = False  # an environment vertex since the last planner vertex: a change happened
    for i in range(len(play)):
        if info["kind"][i] == KIND_ENVIRONMENT:
            env_turn = True
            continue
        if info["kind"][i] != KIND_PLANNER:
            continue
        state = int(info["state"][i])
        if prev_state is not None and (env_turn or state != prev_state):
            changes += 1
            step = rules.replay_change(model, enc.env, prev_state, state, covered, context, changes)
            if not step.legal:
                return True, f"change {changes}: {step.reason}"
            context = step.context
        env_turn = False
        covered.append(int(info["cell"][i]))
        prev_state = state
    return False, "every environment change is one the real case can make"

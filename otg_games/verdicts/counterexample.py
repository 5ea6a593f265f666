"""Counterexample blockages: why the robot cannot always reach the goal, as a trace to draw and replay.

When no planner strategy wins, the environment's counter-strategy (from
the method that proved it: a structural solver's script, the explicit
game's strategy, or the face product's) is played against the robot's
*best effort* (the paper's wavefront on the real occupancy, waiting in
place when no path exists), every change judged by the simulator's own
rule (:mod:`cases.replay`, run by the method driver before the verdict
stands).  The play is a lasso: a prefix and a cycle that repeats for
ever, or a trap that never opens; the blockage is the set of cells the
environment occupies on the cycle.  This module turns that replayed play
into a :class:`~otg_games.trace.Trace` (``trace.lasso``) and a summary.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from abstraction import InputError, check_seed, check_whole_number
from cases import CaseSpec, World, build_case
from cases.replay import ReplayedPlay
from otg_games.trace import LassoRecord, Outcome, PlanRecord, Trace
from otg_games.verdicts.verdict import Verdict, solve_case

__all__ = ["Counterexample", "find_counterexample", "counterexample_trace"]


@dataclass(frozen=True, eq=False)
class Counterexample:
    """An environment strategy's play that keeps the robot from the goal.

    Attributes
    ----------
    verdict : Verdict
        The verdict (not winnable; or unknown when the play is spurious).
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
    grid : Grid
        The world's grid (for centres in the summary).
    play : ReplayedPlay
        The replay itself (:mod:`cases.replay`).
    """

    verdict: Verdict
    trace: Trace
    blockage_cells: list[int]
    spurious: bool
    reason: str
    robot_policy: str = "greedy on the wavefront of the current occupancy (waits when blocked)"
    grid: object = None
    play: ReplayedPlay | None = None

    def summary(self) -> dict[str, Any]:
        """The headline facts (what ``otg counterexample --json`` prints).

        Returns
        -------
        dict
        """
        grid = self.grid
        lasso = self.trace.lasso
        return {
            "world": self.verdict.world, "case": self.verdict.case, "winnable": self.verdict.winnable,
            "spurious": self.spurious, "reason": self.reason,
            "robot_policy": self.robot_policy, "prefix_moves": lasso.prefix_moves, "cycle_moves": lasso.cycle_moves,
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


def find_counterexample(world: World, case: CaseSpec, *, seed: int | None = 0, max_gib: float | None = None,
                        max_moves: int = 10_000, method: str = "auto") -> Counterexample | None:
    """The environment's blocking play against the robot, or None when winnable.

    Parameters
    ----------
    world : World
        The static world.
    case : CaseSpec
        The case.
    seed : int or None
        Echoed in the trace (the play itself is deterministic).
    max_gib : float, optional
        Memory ceiling for the game.
    max_moves : int
        Longest play followed before the lasso must close.
    method : str
        The solving method (``auto``: the kind's methods in order).

    Returns
    -------
    Counterexample or None
        None when winnable; a spurious one when the verdict is unknown
        because the only counterexample found breaks a rule.

    Raises
    ------
    GameTooLargeError
        When a forced method's game would not fit.
    InputError
        For a bad seed or ``max_moves``, or an unknown verdict with no
        counterexample to show (the message says why it is unknown).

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
    verdict = solve_case(world, case, max_gib=max_gib, method=method)
    if verdict.winnable:
        return None
    play = None if verdict.result is None else verdict.result.replay
    if play is None:
        raise InputError(f"{world.name} case {case.kind}: the verdict is unknown and no counterexample was found "
                         f"({verdict.reason})")
    model = build_case(world, case)
    trace = counterexample_trace(play, model, seed)
    return Counterexample(verdict=verdict, trace=trace, blockage_cells=play.blockage(model), spurious=play.spurious,
                          reason=play.reason if play.spurious or play.face_states is not None
                          else "real under the case rules: " + play.reason,
                          grid=world.grid, play=play)


def counterexample_trace(play: ReplayedPlay, model, seed) -> Trace:
    """A replayed play as a trace (``trace.lasso`` marks its cycle).

    Parameters
    ----------
    play : ReplayedPlay
        The replay (:mod:`cases.replay`).
    model : CaseModel
        The world and case.
    seed : int or None
        Echoed in the trace.

    Returns
    -------
    Trace
    """
    world, spec = model.world, model.spec
    grid = world.grid
    trace = Trace(world=world.name, rules=world.rules, case=spec.kind, planner="counterexample", seed=seed,
                  period=spec.period, schedule=spec.schedule)
    if play.face_states is not None:  # a face play: the states and footprints the face game saw
        trace.env_states = [dict(s) for s in play.face_states]
        trace.obstacles = [list(o) for o in play.face_obstacles]
    else:
        for state in play.env_states:
            trace.env_states.append(state.to_json())
            trace.obstacles.append(np.flatnonzero(model.occupancy(state)).tolist())
    trace.cells = [int(c) for c in play.cells]
    trace.positions = [grid.flat_centre(int(c)).round(9).tolist() for c in play.cells]
    trace.env_index = [int(i) for i in play.env_index]
    trace.plans = [PlanRecord(step=int(step), path=path, seconds=0.0) for step, path in play.plans] or \
        [PlanRecord(step=0, path=list(trace.cells), seconds=0.0)]
    trace.outcome = Outcome.BLOCKED
    trace.message = "counterexample: the environment keeps the robot from the goal forever"
    if play.lasso is not None:
        prefix, cycle, at = play.lasso
        trace.lasso = LassoRecord(prefix_moves=prefix, cycle_moves=cycle, cycle_start_step=at)
        return trace
    start = min(play.cycle_start, max(0, len(trace.cells) - 1))
    trace.lasso = LassoRecord(prefix_moves=start, cycle_moves=len(trace.cells) - 1 - start, cycle_start_step=start)
    return trace

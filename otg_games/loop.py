"""The on-the-go loop (the paper's Algorithm 1).

::

    x_c = x0; path = [x0]; i = 1
    while x_c not at goal:
        plan with P from x_c on the current environment
        if no plan:  cases 3-4 (and static): stop, "road blocked completely"
                     cases 1-2: wait in place one period, up to max_wait periods
        advance T steps along the plan; the environment changes per its case
        T = schedule(T, i); i += 1

Choices where the paper is silent: a wait is T "stay" moves and counts as
agent steps; the environment changes once after each period (also after a
wait); a period cut short by reaching the goal ends the run without a
final change; the step budget counts agent moves.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from abstraction import InputError
from cases import CaseModel, CaseSpec, World, build_case
from otg_games.planners import Planner, get_planner
from otg_games.trace import Outcome, PlanRecord, Trace

__all__ = ["run_on_the_go", "next_period", "DEFAULT_MAX_STEPS", "DEFAULT_MAX_WAIT"]

DEFAULT_MAX_STEPS = 2000
DEFAULT_MAX_WAIT = 10


def next_period(period: int, i: int, schedule: str) -> int:
    """The distortion period after iteration ``i``: fixed, or T * i (the paper)."""
    if schedule == "paper":
        return period * i
    return period


class _Recorder:
    """Builds the trace as the run goes."""

    def __init__(self, model: CaseModel, trace: Trace) -> None:
        self.model = model
        self.trace = trace
        self.grid = model.grid

    def env(self, state) -> None:
        self.trace.env_states.append(state.to_json())
        self.trace.obstacles.append(np.flatnonzero(self.model.occupancy(state)).tolist())

    def at(self, cell: int) -> None:
        self.trace.cells.append(int(cell))
        self.trace.positions.append(self.grid.flat_centre(cell).round(9).tolist())
        self.trace.env_index.append(len(self.trace.env_states) - 1)


def run_on_the_go(
    world: World,
    case: CaseSpec,
    planner: Planner | str = "wavefront",
    *,
    seed: int | None = 0,
    max_steps: int = DEFAULT_MAX_STEPS,
    max_wait: int = DEFAULT_MAX_WAIT,
) -> Trace:
    """Run Algorithm 1 of the paper on ``world`` under ``case``.

    Parameters
    ----------
    world : World
    case : CaseSpec
        Its ``period`` (T) and ``schedule`` drive the loop.
    planner : Planner or {"wavefront", "astar"}
    seed : int or None
        Seeds the environment's random process (``np.random.default_rng``).
    max_steps : int
        Step budget (agent moves); the run ends ``step_limit`` past it.
    max_wait : int
        Cases 1-2: periods to wait for the way to clear before giving up.

    Returns
    -------
    Trace

    Examples
    --------
    >>> from cases import get_world, paper_case
    >>> trace = run_on_the_go(get_world("paper-2d"), paper_case("static"))
    >>> trace.outcome.value, trace.steps
    ('reached', 43)
    """
    if isinstance(planner, str):
        planner = get_planner(planner)
    if isinstance(max_steps, bool) or not isinstance(max_steps, (int, np.integer)) or max_steps < 1:
        raise InputError(f"max_steps must be a positive whole number, got {max_steps!r}")
    if isinstance(max_wait, bool) or not isinstance(max_wait, (int, np.integer)) or max_wait < 0:
        raise InputError(f"max_wait must be a non-negative whole number, got {max_wait!r}")
    model = build_case(world, case)
    rng = np.random.default_rng(seed)
    trace = Trace(world=world.name, case=case.kind, planner=getattr(planner, "name", type(planner).__name__),
                  seed=seed, period=case.period, schedule=case.schedule)
    rec = _Recorder(model, trace)
    grid, goal = world.grid, world.goal_cell
    started = time.perf_counter()
    state = model.reset()
    rec.env(state)
    cell = world.start_cell
    rec.at(cell)
    period, i, waits = case.period, 1, 0
    observe = getattr(planner, "observe", None)
    while True:
        if cell == goal:
            trace.outcome = Outcome.REACHED
            break
        if trace.steps >= max_steps:
            trace.outcome = Outcome.STEP_LIMIT
            trace.message = f"no arrival within {max_steps} steps"
            break
        blocked = world.static_blocked | model.occupancy(state)
        if blocked[cell]:
            trace.outcome = Outcome.COLLISION
            trace.message = f"an obstacle took the agent's cell {cell}"
            break
        if observe is not None:
            observe(model, state, trace.cells)
        t0 = time.perf_counter()
        path = planner.plan(grid, blocked, cell, goal)
        trace.plans.append(PlanRecord(step=trace.steps, path=None if path is None else [int(c) for c in path],
                                      seconds=time.perf_counter() - t0))
        if path is None:
            if case.kind in ("1", "2a", "2b") and waits < max_wait:
                waits += 1
                moves = [cell] * period
            else:
                trace.outcome = Outcome.BLOCKED
                trace.message = ("road blocked completely" if waits == 0 else
                                 f"road blocked completely (waited {waits} periods)")
                break
        else:
            waits = 0
            moves = [int(c) for c in path[1 : period + 1]]
        for nxt in moves[: max_steps - trace.steps]:
            cell = nxt
            rec.at(cell)
            if cell == goal:
                break
        if cell == goal or trace.steps >= max_steps:
            continue
        history = np.asarray(trace.cells, dtype=np.int64)
        state = model.step(rng, state, history)
        rec.env(state)
        trace.env_index[-1] = len(trace.env_states) - 1
        if model.occupancy(state)[cell]:
            trace.outcome = Outcome.COLLISION
            trace.message = f"an obstacle moved onto the agent at cell {cell}"
            break
        period = next_period(period, i, case.schedule)
        i += 1
    trace.seconds = time.perf_counter() - started
    return trace


def simulate(world_or_toml: str, kind: str | None = None, *, planner: str = "wavefront", seed: int | None = 0,
             **options: Any) -> Trace:
    """Resolve a world name or TOML path and run the loop (used by the CLI)."""
    from cases import resolve_scenario

    max_steps = options.pop("max_steps", DEFAULT_MAX_STEPS)
    world, spec = resolve_scenario(world_or_toml, kind, **options)
    return run_on_the_go(world, spec, planner, seed=seed, max_steps=max_steps)

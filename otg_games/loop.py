"""The on-the-go loop (the paper's Algorithm 1), one loop for every agent.

::

    x_c = x0; path = [x0]; i = 1
    while x_c not at goal:
        plan with P from x_c on the current environment
        if no plan:  the case waits (cases 1-2): wait in place one period, up to max_wait periods,
                       unless the kind says the environment can no longer change (case 2b at
                       max_total): then stop at once, saying why
                     otherwise (static, 3, 4): stop, "road blocked completely"
        advance T steps along the plan; the environment changes per its case
        T = schedule(T, i); i += 1

The loop owns the schedule, the waits, the outcomes, the step budget and
the trace; the agent (:mod:`otg_games.agents`: a grid agent with any
planner, or the drone) owns how a step is taken.  Whether a case waits is
its kind's rule (:attr:`cases.CaseKind.waits_when_blocked`).

Choices where the paper is silent: a wait is T steps in place and counts
as agent steps; the environment changes once after each period (also
after a wait); a period cut short by reaching the goal ends the run
without a final change; the step budget counts agent steps (grid moves or
control intervals).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from abstraction import InputError, check_seed, check_whole_number, grid_distances
from cases import CaseSpec, World, build_case, next_period
from otg_games.agents import Agent, AgentStep, AgentView, GridAgent, Stop
from otg_games.planners import Planner, get_planner
from otg_games.progress import start_progress
from otg_games.trace import Outcome, PlanRecord, Trace

__all__ = ["run_on_the_go", "next_period", "simulate", "replan_bytes", "check_replan_memory", "DEFAULT_MAX_STEPS",
           "DEFAULT_MAX_WAIT", "DEFAULT_REPLAN_GIB"]

DEFAULT_MAX_STEPS = 2000
DEFAULT_MAX_WAIT = 10
#: Memory ceiling of one replan, GiB.
DEFAULT_REPLAN_GIB = 4.0
# Bytes per (cell, move) of one wavefront replan: the legal-move mask (1),
# and the descent's destination, label and key arrays (int64 each), with slack.
_REPLAN_BYTES_PER_CELL_MOVE = 26
_REPLAN_BYTES_PER_CELL = 24


def replan_bytes(world: World) -> int:
    """About the peak memory of one wavefront replan on ``world`` (measured: 5.9 GB at 25 M cells, 2D).

    Parameters
    ----------
    world : World
        The world (grid, static obstacles, start, goal).

    Returns
    -------
    int

    Examples
    --------
    >>> from cases import get_world
    >>> replan_bytes(get_world("paper-2d")) < 2**20
    True
    """
    from abstraction import move_set

    n = world.grid.n_cells
    return n * (move_set(world.ndim).n_moves * _REPLAN_BYTES_PER_CELL_MOVE + _REPLAN_BYTES_PER_CELL)


def check_replan_memory(world: World, max_gib: float | None = None) -> None:
    """Refuse a world whose replans would not fit in ``max_gib``, before the run.

    Parameters
    ----------
    world : World
        The world (grid, static obstacles, start, goal).
    max_gib : float, optional
        Default :data:`DEFAULT_REPLAN_GIB`.

    Raises
    ------
    InputError
        With the estimate and what to change.
    """
    limit = DEFAULT_REPLAN_GIB if max_gib is None else float(max_gib)
    if not (limit > 0 and np.isfinite(limit)):
        raise InputError(f"max_gib must be positive and finite, got {max_gib!r}")
    need = replan_bytes(world)
    if need > limit * 1024**3:
        raise InputError(f"one replan on {world.name}'s {world.grid.n_cells:,} cells needs about "
                         f"{need / 1024**3:.1f} GiB, over the ceiling of {limit:.2f} GiB; use a coarser h "
                         "(or raise the ceiling)")


def _as_agent(agent: Agent | Planner | str) -> Agent:
    if isinstance(agent, str):
        return GridAgent(get_planner(agent))
    if isinstance(agent, Agent):
        return agent
    if isinstance(agent, Planner):
        return GridAgent(agent)
    raise InputError(f"expected an agent, a planner or a planner name; got {type(agent).__name__}")


class _Recorder:
    """Builds the trace as the run goes (the only writer of a trace)."""

    def __init__(self, model, trace: Trace) -> None:
        self.model = model
        self.trace = trace

    def env(self, state, occupancy: np.ndarray) -> None:
        self.trace.env_states.append(state.to_json())
        self.trace.obstacles.append(np.flatnonzero(occupancy).tolist())

    def changed(self, state, occupancy: np.ndarray) -> None:
        """A change after the last step: the step's state is the new one."""
        self.env(state, occupancy)
        self.trace.env_index[-1] = len(self.trace.env_states) - 1

    def at(self, step: AgentStep) -> None:
        self.plans(step.plans)
        self.trace.cells.append(int(step.cell))
        self.trace.positions.append(step.position)
        self.trace.env_index.append(len(self.trace.env_states) - 1)

    def plans(self, plans) -> None:
        self.trace.plans.extend(plans)

    def end(self, outcome: Outcome, message: str = "") -> None:
        self.trace.outcome = outcome
        self.trace.message = message


def run_on_the_go(
    world: World,
    case: CaseSpec,
    agent: Agent | Planner | str = "wavefront",
    *,
    seed: int | None = 0,
    max_steps: int = DEFAULT_MAX_STEPS,
    max_wait: int = DEFAULT_MAX_WAIT,
    max_gib: float | None = None,
    environment=None,
) -> Trace:
    """Run Algorithm 1 of the paper on ``world`` under ``case``.

    Parameters
    ----------
    world : World
        The world (grid, static obstacles, start, goal).
    case : CaseSpec
        Its ``period`` (T) and ``schedule`` drive the loop.
    agent : Agent, Planner or {"wavefront", "astar"}
        A planner (or its name) drives a :class:`~otg_games.agents.GridAgent`;
        :class:`~otg_games.drone.agent.DroneAgent` flies the drone.
    seed : int or None
        Seeds the environment's random process (``np.random.default_rng``).
    max_steps : int
        Step budget (agent steps); the run ends ``step_limit`` past it.
    max_wait : int
        Cases that wait (1-2): periods to wait for the way to clear before
        giving up.
    max_gib : float, optional
        Memory ceiling of one replan (default 4 GiB): a world whose replan
        would need more is refused before the run (:func:`replan_bytes`).
    environment : object, optional
        Who makes the environment's changes: None, the kind's random rule
        (the paper's simulator); or an object with ``change(model, rng,
        state, history, plan)`` returning the next state, such as
        :class:`otg_games.adversary.WorstOfSamples` (the worst of several
        draws of that same rule).

    Returns
    -------
    Trace

    Raises
    ------
    InputError
        For a bad seed or budget, a case built for another world, or an
        object that is neither agent nor planner.

    Examples
    --------
    >>> from cases import get_world, paper_case
    >>> trace = run_on_the_go(get_world("paper-2d"), paper_case("static"))
    >>> trace.outcome.value, trace.steps
    ('reached', 43)
    """
    agent = _as_agent(agent)
    if environment is not None and not callable(getattr(environment, "change", None)):
        raise InputError(f"environment must have a change(model, rng, state, history, plan) method, got "
                         f"{environment!r}")
    seed = check_seed(seed)
    max_steps = check_whole_number(max_steps, "max_steps")
    max_wait = check_whole_number(max_wait, "max_wait", minimum=0)
    check_replan_memory(world, max_gib)
    model = build_case(world, case)
    rules = model.rules
    rng = np.random.default_rng(seed)
    trace = Trace(world=world.name, rules=world.rules,
                  case=case.kind, planner=agent.name, seed=seed, period=case.period,
                  schedule=case.schedule)
    rec = _Recorder(model, trace)
    started = time.perf_counter()
    # long runs (over 2 s) show a bar on a terminal; short ones, sweeps and pipes never do
    bar = start_progress(max_steps, f"{world.name} case {case.kind}", delay=2.0)
    try:
        _run(world, case, agent, model, rules, rng, rec, trace, max_steps, max_wait, bar, environment)
    finally:
        bar.close()
    trace.flight, trace.planner_stats = agent.stats()
    trace.seconds = time.perf_counter() - started
    return trace


def _run(world, case, agent, model, rules, rng, rec, trace, max_steps, max_wait, bar, environment=None) -> None:
    """The loop of :func:`run_on_the_go` (Algorithm 1), recording into ``rec``."""
    grid, goal = world.grid, world.goal_cell
    state = model.reset()
    occupancy = model.occupancy(state)  # once per state: case 4's movers are boxes to rasterise
    rec.env(state, occupancy)
    first = agent.start(world, model)
    rec.at(first)
    covered = list(first.covered)
    period, i, waits = case.period, 1, 0
    while True:
        cell = agent.cell
        if cell == goal:
            rec.end(Outcome.REACHED)
            break
        if trace.steps >= max_steps:
            rec.end(Outcome.STEP_LIMIT, f"no arrival within {max_steps} steps")
            break
        blocked = world.static_blocked | occupancy
        if blocked[cell]:
            rec.end(Outcome.COLLISION, f"an obstacle took the agent's cell {cell}")
            break
        view = AgentView(grid, goal, blocked, model, state, covered, trace.steps)
        plan = agent.plan(view)
        if plan.fresh:
            rec.plans([PlanRecord(step=trace.steps, path=None if plan.path is None else [int(c) for c in plan.path],
                                  seconds=plan.seconds)])
        waiting = plan.path is None
        if waiting:
            settled = rules.settled(model, state) if rules.waits_when_blocked else ""
            if rules.waits_when_blocked and not settled and rules.obstacles_persist and \
                    grid_distances(grid, blocked, goal)[cell] < 0:
                # no obstacle ever vanishes and none lets a path through now: waiting cannot open one
                settled = f"the robot is cut off from the goal and the obstacles of {rules.title} never vanish"
            if not rules.waits_when_blocked or waits >= max_wait or settled:
                waited = f" (waited {waits} period{'s' if waits != 1 else ''})" if waits else ""
                rec.end(Outcome.BLOCKED, plan.reason + waited + (f": {settled}" if settled else ""))
                break
            waits += 1
        else:
            waits = 0
        stop = None
        for _ in range(min(period, max_steps - trace.steps)):
            view = AgentView(grid, goal, blocked, model, state, covered, trace.steps)
            step = agent.wait(view) if waiting else agent.advance(view)
            if isinstance(step, Stop):
                stop = step
                break
            rec.at(step)
            bar.update(1)
            covered.extend(step.covered)
            if step.cell == goal:
                break
        if stop is not None:
            rec.plans(stop.plans)
            rec.end(stop.outcome, stop.message)
            break
        if agent.cell == goal or trace.steps >= max_steps:
            continue
        if environment is None:
            state = model.step(rng, state, covered + [agent.cell])
        else:
            state = environment.change(model, rng, state, covered + [agent.cell], plan.path)
        occupancy = model.occupancy(state)
        rec.changed(state, occupancy)
        if occupancy[agent.cell]:
            rec.end(Outcome.COLLISION, f"an obstacle moved onto the agent at cell {agent.cell}")
            break
        period = next_period(period, i, case.schedule)
        i += 1


def simulate(world_or_toml: str, kind: str | None = None, *, planner: str | Planner = "wavefront",
             seed: int | None = 0,
             **options: Any) -> Trace:
    """Resolve a world name or TOML path and run the loop.

    Parameters
    ----------
    world_or_toml : str
        A built-in world or a TOML scenario.
    kind : str, optional
        The case kind (default: the file's, or static).
    planner : {"wavefront", "astar"} or Planner
        The planner (a name, or an instance).
    seed : int or None
        Seeds the environment's randomness.
    **options
        ``max_steps`` and the case overrides of :func:`cases.resolve_scenario`.

    Returns
    -------
    Trace

    Examples
    --------
    >>> simulate("paper-2d", "3", seed=1).outcome.value
    'reached'
    """
    from cases import resolve_scenario

    max_steps = options.pop("max_steps", DEFAULT_MAX_STEPS)
    world, spec = resolve_scenario(world_or_toml, kind, **options)
    return run_on_the_go(world, spec, planner, seed=seed, max_steps=max_steps)

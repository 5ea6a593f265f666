"""Kinodynamic on-the-go planning: plans the paper's drone can really follow.

With the paper's bounds (yaw and pitch within ±30°) the drone cannot fly
most grid moves: a pure y step needs 90° of yaw, even a y-diagonal 45°.
Choice (DESIGN.md leaves it open): plan over an abstraction that only holds
moves the drone can fly, rather than plan on the grid and reject moves
afterwards.  The drone's move set (:func:`drone_moves`) is ±1 cell in x and
the "knight" moves ±2 in x with at most 1 in y and 1 in z (26.6° of yaw, at
most 24° of climb); a move is legal when every cell along its segment is
free.  Reverse moves are included (the drone may fly backwards, v < 0), so
the move set is symmetric and the wavefront BFS from the goal is exact.

The loop (:func:`run_kinodynamic`) replans with the wavefront over these
moves and flies to the next waypoint cell with
:func:`satisfy_dynamic_constraint` — the paper's
IsSatisfiesDynamicConstraint(x, Φ_h(x_d)): every control interval it
integrates a grid of admissible constant inputs (vectorised RK4), looks two
intervals ahead, keeps only trajectories whose finely sampled points stay
in X and out of every blocked cell, and applies the first input of the
best pair.  When the waypoint cannot be reached the move is excluded and
the loop replans from the drone's actual state (repair, not failure); when
no drone-feasible path is left, the run ends ``blocked`` and says why.  The
drone is never moved without integrating the dynamics.

One control interval (τ = 0.3 s) is one step of the loop; the environment
changes every T intervals.
"""

from __future__ import annotations

import itertools
import time
from dataclasses import dataclass

import numpy as np

from abstraction import Grid, InputError
from cases import CaseSpec, World, build_case
from otg_games.drone import DroneParams, admissible, input_grid, integrate_rk4
from otg_games.planners import LABEL_GOAL, descent_successors, follow_successors, wavefront_labels
from otg_games.trace import Outcome, PlanRecord, Trace

__all__ = ["drone_moves", "drone_legal_moves", "satisfy_dynamic_constraint", "fly_to_cell", "Decision", "Flight",
           "run_kinodynamic", "MAX_INTERVALS_PER_WAYPOINT"]

MAX_INTERVALS_PER_WAYPOINT = 14
MAX_REPAIRS = 200


def drone_moves(ndim: int = 3) -> tuple[np.ndarray, list[np.ndarray]]:
    """The drone's moves: offsets (row 0 = stay) and the cells each one sweeps.

    Returns ``(offsets int[m, 3], sweeps)``; ``sweeps[m]`` are the cell
    offsets that the straight segment from the cell centre to the
    destination's centre touches (boundary points count for both cells).
    """
    if ndim != 3:
        raise InputError("the drone model flies in 3D worlds")
    offsets = [(0, 0, 0), (1, 0, 0), (-1, 0, 0)]
    for sx in (1, -1):
        for dy, dz in itertools.product((-1, 0, 1), repeat=2):
            offsets.append((2 * sx, dy * sx, dz * sx))
    offsets = np.asarray(offsets, dtype=np.int64)
    sweeps = []
    for off in offsets:
        pts = np.linspace(0, 1, 33)[:, None] * off[None, :]
        cells = np.concatenate([np.floor(pts + 0.5 - 1e-9), np.ceil(pts - 0.5 + 1e-9)]).astype(np.int64)
        sweeps.append(np.unique(cells, axis=0))
    return offsets, sweeps


def drone_legal_moves(grid: Grid, blocked: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(legal bool[n_cells, m], flat offsets int[m])`` of the drone's moves."""
    offsets, sweeps = drone_moves(grid.ndim)
    shape = grid.shape
    pad = 2
    free = np.pad(~np.asarray(blocked, dtype=bool).reshape(shape), pad, constant_values=False)

    def shifted(o):
        return free[tuple(slice(pad + d, pad + d + n) for d, n in zip(o, shape))]

    legal = np.empty((offsets.shape[0],) + shape, dtype=bool)
    for m, cells in enumerate(sweeps):
        ok = shifted((0, 0, 0)).copy()
        for c in cells:
            ok &= shifted(c)
        legal[m] = ok
    stride = np.cumprod(np.concatenate([[1], np.asarray(shape)[::-1][:-1]]))[::-1]
    return np.ascontiguousarray(legal.reshape(offsets.shape[0], -1).T), offsets @ stride


@dataclass(frozen=True)
class Decision:
    """One control interval chosen by :func:`satisfy_dynamic_constraint`."""

    feasible: bool
    inputs: np.ndarray        # (3,)
    samples: np.ndarray       # (substeps + 1, 6): the integrated interval
    reached: bool             # the interval ends inside the target cell
    reason: str = ""


def _cells_of(grid: Grid, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Flat cells of points (…, 3) and whether each point lies in X."""
    inside = np.all((points >= grid.lo - 1e-9) & (points <= grid.hi + 1e-9), axis=-1)
    idx = np.floor((points - grid.lo) / grid.cell_width).astype(np.int64)
    idx = np.clip(idx, 0, np.asarray(grid.shape) - 1)
    stride = np.cumprod(np.concatenate([[1], np.asarray(grid.shape)[::-1][:-1]]))[::-1]
    return idx @ stride, inside


def _safe(grid: Grid, blocked: np.ndarray, traj: np.ndarray) -> np.ndarray:
    """bool[...]: every sampled point of every trajectory is in X and in a free cell."""
    cells, inside = _cells_of(grid, traj[..., :3])
    return np.all(inside & ~blocked[cells], axis=-1)


def satisfy_dynamic_constraint(state: np.ndarray, target_cell: int, grid: Grid, blocked: np.ndarray,
                               params: DroneParams = DroneParams(), candidates: np.ndarray | None = None,
                               beam: int = 24) -> Decision:
    """IsSatisfiesDynamicConstraint(x, Φ_h(x_d)): the next interval's inputs toward a cell.

    Integrates every candidate input (and, for the ``beam`` best, every
    second-interval continuation) with vectorised RK4; keeps those that are
    admissible and whose sampled trajectory stays in free cells of X; a
    first interval counts only if some continuation is safe too (the drone
    can still avoid a crash afterwards).  Picks the pair that enters the
    target cell soonest, else ends nearest its centre.

    Returns
    -------
    Decision
        ``feasible`` is False when no admissible input keeps the drone safe.
    """
    u = input_grid(params) if candidates is None else candidates
    ok1 = admissible(state, u, params)
    traj1 = integrate_rk4(state, u, params)                 # (K, n+1, 6)
    ok1 &= _safe(grid, blocked, traj1)
    if not ok1.any():
        return Decision(False, np.zeros(3), traj1[0], False, "no admissible input keeps the drone off obstacles")
    target_centre = grid.flat_centre(target_cell)
    end1 = traj1[:, -1, :]
    cell1, _ = _cells_of(grid, end1[:, :3])
    dist1 = np.linalg.norm(end1[:, :3] - target_centre, axis=1)
    score1 = np.where(cell1 == target_cell, dist1 - 10.0, dist1)
    first = np.flatnonzero(ok1)
    first = first[np.argsort(score1[first])[: max(beam, 1)]]
    # second interval for the beam
    x1 = end1[first]                                         # (B, 6)
    ok2 = admissible(x1[:, None, :], u[None, :, :], params)  # (B, K)
    traj2 = integrate_rk4(x1[:, None, :], u[None, :, :], params)  # (B, K, n+1, 6)
    ok2 &= _safe(grid, blocked, traj2)
    end2 = traj2[:, :, -1, :3]
    cell2, _ = _cells_of(grid, end2)
    dist2 = np.linalg.norm(end2 - target_centre, axis=-1)
    score2 = np.where(cell2 == target_cell, dist2 - 5.0, dist2)
    score2 = np.where(ok2, score2, np.inf)
    best2 = score2.min(axis=1)
    viable = np.isfinite(best2) | (cell1[first] == target_cell)
    if not viable.any():
        return Decision(False, np.zeros(3), traj1[first[0]], False,
                        "every safe first input leads to a state with no safe continuation")
    total = np.where(viable, np.minimum(score1[first], best2 + 0.05), np.inf)
    pick = first[int(np.argmin(total))]
    return Decision(True, u[pick], traj1[pick], bool(cell1[pick] == target_cell))


@dataclass(frozen=True)
class Flight:
    """The answer of :func:`fly_to_cell`: reached or not, and the flight itself."""

    reached: bool
    states: np.ndarray        # (k + 1, 6): the initial state, then each interval's end
    inputs: np.ndarray        # (k, 3)
    reason: str


def fly_to_cell(state: np.ndarray, target_cell: int, grid: Grid, blocked: np.ndarray,
                params: DroneParams = DroneParams(), max_intervals: int = MAX_INTERVALS_PER_WAYPOINT) -> Flight:
    """IsSatisfiesDynamicConstraint(x, Φ_h(x_d)) in full: fly interval after interval into the cell.

    Applies :func:`satisfy_dynamic_constraint` until the drone is inside
    ``target_cell`` or ``max_intervals`` have passed; every interval is
    integrated, admissible and clear of ``blocked``.  A cell it cannot
    reach is reported (``reached=False`` and the reason), never faked.

    Examples
    --------
    >>> from cases import get_world
    >>> w = get_world("paper-3d-b")
    >>> x0 = np.array([*w.start, 0.0, 0.0, 0.0])
    >>> ahead = int(w.grid.point_to_flat(w.start + np.array([0.8, 0.0, 0.0])))
    >>> flight = fly_to_cell(x0, ahead, w.grid, w.static_blocked)
    >>> flight.reached, flight.inputs.shape[1]
    (True, 3)
    """
    x = np.asarray(state, dtype=float)
    states, inputs = [x], []
    for _ in range(max_intervals):
        if int(_cells_of(grid, x[None, :3])[0][0]) == target_cell:
            return Flight(True, np.asarray(states), np.asarray(inputs).reshape(-1, 3), "reached")
        decision = satisfy_dynamic_constraint(x, target_cell, grid, blocked, params)
        if not decision.feasible:
            return Flight(False, np.asarray(states), np.asarray(inputs).reshape(-1, 3), decision.reason)
        x = decision.samples[-1]
        states.append(x)
        inputs.append(decision.inputs)
    if int(_cells_of(grid, x[None, :3])[0][0]) == target_cell:
        return Flight(True, np.asarray(states), np.asarray(inputs).reshape(-1, 3), "reached")
    return Flight(False, np.asarray(states), np.asarray(inputs).reshape(-1, 3),
                  f"the cell was not reached within {max_intervals} control intervals under the drone's bounds")


def run_kinodynamic(world: World, case: CaseSpec, *, seed: int | None = 0, max_steps: int = 2000,
                    params: DroneParams = DroneParams()) -> Trace:
    """The on-the-go loop with the drone's kinodynamics (3D worlds).

    The trace records, per control interval, ``states`` as
    [x, y, z, ψ, θ, v] (the state at the interval's end; the initial state
    is ``extra["initial_state"]``) and ``inputs`` as [ω, α, a];
    ``positions``/``cells`` follow the drone's true position.
    """
    if world.ndim != 3:
        raise InputError("--kinodynamic needs a 3D world (the drone model is 3D)")
    model = build_case(world, case)
    rng = np.random.default_rng(seed)
    grid = world.grid
    goal = world.goal_cell
    trace = Trace(world=world.name, case=case.kind, planner="wavefront+drone", seed=seed, period=case.period,
                  schedule=case.schedule)
    started = time.perf_counter()
    env = model.reset()
    trace.env_states.append(env.to_json())
    trace.obstacles.append(np.flatnonzero(model.occupancy(env)).tolist())
    x = np.array([*world.start, 0.0, 0.0, 0.0])
    trace.extra = {"tau": params.tau, "initial_state": x.tolist(), "repairs": 0, "excluded_moves": 0}

    def record(state: np.ndarray) -> None:
        cell = int(_cells_of(grid, state[None, :3])[0][0])
        trace.cells.append(cell)
        trace.positions.append(state[:3].round(9).tolist())
        trace.env_index.append(len(trace.env_states) - 1)

    record(x)
    covered = [trace.cells[-1]]
    excluded: set[tuple[int, int]] = set()
    waypoint = None
    move = None
    on_waypoint = 0
    period = case.period
    since_change = 0
    while True:
        cell = trace.cells[-1]
        if cell == goal:
            trace.outcome = Outcome.REACHED
            break
        if len(trace.inputs) >= max_steps:
            trace.outcome = Outcome.STEP_LIMIT
            trace.message = f"no arrival within {max_steps} control intervals"
            break
        blocked = world.static_blocked | model.occupancy(env)
        if waypoint is None or blocked[waypoint]:
            t0 = time.perf_counter()
            legal, offsets = drone_legal_moves(grid, blocked)
            for c, m in excluded:
                legal[c, m] = False
            labels = wavefront_labels(grid, blocked, goal, legal=legal, offsets=offsets)
            path = None
            if labels[cell] >= LABEL_GOAL:
                path = follow_successors(descent_successors(grid, labels, legal, goal, offsets), cell, goal)
            trace.plans.append(PlanRecord(step=len(trace.inputs), path=None if path is None else path.tolist(),
                                          seconds=time.perf_counter() - t0))
            if path is None or len(path) < 2:
                trace.outcome = Outcome.BLOCKED
                trace.message = ("no drone-feasible path to the goal (yaw and pitch within ±30° allow only "
                                 "the drone's move set)" + (f" after {trace.extra['repairs']} repairs"
                                                            if trace.extra["repairs"] else ""))
                break
            waypoint = int(path[1])
            move = int(np.flatnonzero(cell + offsets == waypoint)[0])
            on_waypoint = 0
        decision = satisfy_dynamic_constraint(x, waypoint, grid, blocked, params)
        if not decision.feasible or on_waypoint >= MAX_INTERVALS_PER_WAYPOINT:
            if not decision.feasible and not _any_safe(x, grid, blocked, params):
                trace.outcome = Outcome.BLOCKED
                trace.message = decision.reason
                break
            excluded.add((cell, move))
            trace.extra["repairs"] += 1
            trace.extra["excluded_moves"] = len(excluded)
            waypoint = None
            if trace.extra["repairs"] > MAX_REPAIRS:
                trace.outcome = Outcome.BLOCKED
                trace.message = f"the drone could not follow any plan after {MAX_REPAIRS} repairs"
                break
            continue  # replan at the same instant: the drone's state is unchanged
        x = decision.samples[-1].copy()
        trace.inputs.append(decision.inputs.round(12).tolist())
        trace.states.append(x.round(12).tolist())
        record(x)
        sampled, _ = _cells_of(grid, decision.samples[:, :3])
        covered.extend(int(c) for c in np.unique(sampled))
        on_waypoint += 1
        if trace.cells[-1] == waypoint:
            waypoint = None
        since_change += 1
        if since_change >= period and trace.cells[-1] != goal:
            since_change = 0
            env = model.step(rng, env, np.asarray(covered + [trace.cells[-1]], dtype=np.int64))
            trace.env_states.append(env.to_json())
            trace.obstacles.append(np.flatnonzero(model.occupancy(env)).tolist())
            trace.env_index[-1] = len(trace.env_states) - 1
            if model.occupancy(env)[trace.cells[-1]]:
                trace.outcome = Outcome.COLLISION
                trace.message = "an obstacle moved onto the drone"
                break
            waypoint = None if waypoint is not None and model.occupancy(env)[waypoint] else waypoint
    trace.seconds = time.perf_counter() - started
    return trace


def _any_safe(x: np.ndarray, grid: Grid, blocked: np.ndarray, params: DroneParams) -> bool:
    u = input_grid(params)
    ok = admissible(x, u, params) & _safe(grid, blocked, integrate_rk4(x, u, params))
    return bool(ok.any())

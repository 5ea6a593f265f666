"""The drone's controller: IsSatisfiesDynamicConstraint(x, Φ_h(x_d)) of the paper.

Every control interval :func:`satisfy_dynamic_constraint` integrates a grid
of admissible constant inputs (vectorised RK4), looks two intervals ahead,
keeps only trajectories whose finely sampled points stay in X and out of
every blocked cell, and applies the first input of the best pair;
:func:`fly_to_cell` repeats it until the drone is inside the target cell or
reports why it cannot get there.  The drone is never moved without
integrating the dynamics.

The score weights are named below: they are ranking offsets in metres,
chosen so that the order is "enter the cell now" before "enter it next
interval" before "end nearest its centre".
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from abstraction import Grid
from otg_games.drone.model import DroneParams, admissible, input_grid, integrate_rk4, saturating_inputs

__all__ = ["Decision", "Flight", "satisfy_dynamic_constraint", "fly_to_cell", "any_safe_input", "cells_of",
           "MAX_INTERVALS_PER_WAYPOINT", "ENTER_NOW_BONUS", "ENTER_NEXT_BONUS", "LOOKAHEAD_DELAY_COST", "BEAM",
           "track_path", "path_progress", "CROSS_TRACK_WEIGHT", "TRACK_WINDOW", "TRACK_BEAM", "continuation_inputs"]

#: Intervals the drone may spend on one waypoint before the move is given up (repaired).
MAX_INTERVALS_PER_WAYPOINT = 14
#: Metres taken off the score of a first interval that ends inside the target
#: cell: larger than any distance within reach, so entering now always ranks first.
ENTER_NOW_BONUS = 10.0
#: The same for a second interval that ends inside the cell; smaller than
#: ENTER_NOW_BONUS, so entering now beats entering one interval later.
ENTER_NEXT_BONUS = 5.0
#: Metres charged to a first input for reaching its score only after a
#: second interval: among equal outcomes, the sooner one wins.
LOOKAHEAD_DELAY_COST = 0.05
#: First-interval inputs whose continuations are integrated (the look-ahead's width).
BEAM = 24


@dataclass(frozen=True)
class Decision:
    """One control interval chosen by :func:`satisfy_dynamic_constraint`."""

    feasible: bool
    inputs: np.ndarray        # (3,)
    samples: np.ndarray       # (substeps + 1, 6): the integrated interval
    reached: bool             # the interval ends inside the target cell
    reason: str = ""


def cells_of(grid: Grid, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Flat cells of points (…, 3), clipped into the grid, and whether each point lies in X.

    Parameters
    ----------
    grid : Grid
        The workspace's grid.
    points : float[..., 3]
        Points (metres).

    Returns
    -------
    cells : int64[...]
    inside : bool[...]

    Examples
    --------
    >>> g = Grid([[0, 2], [0, 2], [0, 2]], 0.5)
    >>> cells, inside = cells_of(g, np.array([[0.2, 0.2, 0.2], [9.0, 0.2, 0.2]]))
    >>> cells.tolist(), inside.tolist()
    ([0, 4], [True, False])
    """
    inside = np.all((points >= grid.lo - 1e-9) & (points <= grid.hi + 1e-9), axis=-1)
    idx = np.floor((points - grid.lo) / grid.cell_width).astype(np.int64)
    idx = np.clip(idx, 0, np.asarray(grid.shape) - 1)
    return idx @ grid.strides, inside


def _safe(grid: Grid, blocked: np.ndarray, traj: np.ndarray) -> np.ndarray:
    """bool[...]: every sampled point of every trajectory is in X and in a free cell."""
    cells, inside = cells_of(grid, traj[..., :3])
    return np.all(inside & ~blocked[cells], axis=-1)


def satisfy_dynamic_constraint(state: np.ndarray, target_cell: int, grid: Grid, blocked: np.ndarray,
                               params: DroneParams = DroneParams(), candidates: np.ndarray | None = None,
                               beam: int = BEAM) -> Decision:
    """IsSatisfiesDynamicConstraint(x, Φ_h(x_d)): the next interval's inputs toward a cell.

    Integrates every candidate input (and, for the ``beam`` best, every
    second-interval continuation) with vectorised RK4; keeps those that are
    admissible and whose sampled trajectory stays in free cells of X; a
    first interval counts only if some continuation is safe too (the drone
    can still avoid a crash afterwards).  Picks the pair that enters the
    target cell soonest, else ends nearest its centre.

    Parameters
    ----------
    state : float[6]
        [x, y, z, ψ, θ, v].
    target_cell : int
        Flat cell to enter.
    grid : Grid
        The workspace's grid.
    blocked : bool[n_cells]
        Cells the robot may not enter (static and dynamic obstacles).
    params : DroneParams
        The drone's bounds and timing.
    candidates : float[K, 3], optional
        Inputs to try (default :func:`otg_games.drone.model.input_grid`).
    beam : int
        First inputs whose continuations are integrated.

    Returns
    -------
    Decision
        ``feasible`` is False when no admissible input keeps the drone safe.

    Notes
    -----
    Scores are metres to the target cell's centre, less
    :data:`ENTER_NOW_BONUS` when the first interval ends inside the cell
    and :data:`ENTER_NEXT_BONUS` when the second does; a first input is
    worth the better of its own score and its best continuation's plus
    :data:`LOOKAHEAD_DELAY_COST`.
    """
    u = input_grid(params) if candidates is None else candidates
    ok1 = admissible(state, u, params)
    traj1 = integrate_rk4(state, u, params)                 # (K, n+1, 6)
    ok1 &= _safe(grid, blocked, traj1)
    if not ok1.any():
        return Decision(False, np.zeros(3), traj1[0], False, "no admissible input keeps the drone off obstacles")
    target_centre = grid.flat_centre(target_cell)
    end1 = traj1[:, -1, :]
    cell1, _ = cells_of(grid, end1[:, :3])
    dist1 = np.linalg.norm(end1[:, :3] - target_centre, axis=1)
    score1 = np.where(cell1 == target_cell, dist1 - ENTER_NOW_BONUS, dist1)
    first = np.flatnonzero(ok1)
    first = first[np.argsort(score1[first])[: max(beam, 1)]]
    # second interval for the beam
    x1 = end1[first]                                         # (B, 6)
    ok2 = admissible(x1[:, None, :], u[None, :, :], params)  # (B, K)
    traj2 = integrate_rk4(x1[:, None, :], u[None, :, :], params)  # (B, K, n+1, 6)
    ok2 &= _safe(grid, blocked, traj2)
    end2 = traj2[:, :, -1, :3]
    cell2, _ = cells_of(grid, end2)
    dist2 = np.linalg.norm(end2 - target_centre, axis=-1)
    score2 = np.where(cell2 == target_cell, dist2 - ENTER_NEXT_BONUS, dist2)
    score2 = np.where(ok2, score2, np.inf)
    best2 = score2.min(axis=1)
    viable = np.isfinite(best2) | (cell1[first] == target_cell)
    if not viable.any():
        return Decision(False, np.zeros(3), traj1[first[0]], False,
                        "every safe first input leads to a state with no safe continuation")
    total = np.where(viable, np.minimum(score1[first], best2 + LOOKAHEAD_DELAY_COST), np.inf)
    pick = first[int(np.argmin(total))]
    return Decision(True, u[pick], traj1[pick], bool(cell1[pick] == target_cell))


#: Metres of progress a metre of cross-track error costs in :func:`track_path`:
#: the drone keeps near the planned centreline, whose cells are free.
CROSS_TRACK_WEIGHT = 0.7
#: Path segments ahead that :func:`track_path` measures progress along.
TRACK_WINDOW = 8
#: First-interval inputs whose continuations :func:`track_path` integrates.
TRACK_BEAM = 12


def continuation_inputs(params: DroneParams) -> np.ndarray:
    """The second interval's inputs in :func:`track_path`: a coarser grid than the first's.

    The look-ahead only has to show that some safe, well-placed continuation
    exists; the 27 inputs of the box's corners, edge mid-points, face
    centres and centre do that at a ninth of the cost of the full grid (the
    flights are as short: measured in benchmarks/bench_kinodynamics.py).
    """
    return input_grid(params, n_rate=3, n_acc=3)


def path_progress(points: np.ndarray, polyline: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Arc length of each point's projection on a polyline, and its distance from it.

    Parameters
    ----------
    points : float[..., 3]
        Points (metres).
    polyline : float[m, 3], m >= 2
        The route's points in order.

    Returns
    -------
    progress, distance : float[...]
        Along the nearest segment (ties: the farther along).

    Examples
    --------
    >>> line = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0]])
    >>> s, d = path_progress(np.array([[0.5, 0.2, 0], [1.1, 0.5, 0]]), line)
    >>> s.round(3).tolist(), d.round(3).tolist()
    ([0.5, 1.5], [0.2, 0.1])
    """
    a, b = polyline[:-1], polyline[1:]
    seg = b - a
    length = np.linalg.norm(seg, axis=1)
    start = np.concatenate([[0.0], np.cumsum(length)[:-1]])
    rel = points[..., None, :] - a                                     # (..., m-1, 3)
    t = np.clip(np.einsum("...sk,sk->...s", rel, seg) / np.maximum(length**2, 1e-12), 0.0, 1.0)
    dist = np.linalg.norm(rel - t[..., None] * seg, axis=-1)
    along = start + t * length
    # nearest segment, the farther one on ties (a corner belongs to the next segment)
    key = np.round(dist, 9) - 1e-12 * along
    k = np.argmin(key, axis=-1)[..., None]
    return np.take_along_axis(along, k, -1)[..., 0], np.take_along_axis(dist, k, -1)[..., 0]


def track_path(state: np.ndarray, polyline: np.ndarray, goal_cell: int, grid: Grid, blocked: np.ndarray,
               params: DroneParams = DroneParams(), candidates: np.ndarray | None = None,
               beam: int = TRACK_BEAM) -> Decision:
    """One control interval along a planned path: the most progress that stays safe.

    The same two-interval search as :func:`satisfy_dynamic_constraint`
    (admissible inputs, every sampled point in a free cell of X, a safe
    continuation), scored by the progress along ``polyline`` (the planned
    cells' centres) less :data:`CROSS_TRACK_WEIGHT` times the distance from
    it; ending in the goal cell beats everything.  Flying the centreline at
    speed instead of stopping in every cell is what makes the flight short.

    Parameters
    ----------
    state : float[6]
        The drone's state (x, y, z, yaw, pitch, speed).
    polyline : float[m, 3]
        The path ahead, the drone's current cell first.
    goal_cell : int
        The goal's flat cell.
    grid : Grid
        The workspace's grid.
    blocked : bool[n_cells]
        Cells the robot may not enter (static and dynamic obstacles).
    params : DroneParams
        The drone's bounds and timing.
    candidates : float[K, 3], optional
        The inputs to choose among (default: the controller's grid).
    beam : int
        How many partial plans are kept at each depth.

    Returns
    -------
    Decision
        ``reached``: the interval ends in the goal cell.

    Examples
    --------
    >>> from cases import get_world
    >>> w = get_world("paper-3d-b")
    >>> x0 = np.array([*w.start, 0.0, 0.0, 0.0])
    >>> line = np.array([w.start, w.start + [2.0, 0, 0]])
    >>> d = track_path(x0, line, w.goal_cell, w.grid, w.static_blocked)
    >>> d.feasible, bool(d.samples[-1, 0] > x0[0])
    (True, True)
    """
    u = saturating_inputs(state, input_grid(params), params) if candidates is None else candidates
    ok1 = admissible(state, u, params)
    traj1 = integrate_rk4(state, u, params)
    ok1 &= _safe(grid, blocked, traj1)
    if not ok1.any():
        return Decision(False, np.zeros(3), traj1[0], False, "no admissible input keeps the drone off obstacles")
    end1 = traj1[:, -1, :]
    cell1, _ = cells_of(grid, end1[:, :3])
    s1, d1 = path_progress(end1[:, :3], polyline)
    score1 = np.where(cell1 == goal_cell, np.inf, s1 - CROSS_TRACK_WEIGHT * d1)
    first = np.flatnonzero(ok1)
    first = first[np.argsort(-score1[first], kind="stable")[: max(beam, 1)]]
    x1 = end1[first]
    u2 = saturating_inputs(x1, continuation_inputs(params), params) if candidates is None else u[None, :, :]
    ok2 = admissible(x1[:, None, :], u2, params)
    traj2 = integrate_rk4(x1[:, None, :], u2, params)
    ok2 &= _safe(grid, blocked, traj2)
    end2 = traj2[:, :, -1, :3]
    cell2, _ = cells_of(grid, end2)
    s2, d2 = path_progress(end2, polyline)
    score2 = np.where(cell2 == goal_cell, 1e9, s2 - CROSS_TRACK_WEIGHT * d2)
    best2 = np.where(ok2, score2, -np.inf).max(axis=1)
    viable = np.isfinite(best2) | (cell1[first] == goal_cell)
    if not viable.any():
        return Decision(False, np.zeros(3), traj1[first[0]], False,
                        "every safe first input leads to a state with no safe continuation")
    total = np.where(viable, np.maximum(score1[first], best2), -np.inf)
    pick = first[int(np.argmax(total))]
    return Decision(True, u[pick], traj1[pick], bool(cell1[pick] == goal_cell))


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
        if int(cells_of(grid, x[None, :3])[0][0]) == target_cell:
            return Flight(True, np.asarray(states), np.asarray(inputs).reshape(-1, 3), "reached")
        decision = satisfy_dynamic_constraint(x, target_cell, grid, blocked, params)
        if not decision.feasible:
            return Flight(False, np.asarray(states), np.asarray(inputs).reshape(-1, 3), decision.reason)
        x = decision.samples[-1]
        states.append(x)
        inputs.append(decision.inputs)
    if int(cells_of(grid, x[None, :3])[0][0]) == target_cell:
        return Flight(True, np.asarray(states), np.asarray(inputs).reshape(-1, 3), "reached")
    return Flight(False, np.asarray(states), np.asarray(inputs).reshape(-1, 3),
                  f"the cell was not reached within {max_intervals} control intervals under the drone's bounds")


def any_safe_input(x: np.ndarray, grid: Grid, blocked: np.ndarray, params: DroneParams = DroneParams()) -> bool:
    """Does some admissible input keep the drone in free cells of X for one interval?

    Parameters
    ----------
    x : float[6]
        The drone's state (x, y, z, yaw, pitch, speed).
    grid : Grid
        The workspace's grid.
    blocked : bool[n_cells]
        Cells the robot may not enter (static and dynamic obstacles).
    params : DroneParams
        The drone's bounds and timing.

    Returns
    -------
    bool
    """
    u = input_grid(params)
    ok = admissible(x, u, params) & _safe(grid, blocked, integrate_rk4(x, u, params))
    return bool(ok.any())

"""Routes for the drone: the fastest cell path over its moves, reversals priced.

The drone's moves (:func:`abstraction.drone_legal_moves`) gain sideways
ground only with the "knight" moves, so paper-3d-a's first wall needs a
zig-zag; a breadth-first wavefront counts moves and happily reverses the
direction of flight after every knight.  A reversal costs the drone time
(braking from full speed to rest and back, ``2 v_max / a_max``), so the
route is planned over (cell, direction of travel in x) with every move
costing its flight time at top speed and a change of direction costing a
reversal: Dijkstra's algorithm on that graph (scipy), vectorised over the
legal-move mask.  The result is a path of drone moves like the wavefront's,
with fewer, longer zig-zag legs.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import dijkstra

from abstraction import Grid, InputError, drone_moves
from otg_games.drone.model import DroneParams

__all__ = ["axis_travel_lower_bound", "fastest_route", "flight_time_lower_bound", "reversal_seconds"]


def reversal_seconds(params: DroneParams) -> float:
    """Seconds a reversal costs: full speed to rest and back, ``2 v_max / a_max``.

    Parameters
    ----------
    params : DroneParams
        The drone's bounds and timing.

    Returns
    -------
    float

    Examples
    --------
    >>> reversal_seconds(DroneParams())
    1.0
    """
    return 2.0 * params.v_max / params.a_max


def fastest_route(grid: Grid, legal: np.ndarray, offsets: np.ndarray, start: int, heading: int, goal: int,
                  params: DroneParams = DroneParams()) -> np.ndarray | None:
    """The quickest cell path from ``start`` to ``goal`` over the legal drone moves.

    Parameters
    ----------
    grid : Grid
        The workspace's grid.
    legal : bool[n_cells, m]
        :func:`abstraction.drone_legal_moves` (column 0, "stay", is ignored).
    offsets : int64[m]
        Flat offset of each move.
    start : int
        The start cell.
    heading : {-1, 0, 1}
        The drone's current direction of travel in x (0: at rest).
    goal : int
        The goal's flat cell.
    params : DroneParams
        The drone's bounds and timing.

    Returns
    -------
    int64[k] or None
        The cells from ``start`` to ``goal``; None when the goal cannot be reached.

    Raises
    ------
    InputError
        When ``offsets`` are not the drone's moves.

    Examples
    --------
    >>> from abstraction import drone_legal_moves
    >>> g = Grid([[0, 2.0], [0, 0.4], [0, 0.4]], 0.2)               # a 5-cell corridor in x
    >>> legal, offsets = drone_legal_moves(g, np.zeros(g.n_cells, bool))
    >>> fastest_route(g, legal, offsets, 0, 0, 4).tolist()  # two moves of 2 cells beat four of 1
    [0, 2, 4]
    """
    n = grid.n_cells
    vec = _move_vectors()
    if vec.shape[0] != offsets.shape[0]:
        raise InputError(f"offsets must be the {vec.shape[0]} drone moves, got {offsets.shape[0]}")
    seconds = np.linalg.norm(vec, axis=1) * grid.cell_width / params.v_max  # each move at top speed
    reverse = reversal_seconds(params)
    free = legal[:, 0]  # "stay" is legal exactly from the free cells
    # Nodes: d * n + cell, d = 0 travelling +x, d = 1 travelling -x; node 2 n is the start at rest.
    # A node's edges are the legal moves in its direction (keeping it) and a turn to its twin (a reversal),
    # so each block's CSR rows come out of np.nonzero already in order.
    blocks_indptr, blocks_indices, blocks_data = [], [], []
    for d, cols in enumerate((np.flatnonzero(vec[:, 0] > 0), np.flatnonzero(vec[:, 0] < 0))):
        usable = np.concatenate([legal[:, cols], free[:, None]], axis=1)
        rows, k = np.nonzero(usable)
        turn = k == cols.shape[0]
        move = cols[np.minimum(k, cols.shape[0] - 1)]
        blocks_indices.append(np.where(turn, (1 - d) * n + rows, d * n + rows + offsets[move]))
        blocks_data.append(np.where(turn, reverse, seconds[move]))
        blocks_indptr.append(usable.sum(axis=1))
    start_moves = np.flatnonzero(legal[start, 1:]) + 1
    blocks_indices.append((vec[start_moves, 0] < 0) * n + start + offsets[start_moves])
    blocks_data.append(seconds[start_moves])
    blocks_indptr.append(np.array([start_moves.shape[0]]))
    indptr = np.concatenate([[0], np.cumsum(np.concatenate(blocks_indptr))])
    source = 2 * n
    graph = sp.csr_matrix((np.concatenate(blocks_data), np.concatenate(blocks_indices), indptr),
                          shape=(2 * n + 1, 2 * n + 1))
    origin = source if heading == 0 else start + (0 if heading > 0 else n)
    dist, pred = dijkstra(graph, directed=True, indices=origin, return_predecessors=True)
    ends = np.array([goal, n + goal])
    if not np.isfinite(dist[ends]).any():
        return None
    node = int(ends[np.argmin(dist[ends])])
    nodes = [node]
    while nodes[-1] != origin:
        nodes.append(int(pred[nodes[-1]]))
    cells = [start] + [v % n for v in reversed(nodes[:-1])]
    # a turn stays in its cell: drop the repeats
    return np.asarray([c for i, c in enumerate(cells) if i == 0 or c != cells[i - 1]], dtype=np.int64)


@lru_cache(maxsize=1)
def _move_vectors() -> np.ndarray:
    """The drone's moves as cell vectors, in :func:`abstraction.drone_moves` order (read-only)."""
    vec = drone_moves(3)[0]
    vec.flags.writeable = False
    return vec


def axis_travel_lower_bound(grid: Grid, blocked: np.ndarray, start: int, goal: int, axis: int) -> float:
    """The least travel along ``axis`` of any flight from ``start`` to ``goal`` through free cells (metres).

    A flight through free cells visits a 26-connected sequence of them.
    Split the sequence's indices along ``axis`` into maximal monotone runs:
    a run across k cell rows moves the drone at least (k - 1) cell widths
    (it may start at the top of its first row and end at the bottom of its
    last).  So the least sum over such sequences, computed by Dijkstra over
    (cell, direction of the current run) with a step costing one width
    except the first of each run, bounds the flight's travel from below.

    Parameters
    ----------
    grid : Grid
        3D.
    blocked : bool[n_cells]
        Cells the robot may not enter (static and dynamic obstacles).
    start, goal : int
        The robot's cell and the goal's (flat indices).
    axis : int
        The axis along which travel is counted (0: x).

    Returns
    -------
    float
        ``inf`` when the goal is cut off.

    Examples
    --------
    >>> g = Grid([[0, 2.0], [0, 0.4], [0, 0.4]], 0.2)              # 5 cells in x
    >>> round(axis_travel_lower_bound(g, np.zeros(5, bool), 0, 4, 0), 9)  # 4 rows apart: at least 3 widths
    1.2
    """
    from abstraction import legal_moves, move_set

    n = grid.n_cells
    moves = move_set(grid.ndim)
    legal = legal_moves(grid, blocked, corner_cutting=True)  # every 26-neighbour of a free cell
    rows, m = np.nonzero(legal[:, 1:])
    m = m + 1
    dest = rows + moves.offsets[m] @ grid.strides
    step = moves.offsets[m, axis]
    src, dst, cost = [], [], []
    for run in (0, 1, 2):  # 0: no run yet, 1: increasing, 2: decreasing
        new_run = np.where(step > 0, 1, np.where(step < 0, 2, run))
        src.append(3 * rows + run)
        dst.append(3 * dest + new_run)
        cost.append(np.where((step != 0) & (new_run == run), 1.0, 0.0))  # in cell widths
    # a zero cost would vanish from the sparse matrix: every edge gets a tiny epsilon, rounded off after
    # (a path has fewer than 3n edges, so their epsilons sum to far less than half a width)
    eps = 1e-9
    graph = sp.csr_matrix((np.concatenate(cost) + eps, (np.concatenate(src), np.concatenate(dst))),
                          shape=(3 * n, 3 * n))
    dist = dijkstra(graph, directed=True, indices=3 * start)
    best = float(dist[3 * goal: 3 * goal + 3].min())
    return best if not np.isfinite(best) else float(np.floor(best + 0.5)) * grid.cell_width


def flight_time_lower_bound(grid: Grid, blocked: np.ndarray, start: int, goal: int,
                            params: DroneParams = DroneParams()) -> float:
    """Seconds no flight of the drone from rest can beat, through free cells, to the goal cell.

    Along x the drone moves at most ``v_max``, along y at most
    ``v_max sin psi_max`` and along z ``v_max sin theta_max``; from rest,
    with ``|dv/dt| <= a_max``, the speed integrates to at most
    ``D(T) = v_max T - v_max^2 / (2 a_max)`` (``a_max T^2 / 2`` before full
    speed).  With each axis's least travel
    (:func:`axis_travel_lower_bound`), the bound is the largest T an axis
    forces.  Obstacles enter only through that travel, so the bound is
    sound and usually well below the flight (it ignores the turns).

    Parameters
    ----------
    grid : Grid
        The workspace's grid.
    blocked : bool[n_cells]
        Cells the robot may not enter (static and dynamic obstacles).
    start, goal : int
        The robot's cell and the goal's (flat indices).
    params : DroneParams
        The drone's bounds and timing.

    Returns
    -------
    float

    Examples
    --------
    >>> g = Grid([[0, 2.0], [0, 0.4], [0, 0.4]], 0.2)
    >>> round(flight_time_lower_bound(g, np.zeros(5, bool), 0, 4), 3)  # 1.2 m: 2.4 s at 0.5 m/s, + 0.25 s
    2.65
    """
    v, a = params.v_max, params.a_max
    share = (1.0, np.sin(params.psi_max), np.sin(params.theta_max))
    worst = 0.0
    for axis in range(grid.ndim):
        need = axis_travel_lower_bound(grid, blocked, start, goal, axis) / share[axis]
        if not np.isfinite(need):
            return float("inf")
        seconds = np.sqrt(2 * need / a) if need <= v * v / (2 * a) else need / v + v / (2 * a)
        worst = max(worst, float(seconds))
    return worst

"""How many cells of an eligible set it takes to cut any of many cells off a target.

:func:`separating_cut` answers the question for one source cell by one
maximum flow on the whole grid.  :func:`weakest_cut` answers it for many
sources at once: where a placement of at most ``k`` eligible cells can
never cut any of them off the goal, a robot that replans along a path is
never left without one (the probability route's ``never-blocked``).

The cells where nothing may appear cannot be cut, so each connected region
of them is one node of the flow network (contracted), and only the
eligible cells keep a node of their own.  The network is then the size of
the eligible set, not of the grid, and one maximum flow per distinct
source node (scipy's Dinic) decides every source cell of that node.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components, maximum_flow

from abstraction.errors import InputError
from abstraction.grid import Grid, corner_rule
from abstraction.moves import flat_offsets, legal_moves

__all__ = ["WeakestCut", "weakest_cut"]


@dataclass(frozen=True)
class WeakestCut:
    """The answer of :func:`weakest_cut`.

    Attributes
    ----------
    size : int or None
        The fewest eligible cells that cut some source off the target; None
        when no set of eligible cells cuts any source off (each is joined to
        the target through cells where nothing may appear), 0 when a source
        is already cut off by the static obstacles.
    source : int
        A source cell that ``size`` cells cut off (-1 when ``size`` is None).
    flows : int
        Maximum flows computed.
    stopped : bool
        True when the search stopped early at a cut of at most ``stop_at``
        cells (``size`` is then that cut's, not necessarily the fewest).
    """

    size: int | None
    source: int
    flows: int
    stopped: bool = False


def weakest_cut(grid: Grid, static_blocked: np.ndarray, sources: np.ndarray, target: int, eligible: np.ndarray, *,
                corner_cutting: bool | None = None, stop_at: int = -1) -> WeakestCut:
    """The fewest ``eligible`` cells whose blocking cuts some cell of ``sources`` off ``target``.

    A source is never in its own cut (obstacles never take the agent's
    cell) but may be in another source's; the target is never cut.
    Blocking a cell removes it; with the corner rule (no corner cutting) a
    diagonal needs its swept cells free, so the axis moves alone decide
    whether cells are joined (as in :func:`separating_cut`).

    Parameters
    ----------
    grid : Grid
        The workspace's grid.
    static_blocked : bool[n_cells]
        Cells blocked by static obstacles.
    sources : int[k]
        Flat cells (free).
    target : int
        A free flat cell.
    eligible : bool[n_cells]
        Cells a cut may take.
    corner_cutting : bool, optional
        Default: the grid's rule.
    stop_at : int
        Stop at the first source whose cut has at most this many cells
        (-1: compute the fewest over every source).

    Returns
    -------
    WeakestCut

    Raises
    ------
    InputError
        For masks of the wrong shape or cells outside the grid or blocked.

    Examples
    --------
    >>> grid = Grid([[0, 2.0], [0, 1.2]], 0.2)                   # 5 x 3 cells, target in a corner
    >>> cut = weakest_cut(grid, np.zeros(15, bool), np.arange(15), 14, np.ones(15, bool))
    >>> cut.size                                                  # a corner cell has 2 neighbours
    2
    """
    n = grid.n_cells
    static_blocked = np.asarray(static_blocked, dtype=bool)
    eligible = np.asarray(eligible, dtype=bool)
    if static_blocked.shape != (n,) or eligible.shape != (n,):
        raise InputError(f"static_blocked and eligible must be bool[{n}]")
    sources = np.asarray(sources, dtype=np.int64).reshape(-1)
    cells = np.append(sources, target)
    if ((cells < 0) | (cells >= n)).any() or static_blocked[cells].any():
        raise InputError("sources and target must be free cells of the grid")
    conn = "full" if corner_rule(grid, corner_cutting) else "axis"
    legal = legal_moves(grid, static_blocked, corner_cutting=True, connectivity=conn)[:, 1:]
    src, move = np.nonzero(legal)
    dst = src + flat_offsets(grid, conn)[1:][move]
    cuttable = eligible & ~static_blocked
    cuttable[target] = False
    solid = ~static_blocked & ~cuttable  # nothing may appear here: one node per connected region
    inside = solid[src] & solid[dst]
    n_regions, region = connected_components(
        sp.csr_matrix((np.ones(int(inside.sum()), dtype=np.int8), (src[inside], dst[inside])), shape=(n, n)),
        directed=False)
    node = np.full(n, -1, dtype=np.int64)
    node[solid] = region[solid]
    cut_cells = np.flatnonzero(cuttable)
    node[cut_cells] = n_regions + np.arange(cut_cells.shape[0])
    n_nodes = n_regions + cut_cells.shape[0]
    a, b = node[src], node[dst]
    pairs = np.unique(a[a != b] * n_nodes + b[a != b])
    a, b = pairs // n_nodes, pairs % n_nodes
    big = cut_cells.shape[0] + 2  # more than any cut of cuttable cells
    # node splitting: in(x) = x, out(x) = n_nodes + x; a cuttable node's in -> out arc has capacity 1
    split = np.where(np.arange(n_nodes) >= n_regions, 1, big).astype(np.int32)
    network = sp.csr_matrix(
        (np.concatenate([split, np.full(a.shape[0], big, dtype=np.int32)]),
         (np.concatenate([np.arange(n_nodes), n_nodes + a]), np.concatenate([n_nodes + np.arange(n_nodes), b]))),
        shape=(2 * n_nodes, 2 * n_nodes))
    goal = int(node[target])
    best: tuple[int | None, int] = (None, -1)
    flows = 0
    source_nodes, first = np.unique(node[sources], return_index=True)
    # the sources with the fewest neighbours first: where a small cut is likeliest
    degree = np.bincount(a, minlength=n_nodes)[source_nodes]
    for k in np.argsort(degree, kind="stable"):
        s = int(source_nodes[k])
        if s == goal:
            continue
        flows += 1
        value = int(maximum_flow(network, n_nodes + s, goal, method="dinic").flow_value)
        if value >= big:
            continue
        if best[0] is None or value < best[0]:
            best = (value, int(sources[first[k]]))
            if value <= stop_at:
                return WeakestCut(value, best[1], flows, stopped=True)
    return WeakestCut(best[0], best[1], flows)

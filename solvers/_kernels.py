"""Array-only kernels behind the public solvers.

Nothing here knows about dataclasses, networkx or Python sets: arguments
and results are numpy arrays.  Loops run over BFS layers, never over
vertices or edges.
"""

from __future__ import annotations

import numpy as np

from solvers.constants import NO_MOVE


def expand_ranges(indptr: np.ndarray, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Positions ``indptr[r] .. indptr[r+1]-1`` of every row in ``rows``, concatenated.

    Parameters
    ----------
    indptr : int array (n_rows + 1,)
        A CSR row pointer.
    rows : int array
        The rows wanted, in the order wanted.

    Returns
    -------
    positions : int64[k]
    lengths : int64[len(rows)]

    Examples
    --------
    >>> expand_ranges(np.array([0, 2, 2, 5]), np.array([2, 0]))[0].tolist()
    [2, 3, 4, 0, 1]
    """
    starts = indptr[rows]
    lengths = indptr[rows + 1] - starts
    total = int(lengths.sum())
    if total == 0:
        return np.zeros(0, dtype=np.int64), lengths
    # position = start of its row + offset inside the row
    shift = starts - (np.cumsum(lengths) - lengths)
    positions = np.arange(total, dtype=np.int64)
    positions += np.repeat(shift, lengths)
    return positions, lengths


def unique_ids(ids: np.ndarray, stamp: np.ndarray) -> np.ndarray:
    """Distinct values of ``ids`` in O(k), using the scratch array ``stamp``.

    Whichever duplicate's write lands last is the one kept; exactly one
    occurrence of every value survives whatever the write order.
    """
    if ids.shape[0] <= 1:
        return ids
    order = np.arange(ids.shape[0], dtype=stamp.dtype)
    stamp[ids] = order
    return ids[stamp[ids] == order]


def restricted_out_degree(indptr: np.ndarray, indices: np.ndarray, within: np.ndarray) -> np.ndarray:
    """Number of successors of every vertex that lie in ``within``."""
    inside = np.zeros(indices.shape[0] + 1, dtype=np.int64)
    np.cumsum(within[indices], out=inside[1:])
    return inside[indptr[1:]] - inside[indptr[:-1]]


# Per-vertex codes of the attractor sweep: one int8 gather per edge tells
# whether a predecessor can still join, and as whose vertex.
_FREE_PLAYER = 0
_FREE_OPPONENT = 1
_CLOSED = 2  # in the region already, outside the subgame, or forbidden


def attractor_kernel(
    owner: np.ndarray,
    indptr: np.ndarray,
    indices: np.ndarray,
    rindptr: np.ndarray,
    rindices: np.ndarray,
    target: np.ndarray,
    player: int,
    within: np.ndarray | None,
    forbidden: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Layered backward fixed point ``Attr_player(target)`` inside ``within``.

    ``within`` is a subgame: edges leaving it are ignored.  ``forbidden``
    vertices never join the region, but edges into them still count (a
    move there is a move the opponent may take to escape).

    Returns ``(region bool[n], rank int32[n], strategy int32[n])``; see
    :func:`solvers.attractor` for the meaning.  O(|V| + |E|): every
    predecessor edge is gathered once, when its head joins the region.
    """
    n = owner.shape[0]
    if within is None:
        count = np.diff(indptr)
        frontier = np.flatnonzero(target)
    else:
        count = restricted_out_degree(indptr, indices, within)
        frontier = np.flatnonzero(target & within)
    # int64: np.subtract.at has a fast path for it (int32 is ~20x slower)
    count = count.astype(np.int64)
    state = np.where(owner == player, _FREE_PLAYER, _FREE_OPPONENT).astype(np.int8)
    if within is not None:
        state[~within] = _CLOSED
    if forbidden is not None:
        state[forbidden] = _CLOSED
        frontier = frontier[~forbidden[frontier]]
    frontier = frontier.astype(np.int32)
    rank = np.full(n, -1, dtype=np.int32)
    strategy = np.full(n, NO_MOVE, dtype=np.int32)
    stamp = np.empty(n, dtype=np.int32)

    state[frontier] = _CLOSED
    rank[frontier] = 0
    # Opponent dead ends (in the subgame) are lost for the opponent: layer 1.
    dead_ends = np.flatnonzero((count == 0) & (state == _FREE_OPPONENT)).astype(np.int32)

    layer = 0
    while frontier.shape[0] or dead_ends.shape[0]:
        layer += 1
        positions, lengths = expand_ranges(rindptr, frontier)
        preds = rindices[positions]
        code = state[preds]
        mine = code == _FREE_PLAYER
        new_player = preds[mine]
        if new_player.shape[0]:
            strategy[new_player] = np.repeat(frontier, lengths)[mine]
            new_player = unique_ids(new_player, stamp)
        theirs = preds[code == _FREE_OPPONENT]
        if theirs.shape[0]:
            np.subtract.at(count, theirs, 1)
            new_opponent = unique_ids(theirs[count[theirs] == 0], stamp)
        else:
            new_opponent = theirs
        if dead_ends.shape[0]:
            new_opponent = np.concatenate([new_opponent, dead_ends])
            dead_ends = dead_ends[:0]
        frontier = np.concatenate([new_player, new_opponent])
        state[frontier] = _CLOSED
        rank[frontier] = layer
    return rank >= 0, rank, strategy


def pick_successor(
    indptr: np.ndarray,
    indices: np.ndarray,
    movers: np.ndarray,
    allowed: np.ndarray,
) -> np.ndarray:
    """For every vertex in ``movers``, some successor in ``allowed`` (else NO_MOVE): the last in its row.

    No per-edge source array is built.  Few movers: only their rows are
    read.  Many: one pass over the edges and a segmented maximum of the
    allowed positions per row.

    Examples
    --------
    >>> pick_successor(np.array([0, 2, 3]), np.array([0, 1, 1]), np.array([True, False]),
    ...                np.array([True, True])).tolist()
    [1, -1]
    """
    n = movers.shape[0]
    strategy = np.full(n, NO_MOVE, dtype=np.int32)
    degree = np.diff(indptr)
    rows = np.flatnonzero(movers & (degree > 0))
    if rows.shape[0] == 0:
        return strategy
    if 4 * rows.shape[0] < n:
        positions, lengths = expand_ranges(indptr, rows)
        succ = indices[positions]
        ok = allowed[succ]
        strategy[np.repeat(rows, lengths)[ok]] = succ[ok]
        return strategy
    # only the edges from the first mover's row to the last one's (a product game's stages are contiguous)
    lo, hi = int(rows[0]), int(rows[-1]) + 1
    e_lo, e_hi = int(indptr[lo]), int(indptr[hi])
    ok = allowed[indices[e_lo:e_hi]]
    ok &= np.repeat(movers[lo:hi], degree[lo:hi])
    # 1 + the edge's offset where allowed, 0 elsewhere: a segmented maximum finds each row's last allowed edge
    position = np.arange(1, e_hi - e_lo + 1, dtype=np.int32 if e_hi - e_lo < 2**31 - 1 else np.int64)
    position *= ok
    nonempty = lo + np.flatnonzero(degree[lo:hi] > 0)
    # segment i runs from row nonempty[i]'s start to the next non-empty row's: exactly row nonempty[i]
    last = np.maximum.reduceat(position, indptr[nonempty] - e_lo)
    found = last > 0
    strategy[nonempty[found]] = indices[e_lo + last[found] - 1]
    return strategy

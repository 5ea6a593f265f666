"""Reachability on a bipartite "choose, then nature picks" game: the shape of a controller-synthesis abstraction.

A cell (player 0) picks one of its *pairs* (cell, input); the environment
then picks any successor cell of the pair.  The cells from which player 0
can force reaching ``target`` are the least fixed point of "some pair whose
successors all win"; the value of a cell is the number of steps it can
guarantee.  :func:`bipartite_reach` computes it layer by layer like
:func:`solvers.attractor`, but on the pairs' successor CSR directly: no
game graph is built (the pair layer's edges are implicit in ``pair_cell``),
and the only extra storage is the predecessor relation (one counting sort)
and a counter per pair.  The result equals :func:`solvers.attractor` on
the equivalent game (tested).  :class:`BipartiteRelation` checks and
prepares a relation once and solves it for many targets and usable-pair
masks (a controller synthesized anew for every occupancy);
:func:`bipartite_reach` is the one-call form.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import scipy.sparse as sp

from solvers._kernels import expand_ranges, unique_ids
from solvers.errors import InvalidGameError

__all__ = ["BipartiteReach", "BipartiteRelation", "bipartite_reach", "predecessors"]


class BipartiteReach(NamedTuple):
    """The fixed point of :func:`bipartite_reach`."""

    value: np.ndarray       # int64[n_cells]: guaranteed steps to the target, -1 where it cannot be forced
    pair_level: np.ndarray  # int32[n_pairs]: the layer at which the pair's successors all won (-1: never)


def predecessors(n_cells: int, succ_indptr: np.ndarray, succ_indices: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For every cell, the pairs that may land in it: the successor CSR transposed (one counting sort).

    Parameters
    ----------
    n_cells : int
        Cells on the target side of the relation.
    succ_indptr : int array (n_pairs + 1,)
        CSR row pointers of the pairs' successors.
    succ_indices : int array (n_transitions,)
        The successor cells of each pair, in CSR order.

    Returns
    -------
    pred_indptr : int64[n_cells + 1]
    pred_pairs : int32[n_transitions]

    Examples
    --------
    >>> ptr, pairs = predecessors(3, np.array([0, 2, 3]), np.array([1, 2, 2]))
    >>> ptr.tolist(), pairs.tolist()
    ([0, 0, 1, 3], [0, 0, 1])
    """
    succ_indptr = np.asarray(succ_indptr)
    succ_indices = np.asarray(succ_indices)
    m = succ_indptr.shape[0] - 1
    if succ_indices.shape[0] < 2**31 - 1:
        succ_indptr = succ_indptr.astype(np.int32, copy=False)  # scipy's index type: no conversion inside
    forward = sp.csr_matrix((np.ones(succ_indices.shape[0], dtype=np.int8), succ_indices, succ_indptr),
                            shape=(m, n_cells), copy=False)
    backward = forward.tocsc()
    return backward.indptr.astype(np.int64, copy=False), backward.indices.astype(np.int32, copy=False)


class BipartiteRelation:
    """A validated "choose, then nature picks" relation, solved for many targets and masks.

    Everything that does not depend on the target is checked and prepared
    once: the shapes and id ranges, the predecessor relation, each pair's
    successor count and, when the pairs come grouped by cell (an
    abstraction's layout), each cell's range of pairs.  A controller that
    is synthesized anew for every occupancy (the on-the-go drone) pays
    only for the fixed point itself.

    Parameters
    ----------
    n_cells : int
    pair_cell : int array (n_pairs,)
        The cell each pair belongs to (sorted or not).  Kept, not copied.
    succ_indptr : int array (n_pairs + 1,)
    succ_indices : int array (n_transitions,)
        CSR of each pair's successor cells (every pair has at least one).
    pred : (pred_indptr, pred_pairs), optional
        :func:`predecessors` of the relation, when already built (else built here).

    Raises
    ------
    InvalidGameError
        For mismatched shapes, a pair without successors, or ids out of range.

    Examples
    --------
    >>> rel = BipartiteRelation(3, np.array([0, 1]), np.array([0, 1, 2]), np.array([1, 2]))
    >>> rel.reach(np.array([False, False, True])).value.tolist()
    [2, 1, 0]
    >>> rel.reach(np.array([False, False, True]), usable=np.array([True, False])).value.tolist()
    [-1, -1, 0]
    """

    def __init__(self, n_cells: int, pair_cell: np.ndarray, succ_indptr: np.ndarray, succ_indices: np.ndarray,
                 pred: tuple[np.ndarray, np.ndarray] | None = None) -> None:
        pair_cell = np.asarray(pair_cell)  # kept in its own integer type: no copy of the abstraction's arrays
        succ_indptr = np.asarray(succ_indptr)
        succ_indices = np.asarray(succ_indices)
        if not (np.issubdtype(pair_cell.dtype, np.integer) and np.issubdtype(succ_indptr.dtype, np.integer)):
            raise InvalidGameError("pair_cell and succ_indptr must hold integers")
        n_cells = int(n_cells)
        m = pair_cell.shape[0]
        if succ_indptr.shape != (m + 1,):
            raise InvalidGameError(f"expected succ_indptr of shape ({m + 1},), got {succ_indptr.shape}")
        count = np.diff(succ_indptr)
        if m and count.min() < 1:
            raise InvalidGameError(f"pair {int(np.argmin(count))} has no successor")
        if succ_indices.size and (succ_indices.min() < 0 or succ_indices.max() >= n_cells):
            raise InvalidGameError("a successor id lies outside the cells")
        if m and (pair_cell.min() < 0 or pair_cell.max() >= n_cells):
            raise InvalidGameError("a pair's cell lies outside the cells")
        self.n_cells, self.n_pairs = n_cells, m
        self.pair_cell, self.succ_indptr, self.succ_indices = pair_cell, succ_indptr, succ_indices
        self.pred = predecessors(n_cells, succ_indptr, succ_indices) if pred is None else pred
        self._count = count.astype(np.int64)  # np.subtract.at's fast path
        # pairs grouped by cell: the pairs of a decided cell are closed at once, their counters set out of
        # reach of zero, so that they never come up as done again (no de-duplication of them)
        grouped = m and bool((np.diff(pair_cell) >= 0).all())
        self.cell_ptr = np.searchsorted(pair_cell, np.arange(n_cells + 1)) if grouped else None

    def reach(self, target: np.ndarray, usable: np.ndarray | None = None) -> BipartiteReach:
        """Cells that can force reaching ``target`` (see :func:`bipartite_reach`).

        Parameters
        ----------
        target : bool[n_cells]
            The cells to reach.
        usable : bool[n_pairs], optional
            The pairs the controller may pick (default: all).

        Returns
        -------
        BipartiteReach

        Raises
        ------
        InvalidGameError
            For masks of the wrong shape or type.
        """
        n_cells, m, pair_cell, cell_ptr = self.n_cells, self.n_pairs, self.pair_cell, self.cell_ptr
        target = np.asarray(target, dtype=bool)
        if target.shape != (n_cells,):
            raise InvalidGameError(f"expected target of shape ({n_cells},), got {target.shape}")
        if usable is not None:
            usable = np.asarray(usable)
            if usable.dtype != bool or usable.shape != (m,):
                raise InvalidGameError(f"usable must be a bool array of shape ({m},), "
                                       f"got {usable.dtype} {usable.shape}")
        rindptr, rpairs = self.pred
        count = self._count.copy()
        value = np.full(n_cells, -1, dtype=np.int64)
        value[target] = 0
        pair_level = np.full(m, -1, dtype=np.int32)
        stamp_pairs = np.empty(m, dtype=np.int32)
        stamp_cells = np.empty(n_cells, dtype=np.int32)
        frontier = np.flatnonzero(target)
        closed = np.int64(1) << np.int64(40)  # above any pair's number of successors
        if usable is not None:
            count[~usable] = closed
        if cell_ptr is not None:
            count[expand_ranges(cell_ptr, frontier)[0]] = closed
        level = 0
        while frontier.shape[0]:
            positions, _ = expand_ranges(rindptr, frontier)
            preds = rpairs[positions]
            np.subtract.at(count, preds, 1)
            done = unique_ids(preds[np.take(count, preds) == 0], stamp_pairs)
            if cell_ptr is None:
                done = done[value[pair_cell[done]] < 0]  # a decided cell's later pairs do not achieve its value
            # (grouped: a decided cell's pairs are closed, so every pair done here belongs to a new cell)
            pair_level[done] = level
            cells = unique_ids(pair_cell[done], stamp_cells)
            level += 1
            value[cells] = level
            if cell_ptr is not None:
                count[expand_ranges(cell_ptr, cells)[0]] = closed
            frontier = cells
        return BipartiteReach(value, pair_level)


def bipartite_reach(n_cells: int, pair_cell: np.ndarray, succ_indptr: np.ndarray, succ_indices: np.ndarray,
                    target: np.ndarray, pred: tuple[np.ndarray, np.ndarray] | None = None,
                    usable: np.ndarray | None = None) -> BipartiteReach:
    """Cells that can force reaching ``target``, with their values.

    One call validates and prepares the relation, then solves it; to solve
    one relation for many targets or masks, build a
    :class:`BipartiteRelation` once and call its ``reach``.

    Parameters
    ----------
    n_cells : int
        Cells on the target side of the relation.
    pair_cell : int array (n_pairs,)
        The cell each pair belongs to (sorted or not).
    succ_indptr : int array (n_pairs + 1,)
        CSR row pointers of the pairs' successors.
    succ_indices : int array (n_transitions,)
        CSR of each pair's successor cells (every pair has at least one).
    target : bool[n_cells]
        The cells to reach.
    pred : (pred_indptr, pred_pairs), optional
        :func:`predecessors` of the relation, when already built (else built here).
    usable : bool[n_pairs], optional
        The pairs the controller may pick (default: all).  An unusable pair
        never wins, whatever its successors: one relation serves many
        occupancies, each a mask (a pair whose sweep meets an obstacle).

    Returns
    -------
    BipartiteReach
        ``value[c] = 0`` on the target, ``1 + min over c's pairs of the
        largest successor value`` elsewhere in the winning domain.  A pair
        ``p`` achieves its cell's value exactly when
        ``pair_level[p] == value[pair_cell[p]] - 1`` (target cells excluded).

    Raises
    ------
    InvalidGameError
        For mismatched shapes, a pair without successors, or ids out of range.

    Examples
    --------
    >>> # cell 0 --pair 0--> {1};  cell 1 --pair 1--> {2};  cell 2 is the target; cell 3 --pair 2--> {2, 3}
    >>> r = bipartite_reach(4, np.array([0, 1, 3]), np.array([0, 1, 2, 4]), np.array([1, 2, 2, 3]),
    ...                     np.array([False, False, True, False]))
    >>> r.value.tolist(), r.pair_level.tolist()
    ([2, 1, 0, -1], [1, 0, -1])
    """
    return BipartiteRelation(n_cells, pair_cell, succ_indptr, succ_indices, pred).reach(target, usable)

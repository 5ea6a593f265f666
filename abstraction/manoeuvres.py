"""Abstractions of a body whose motion does not depend on where it is: cells × modes, manoeuvres as offsets.

A state is (cell of a :class:`~abstraction.Grid`, mode), where the *mode*
is a finite internal state (for the paper's drone: heading, pitch and
speed on a lattice, :mod:`otg_games.drone.lattice`).  A *manoeuvre* takes
one mode to another deterministically and moves the body by a displacement
that is the same in every cell, because the position does not enter the
dynamics.  So one table describes the whole relation: per manoeuvre,

* ``succ`` — the cell offsets the body may end in (relative to its cell,
  for any point of the cell), and
* ``sweep`` — the cell offsets it may pass through on the way (a superset
  of ``succ`` and of the zero offset).

The abstraction is a game, as SCOTS's: in state (c, m) the controller picks
a manoeuvre leaving mode m, the environment (the unknown point inside the
cell) picks the successor cell.  A pair (cell, manoeuvre) exists when its
whole sweep lies inside the grid; it is *usable* on an occupancy when every
swept cell is free.  The relation is built once per grid
(:func:`build_manoeuvre_abstraction`); each occupancy is only a mask
(:meth:`ManoeuvreAbstraction.usable`), and a reach controller is the
attractor of :func:`solvers.bipartite_reach` on the abstraction's own
arrays (:meth:`ManoeuvreAbstraction.synthesize`).

State ids are ``cell * n_modes + mode``; pairs are ordered by state, so
:func:`solvers.bipartite_reach` closes a decided state's pairs at once.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from abstraction.errors import GameTooLargeError, InputError
from abstraction.grid import Grid
from solvers import BipartiteRelation, expand_ranges, predecessors

__all__ = ["ManoeuvreTable", "ManoeuvreAbstraction", "ManoeuvreController", "build_manoeuvre_abstraction",
           "estimate_manoeuvre_bytes"]

# Bytes per pair (state, manoeuvre, successor pointer, usable mask, construction temporaries) and per
# transition (successor and predecessor ids, int32, and the int64 temporaries of the build), measured
# with tracemalloc on paper-3d-a's lattice and rounded up.
_BYTES_PER_PAIR = 40
_BYTES_PER_TRANSITION = 36
# Per state: value and choice (int64 each), the predecessor pointer and the solver's stamps.
_BYTES_PER_STATE = 32


@dataclass(frozen=True, eq=False)
class ManoeuvreTable:
    """The manoeuvres of a body: mode changes and the cell offsets they reach and sweep.

    Attributes
    ----------
    n_modes : int
    mode_from, mode_to : int32[M]
        Sorted by ``mode_from``.
    succ_ptr : int64[M + 1]
    succ : int64[K, ndim]
        CSR: the offsets (in cells, per axis) the body may end in.
    sweep_ptr : int64[M + 1]
    sweep : int64[S, ndim]
        CSR: the offsets it may pass through, ``succ`` and zero included.
    preference : float64[M]
        Ties between manoeuvres that achieve the same value go to the lowest
        (for the drone: the smallest input).

    Examples
    --------
    >>> t = ManoeuvreTable(1, np.array([0]), np.array([0]), np.array([0, 1]), np.array([[1, 0]]),
    ...                    np.array([0, 2]), np.array([[0, 0], [1, 0]]), np.zeros(1))
    >>> t.n_manoeuvres
    1
    """

    n_modes: int
    mode_from: np.ndarray
    mode_to: np.ndarray
    succ_ptr: np.ndarray
    succ: np.ndarray
    sweep_ptr: np.ndarray
    sweep: np.ndarray
    preference: np.ndarray

    def __post_init__(self) -> None:
        m = self.mode_from.shape[0]
        if self.mode_to.shape != (m,) or self.succ_ptr.shape != (m + 1,) or self.sweep_ptr.shape != (m + 1,) \
                or self.preference.shape != (m,):
            raise InputError("a manoeuvre table needs mode_from, mode_to, preference of one length M and "
                             "succ_ptr, sweep_ptr of length M + 1")
        if m and (np.diff(self.mode_from) < 0).any():
            raise InputError("manoeuvres must be sorted by mode_from")
        if m and (min(self.mode_from.min(), self.mode_to.min()) < 0
                  or max(self.mode_from.max(), self.mode_to.max()) >= self.n_modes):
            raise InputError(f"a manoeuvre's mode lies outside 0..{self.n_modes - 1}")
        if m and np.diff(self.succ_ptr).min() < 1:
            raise InputError("every manoeuvre needs at least one successor offset")

    @property
    def n_manoeuvres(self) -> int:
        return int(self.mode_from.shape[0])


def estimate_manoeuvre_bytes(grid: Grid, table: ManoeuvreTable, n_sources: int | None = None) -> int:
    """An upper bound of the peak bytes :func:`build_manoeuvre_abstraction` allocates.

    Every source cell is counted as a source of every manoeuvre (the grid's
    border only removes pairs), so this bounds the build before anything is
    allocated; the per-state arrays (values, the predecessor pointer) and the
    (cell, manoeuvre) existence mask are added.

    Parameters
    ----------
    grid : Grid
        The workspace's grid.
    table : ManoeuvreTable
        The drone's manoeuvre table.
    n_sources : int, optional
        Cells pairs are built from (default: all).

    Returns
    -------
    int

    Examples
    --------
    >>> t = ManoeuvreTable(1, np.array([0]), np.array([0]), np.array([0, 1]), np.array([[1, 0]]),
    ...                    np.array([0, 2]), np.array([[0, 0], [1, 0]]), np.zeros(1))
    >>> estimate_manoeuvre_bytes(Grid([[0, 2], [0, 2]], 0.5), t)
    436
    """
    sources = grid.n_cells if n_sources is None else int(n_sources)
    pairs = sources * table.n_manoeuvres
    transitions = sources * int(table.succ_ptr[-1])
    per_state = grid.n_cells * table.n_modes * _BYTES_PER_STATE + grid.n_cells * table.n_manoeuvres
    return pairs * _BYTES_PER_PAIR + transitions * _BYTES_PER_TRANSITION + per_state


@dataclass(frozen=True, eq=False)
class ManoeuvreController:
    """A reach controller on a :class:`ManoeuvreAbstraction` for one occupancy.

    Attributes
    ----------
    value : int64[n_states]
        Manoeuvres the controller guarantees to the target (0 on it, -1
        outside the winning domain).
    choice : int64[n_states]
        The pair it plays in each winning state outside the target (-1
        elsewhere): one that achieves the value; of those, the one whose
        successors' mean value is least (the most expected progress), then
        the most preferred.
    usable : bool[n_pairs]
    blocked : bool[n_cells]
        The occupancy it was synthesized for.
    """

    value: np.ndarray = field(repr=False)
    choice: np.ndarray = field(repr=False)
    usable: np.ndarray = field(repr=False)
    blocked: np.ndarray = field(repr=False)

    def wins(self, state: int) -> bool:
        """Whether ``state`` is in the winning domain.

        Parameters
        ----------
        state : int
            A state index.

        Returns
        -------
        bool
        """
        return bool(self.value[state] >= 0)


@dataclass(frozen=True, eq=False)
class ManoeuvreAbstraction:
    """The relation of :func:`build_manoeuvre_abstraction` (see the module docstring).

    Attributes
    ----------
    grid : Grid
    table : ManoeuvreTable
    pair_state : int32[P]
        Sorted.
    pair_manoeuvre : int32[P]
    succ_indptr : int64[P + 1]
    succ_indices : int32[T]
        Successor state ids.
    relation : solvers.BipartiteRelation
        The relation validated once, with its predecessors
        (:func:`solvers.predecessors`): every synthesis pays only for its
        fixed point.
    """

    grid: Grid
    table: ManoeuvreTable
    pair_state: np.ndarray = field(repr=False)
    pair_manoeuvre: np.ndarray = field(repr=False)
    succ_indptr: np.ndarray = field(repr=False)
    succ_indices: np.ndarray = field(repr=False)
    relation: BipartiteRelation = field(repr=False)

    @property
    def n_states(self) -> int:
        return self.grid.n_cells * self.table.n_modes

    @property
    def n_pairs(self) -> int:
        return int(self.pair_state.shape[0])

    @property
    def n_transitions(self) -> int:
        return int(self.succ_indices.shape[0])

    def state(self, cell: int, mode: int) -> int:
        """The state id of (cell, mode).

        Parameters
        ----------
        cell, mode : int
            The cell and the manoeuvre mode.

        Returns
        -------
        int
        """
        return int(cell) * self.table.n_modes + int(mode)

    def pair_cells(self) -> np.ndarray:
        """The cell of every pair.

        Returns
        -------
        int64[P]
        """
        return self.pair_state.astype(np.int64) // self.table.n_modes

    def usable(self, blocked: np.ndarray) -> np.ndarray:
        """bool[P]: the pairs whose every swept cell is free.

        Parameters
        ----------
        blocked : bool[n_cells]
            Cells the robot may not enter (static and dynamic obstacles).

        Returns
        -------
        bool[P]

        Raises
        ------
        InputError
            For a mask of the wrong shape.
        """
        blocked = np.asarray(blocked, dtype=bool)
        if blocked.shape != (self.grid.n_cells,):
            raise InputError(f"blocked must have one entry per cell ({self.grid.n_cells}), got {blocked.shape}")
        t = self.table
        n = self.grid.n_cells
        flat_sweep = t.sweep @ np.asarray(self.grid.strides, dtype=np.int64)
        ok = np.ones((t.n_manoeuvres, n), dtype=bool)
        free = ~blocked
        for m in range(t.n_manoeuvres):
            row = ok[m]
            for s in flat_sweep[t.sweep_ptr[m]:t.sweep_ptr[m + 1]]:
                # a pair's sweep lies inside the grid, so the flat shift never wraps for a pair that exists
                if abs(s) >= n:
                    row[:] = False  # no pair of this manoeuvre exists
                elif s >= 0:
                    row[:n - s] &= free[s:]
                else:
                    row[-s:] &= free[:n + s]
        return ok[self.pair_manoeuvre, self.pair_cells()]

    def synthesize(self, blocked: np.ndarray, target_cells: np.ndarray) -> ManoeuvreController:
        """The reach controller for the target cells (any mode) on this occupancy.

        Parameters
        ----------
        blocked : bool[n_cells]
            Cells the robot may not enter (static and dynamic obstacles).
        target_cells : bool[n_cells]
            The cells to reach.

        Returns
        -------
        ManoeuvreController

        Raises
        ------
        InputError
            For masks of the wrong shape.
        """
        target_cells = np.asarray(target_cells, dtype=bool)
        if target_cells.shape != (self.grid.n_cells,):
            raise InputError(f"target_cells must have one entry per cell ({self.grid.n_cells})")
        usable = self.usable(blocked)
        target = np.repeat(target_cells & ~np.asarray(blocked, bool), self.table.n_modes)
        result = self.relation.reach(target, usable=usable)
        value = result.value
        done = np.flatnonzero(result.pair_level >= 0)  # few of the pairs: the rest never won
        states = self.pair_state[done]
        achieving = done[(result.pair_level[done] == value[states] - 1) & ~target[states]]
        choice = np.full(self.n_states, -1, dtype=np.int64)
        if achieving.size:
            # every achieving pair keeps the guarantee; of them, the one whose successors are nearest the target
            # on average (the most progress the real body can expect), then the most preferred
            positions, lengths = expand_ranges(self.succ_indptr, achieving)
            succ_sum = np.add.reduceat(value[self.succ_indices[positions]], np.cumsum(lengths) - lengths)
            order = np.lexsort((self.table.preference[self.pair_manoeuvre[achieving]], succ_sum / lengths,
                                self.pair_state[achieving]))
            ranked = achieving[order]
            first = np.concatenate([[True], np.diff(self.pair_state[ranked]) != 0])
            choice[self.pair_state[ranked[first]]] = ranked[first]
        return ManoeuvreController(value, choice, usable, np.asarray(blocked, bool).copy())

    def mode_after(self, pair: int) -> int:
        """The mode a pair's manoeuvre ends in.

        Parameters
        ----------
        pair : int
            A (cell, mode) pair's index.

        Returns
        -------
        int
        """
        return int(self.table.mode_to[self.pair_manoeuvre[pair]])

    def successors(self, pair: int) -> np.ndarray:
        """The successor state ids of one pair.

        Parameters
        ----------
        pair : int
            A (cell, mode) pair's index.

        Returns
        -------
        int32[k]
        """
        return self.succ_indices[self.succ_indptr[pair]:self.succ_indptr[pair + 1]]

    def swept_cells(self, pairs: np.ndarray) -> np.ndarray:
        """int64[k]: the distinct cells the given pairs may sweep.

        Parameters
        ----------
        pairs : int array
            (cell, mode) pair indices.

        Returns
        -------
        int64[k]
        """
        pairs = np.asarray(pairs, dtype=np.int64)
        t = self.table
        flat_sweep = t.sweep @ np.asarray(self.grid.strides, dtype=np.int64)
        man = self.pair_manoeuvre[pairs].astype(np.int64)
        positions, lengths = expand_ranges(t.sweep_ptr, man)
        return np.unique(np.repeat(self.pair_cells()[pairs], lengths) + flat_sweep[positions])

    def closed_loop_pairs(self, controller: ManoeuvreController, states) -> np.ndarray:
        """Every pair the controller may play from ``states`` on, whatever the successors (a forward closure).

        Parameters
        ----------
        controller : ManoeuvreController
            A synthesized controller.
        states : int or int array
            Where the play may be now.

        Returns
        -------
        int64[k]
            Empty when every state is outside the domain or on the target.
        """
        frontier = np.unique(np.atleast_1d(np.asarray(states, dtype=np.int64)))
        seen = np.zeros(self.n_states, dtype=bool)
        seen[frontier] = True
        played = []
        while frontier.size:
            pairs = controller.choice[frontier]
            pairs = pairs[pairs >= 0]
            played.append(pairs)
            positions, _ = expand_ranges(self.succ_indptr, pairs)
            nxt = np.unique(self.succ_indices[positions])
            nxt = nxt[~seen[nxt]]
            seen[nxt] = True
            frontier = nxt.astype(np.int64)
        return np.concatenate(played) if played else np.zeros(0, np.int64)


def build_manoeuvre_abstraction(grid: Grid, table: ManoeuvreTable, max_bytes: int | None = None,
                                sources: np.ndarray | None = None) -> ManoeuvreAbstraction:
    """Every (cell, manoeuvre) pair whose sweep stays in the grid, its successor states, and their predecessors.

    Parameters
    ----------
    grid : Grid
        The workspace's grid.
    table : ManoeuvreTable
        Offsets with one column per grid axis.
    max_bytes : int, optional
        Refuse (before allocating) when :func:`estimate_manoeuvre_bytes` exceeds it.
    sources : bool[n_cells], optional
        Build pairs only from these cells (default: every cell).  A state
        outside them has no manoeuvre, so it never wins unless it is a
        target: pass the same cells as free to :meth:`~ManoeuvreAbstraction.usable`
        (or block the rest) to keep every sweep inside them.

    Returns
    -------
    ManoeuvreAbstraction

    Raises
    ------
    InputError
        Offsets of the wrong dimension.
    GameTooLargeError
        Over ``max_bytes``, or more than 2^31 states or transitions.

    Examples
    --------
    >>> # one mode; a manoeuvre one cell east (sweeping both cells), on a 3 x 1 strip
    >>> t = ManoeuvreTable(1, np.array([0]), np.array([0]), np.array([0, 1]), np.array([[1, 0]]),
    ...                    np.array([0, 2]), np.array([[0, 0], [1, 0]]), np.zeros(1))
    >>> a = build_manoeuvre_abstraction(Grid([[0, 3], [0, 1]], 0.5), t)
    >>> a.pair_state.tolist(), a.succ_indices.tolist()
    ([0, 1], [1, 2])
    >>> c = a.synthesize(np.zeros(3, bool), np.array([False, False, True]))
    >>> c.value.tolist(), c.choice.tolist()
    ([2, 1, 0], [0, 1, -1])
    """
    ndim = len(grid.shape)
    if table.succ.ndim != 2 or table.succ.shape[1] != ndim or table.sweep.ndim != 2 or table.sweep.shape[1] != ndim:
        raise InputError(f"manoeuvre offsets need {ndim} columns, one per grid axis")
    if sources is not None:
        sources = np.asarray(sources, dtype=bool)
        if sources.shape != (grid.n_cells,):
            raise InputError(f"sources must have one entry per cell ({grid.n_cells}), got {sources.shape}")
    need = estimate_manoeuvre_bytes(grid, table, None if sources is None else int(sources.sum()))
    if max_bytes is not None and need > max_bytes:
        raise GameTooLargeError(f"the manoeuvre abstraction needs about {need / 2**30:.1f} GiB "
                                f"(at most {max_bytes / 2**30:.1f} GiB allowed)")
    n_states = grid.n_cells * table.n_modes
    if n_states >= 2**31 or (grid.n_cells if sources is None else int(sources.sum())) * int(table.succ_ptr[-1]) >= 2**31:
        raise GameTooLargeError("the manoeuvre abstraction has more than 2^31 states or transitions")
    shape = np.asarray(grid.shape, dtype=np.int64)
    strides = np.asarray(grid.strides, dtype=np.int64)
    index = np.stack(np.unravel_index(np.arange(grid.n_cells), grid.shape), axis=1)  # (n_cells, ndim)
    # a pair exists when its sweep's bounding box stays inside the grid
    lo = np.minimum.reduceat(table.sweep, table.sweep_ptr[:-1], axis=0)
    hi = np.maximum.reduceat(table.sweep, table.sweep_ptr[:-1], axis=0)
    exists = np.ones((grid.n_cells, table.n_manoeuvres), dtype=bool)
    if sources is not None:
        exists &= sources[:, None]
    for axis in range(ndim):
        col = index[:, axis, None]
        exists &= (col + lo[None, :, axis] >= 0) & (col + hi[None, :, axis] < shape[axis])
    pair_cell, pair_man = np.nonzero(exists)  # cell-major, manoeuvres in mode order: pairs sorted by state
    del exists
    pair_state = (pair_cell * table.n_modes + table.mode_from[pair_man]).astype(np.int32)
    counts = np.diff(table.succ_ptr)[pair_man]
    succ_indptr = np.zeros(pair_cell.shape[0] + 1, dtype=np.int64)
    np.cumsum(counts, out=succ_indptr[1:])
    positions, _ = expand_ranges(table.succ_ptr, pair_man)
    flat_succ = table.succ @ strides
    succ_cells = np.repeat(pair_cell, counts)
    succ_cells += flat_succ[positions]
    del positions
    succ_indices = (succ_cells * table.n_modes + np.repeat(table.mode_to[pair_man], counts)).astype(np.int32)
    del succ_cells
    relation = BipartiteRelation(n_states, pair_state, succ_indptr, succ_indices,
                                 pred=predecessors(n_states, succ_indptr, succ_indices))
    return ManoeuvreAbstraction(grid, table, pair_state, pair_man.astype(np.int32), succ_indptr, succ_indices,
                                relation)

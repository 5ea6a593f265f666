"""Abstraction of a continuous control system: a grid over its *state*, transitions by growth bounds.

The vocabulary is SCOTS's (Rungger and Zamani): a uniform grid is given by
``lb``, ``ub`` and ``eta``; its cell centres are the multiples of ``eta``
inside ``[lb, ub]`` (to ``eta * 1e-10``) and each cell is the closed box
``centre ± eta / 2``.  The input space is gridded the same way.

For every cell (outside the obstacles) and every input the transition
relation over-approximates where the system can go in one sampling time
``tau`` (:func:`build_abstraction`):

1. the cell's centre is integrated with classical RK4 (``substeps``
   sub-steps, input held), the vector field being ``f(t, x, u, params)``
   (python-control's convention, vectorised over leading axes);
2. the cell's radius ``r = eta / 2 + z`` (``z = eta * 1e-10``) is grown by
   the user's growth bound ``growth(r, u, params)``;
3. the post box ``[x' - r' - z, x' + r' + z]``: if on any axis it reaches or
   passes the outer edge of the grid, the input is unusable in that cell
   (no successors); otherwise its successors are every cell it touches.

The result is a game (:meth:`ContinuousAbstraction.game`): the controller
picks the input, the environment the successor cell.  Reach, safety and
reach-avoid controllers come from :mod:`solvers` (:mod:`abstraction.synthesis`).

Declaring ``invariant_axes`` (axes the vector field does not depend on:
the vehicle's position) integrates one centre per distinct value of the
other axes and input, and adds the per-sub-step increments to every cell:
the same floating-point operations as integrating every cell (tested).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

import numpy as np

from abstraction._memory import release_freed_memory
from abstraction.errors import InputError
from abstraction.grid import CellIndexing, c_strides
from solvers import BipartiteRelation, GameGraph, predecessors

__all__ = ["UniformGrid", "ContinuousAbstraction", "build_abstraction", "rk4"]

VectorField = Callable[[float, np.ndarray, np.ndarray, Any], np.ndarray]
GrowthBound = Callable[[np.ndarray, np.ndarray, Any], np.ndarray]


@dataclass(frozen=True, eq=False)
class UniformGrid(CellIndexing):
    """The cells (or input values) whose centres are the multiples of ``eta`` in ``[lb, ub]``.

    Parameters
    ----------
    lb, ub, eta : array-like (n,)
        Bounds and cell widths per axis (SCOTS's ``lb``, ``ub``, ``eta``).

    Examples
    --------
    >>> g = UniformGrid([0, 0, -3.5], [10, 10, 3.5], [0.2, 0.2, 0.2])
    >>> g.shape, g.n_cells, round(float(g.first[2]), 6)
    ((51, 51, 35), 91035, -3.4)
    """

    lb: np.ndarray
    ub: np.ndarray
    eta: np.ndarray

    def __post_init__(self) -> None:
        lb, ub, eta = (np.asarray(v, dtype=float).reshape(-1) for v in (self.lb, self.ub, self.eta))
        if not (lb.shape == ub.shape == eta.shape) or lb.size == 0:
            raise InputError(f"lb, ub and eta must have one value per axis, got {lb.shape}, {ub.shape}, {eta.shape}")
        if not (np.isfinite(lb).all() and np.isfinite(ub).all() and np.isfinite(eta).all()):
            raise InputError("lb, ub and eta must be finite")
        if (eta <= 0).any():
            raise InputError(f"eta must be positive, got {eta.tolist()}")
        tol = eta * 1e-10
        first_k = np.ceil((lb - tol) / eta)
        last_k = np.floor((ub + tol) / eta)
        if (last_k < first_k).any():
            axis = int(np.flatnonzero(last_k < first_k)[0])
            raise InputError(f"no multiple of eta = {eta[axis]} lies in [{lb[axis]}, {ub[axis]}] on axis {axis}")
        for name, value in (("lb", lb), ("ub", ub), ("eta", eta)):
            value.flags.writeable = False
            object.__setattr__(self, name, value)
        object.__setattr__(self, "first", first_k * eta)
        object.__setattr__(self, "_shape", tuple(int(n) for n in (last_k - first_k + 1)))

    @property
    def shape(self) -> tuple[int, ...]:
        """Cells per axis."""
        return self._shape  # type: ignore[attr-defined]

    @property
    def last(self) -> np.ndarray:
        """The last centre on each axis."""
        return self.first + (np.asarray(self.shape) - 1) * self.eta

    def centres(self, flat=None) -> np.ndarray:
        """Centres of the given cells (all by default).

        Parameters
        ----------
        flat : int array, optional
            Flat cell indices (default: every cell).

        Returns
        -------
        float[..., n]
        """
        flat = np.arange(self.n_cells) if flat is None else flat
        return self.first + self.unravel(flat) * self.eta

    def index_of(self, points) -> np.ndarray:
        """Multi-index of the cell containing each point (SCOTS's rounding; -1 rows outside).

        Parameters
        ----------
        points : float array (..., n)
            Points (metres), the last axis the coordinates.

        Returns
        -------
        int64[..., n]
        """
        points = np.asarray(points, dtype=float)
        idx = np.floor((points - self.first + self.eta / 2) / self.eta).astype(np.int64)
        inside = np.all((idx >= 0) & (idx < np.asarray(self.shape)), axis=-1)
        return np.where(inside[..., None], idx, -1)

    def cells_meeting(self, box) -> np.ndarray:
        """Cells whose closed box meets the closed ``box`` (touching counts).

        Parameters
        ----------
        box : float array (n, 2)
            A box, one [lo, hi] pair per axis (metres).

        Returns
        -------
        bool[n_cells]
        """
        lo, hi, box, tol = self._cell_bounds(box)
        return np.all((lo <= box[:, 1] + tol) & (hi >= box[:, 0] - tol), axis=-1)

    def cells_inside(self, box) -> np.ndarray:
        """Cells whose closed box lies inside the closed ``box``.

        Parameters
        ----------
        box : float array (n, 2)
            A box, one [lo, hi] pair per axis (metres).

        Returns
        -------
        bool[n_cells]
        """
        lo, hi, box, tol = self._cell_bounds(box)
        return np.all((lo >= box[:, 0] - tol) & (hi <= box[:, 1] + tol), axis=-1)

    def _cell_bounds(self, box):
        centres = self.centres()
        return centres - self.eta / 2, centres + self.eta / 2, np.asarray(box, dtype=float), self.eta * 1e-10


def rk4(f: VectorField, x: np.ndarray, u: np.ndarray, tau: float, substeps: int, params: Any = None,
        on_step: Callable[[np.ndarray], None] | None = None) -> np.ndarray:
    """Classical RK4 over ``tau`` with ``substeps`` steps, input held (vectorised).

    Parameters
    ----------
    f : callable
        ``f(t, x, u, params)``, broadcasting over leading axes.
    x : float array (..., n)
        States, the last axis the coordinates.
    u : float array (..., m)
        Inputs, the last axis the input's coordinates.
    tau : float
        The control interval (seconds).
    substeps : int
        RK4 steps per interval.
    params : object
        Passed to ``f``.
    on_step : callable, optional
        Called with each sub-step's increment (what is added to ``x``).

    Returns
    -------
    float[..., n]

    Examples
    --------
    >>> rk4(lambda t, x, u, p: u, np.zeros(2), np.ones(2), 0.3, 10).round(12).tolist()
    [0.3, 0.3]
    """
    h = tau / substeps
    x = np.array(x, dtype=float)
    for _ in range(substeps):
        k1 = f(0.0, x, u, params)
        k2 = f(0.0, x + h / 2 * k1, u, params)
        k3 = f(0.0, x + h / 2 * k2, u, params)
        k4 = f(0.0, x + h * k3, u, params)
        step = h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        if on_step is not None:
            on_step(step)
        x = x + step
    return x


@dataclass(frozen=True, eq=False)
class ContinuousAbstraction:
    """The transition relation of a gridded control system.

    Attributes
    ----------
    states, inputs : UniformGrid
    obstacle : bool[n_cells]
        Cells with no outgoing transitions.
    pair_cell, pair_input : int32[n_pairs]
        The usable (cell, input) pairs, sorted by cell then input.
    succ_indptr : int32 or int64 [n_pairs + 1]
        int32 whenever the transitions fit (memory: the vehicle's has 2.9 M pairs).
    succ_indices : int32[n_transitions]
        Successor cells of each pair.
    pred_indptr : int64[n_cells + 1]
    pred_pairs : int32[n_transitions]
        The pairs that may land in each cell (built with the abstraction,
        as SCOTS builds its ``pre`` arrays: synthesis starts from both).
    relation : solvers.BipartiteRelation
        The same relation, validated and prepared for the fixed point
        (built with the abstraction, like ``pre``).
    """

    states: UniformGrid
    inputs: UniformGrid
    obstacle: np.ndarray = field(repr=False)
    pair_cell: np.ndarray = field(repr=False)
    pair_input: np.ndarray = field(repr=False)
    succ_indptr: np.ndarray = field(repr=False)
    succ_indices: np.ndarray = field(repr=False)
    pred_indptr: np.ndarray = field(repr=False, default=None)
    pred_pairs: np.ndarray = field(repr=False, default=None)
    relation: BipartiteRelation = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if self.pred_indptr is None or self.pred_pairs is None:
            release_freed_memory()  # the build's freed temporaries, before the largest allocation
            indptr, pairs = predecessors(self.states.n_cells, self.succ_indptr, self.succ_indices)
            object.__setattr__(self, "pred_indptr", indptr)
            object.__setattr__(self, "pred_pairs", pairs)
        relation = BipartiteRelation(self.states.n_cells, self.pair_cell, self.succ_indptr, self.succ_indices,
                                     pred=(self.pred_indptr, self.pred_pairs))
        object.__setattr__(self, "relation", relation)

    @property
    def n_pairs(self) -> int:
        """Cell-input pairs with successors."""
        return int(self.pair_cell.shape[0])

    @property
    def n_transitions(self) -> int:
        """(cell, input, successor) triples."""
        return int(self.succ_indices.shape[0])

    def game(self) -> GameGraph:
        """The abstraction as a game: cell vertices (controller) then pair vertices (environment).

        Vertex ``c < n_cells`` is cell c (player 0 picks an input); vertex
        ``n_cells + p`` is pair p (player 1 picks a successor cell).

        Returns
        -------
        GameGraph
        """
        n, m = self.states.n_cells, self.n_pairs
        owner = np.concatenate([np.zeros(n, np.int8), np.ones(m, np.int8)])
        cell_indptr = np.searchsorted(self.pair_cell, np.arange(n + 1)).astype(np.int64)
        indptr = np.concatenate([cell_indptr, cell_indptr[-1] + self.succ_indptr[1:]])
        indices = np.concatenate([(n + np.arange(m)).astype(np.int32), self.succ_indices])
        return GameGraph(owner, indptr, indices)


def _post_centres(f, states: UniformGrid, inputs: UniformGrid, x: np.ndarray, tau: float, substeps: int, params,
                  invariant_axes: Sequence[int]) -> np.ndarray:
    """The integrated centre of every (cell, input): float[n_cells, n_inputs, n]."""
    u = inputs.centres()
    if not invariant_axes:
        return rk4(f, np.broadcast_to(x[:, None, :], (x.shape[0], u.shape[0], x.shape[1])),
                   np.broadcast_to(u[None, :, :], (x.shape[0],) + u.shape), tau, substeps, params)
    inv = list(invariant_axes)
    variant = [a for a in range(states.ndim) if a not in set(inv)]
    keys, which = np.unique(x[:, variant], axis=0, return_inverse=True)
    which = which.reshape(-1)
    reps = np.zeros((keys.shape[0], states.ndim))
    reps[:, variant] = keys
    increments: list[np.ndarray] = []
    end = rk4(f, np.broadcast_to(reps[:, None, :], (keys.shape[0], u.shape[0], states.ndim)),
              np.broadcast_to(u[None, :, :], (keys.shape[0],) + u.shape), tau, substeps, params,
              on_step=increments.append)
    post = np.empty((x.shape[0], u.shape[0], states.ndim))
    post[:, :, variant] = end[which][:, :, variant]
    moved = np.broadcast_to(x[:, None, inv], (x.shape[0], u.shape[0], len(inv))).copy()
    for step in increments:  # the same additions, in the same order, as integrating every cell
        moved += step[which][:, :, inv]
    post[:, :, inv] = moved
    return post


def build_abstraction(f: VectorField, growth: GrowthBound, states: UniformGrid, inputs: UniformGrid, tau: float, *,
                      substeps: int = 10, params: Any = None, obstacle: np.ndarray | None = None,
                      invariant_axes: Sequence[int] = ()) -> ContinuousAbstraction:
    """The transition relation of ``f`` on the grids (see the module docstring).

    Parameters
    ----------
    f : callable
        ``f(t, x, u, params)``, vectorised over leading axes.
    growth : callable
        ``growth(r, u, params) -> r'``: the growth bound of a radius ``r``
        (float[n]) under input ``u`` over ``tau``.
    states, inputs : UniformGrid
        The state and input grids.
    tau : float
        Sampling time.
    substeps : int
        RK4 sub-steps per ``tau``.
    params : object
        Passed to ``f`` and ``growth``.
    obstacle : bool[n_cells], optional
        Cells without outgoing transitions (successors are not filtered).
    invariant_axes : sequence of int
        Axes ``f`` does not depend on (see the module docstring).

    Returns
    -------
    ContinuousAbstraction

    Raises
    ------
    InputError
        For a bad ``tau``, ``substeps``, obstacle mask or axis.

    Notes
    -----
    One loop over the inputs (RK4 on every centre at once) and one over
    the offsets of a post box (at most the product of its widths), never
    over cells or transitions.

    Examples
    --------
    Eleven cells of width 0.1 on [0, 1], inputs -1, 0, 1 moving two cells;
    the post box touches its neighbours too (the margin ``z``):

    >>> s = UniformGrid([0], [1], [0.1]); u = UniformGrid([-1], [1], [1])
    >>> a = build_abstraction(lambda t, x, u, p: 0.2 * u, lambda r, u, p: r, s, u, 1.0)
    >>> a.n_pairs, int(a.pair_input[0]), a.succ_indices[:3].tolist()   # cell 0 only goes right: 1, 2, 3
    (25, 2, [1, 2, 3])
    """
    if not (np.isfinite(tau) and tau > 0):
        raise InputError(f"tau must be positive and finite, got {tau!r}")
    if isinstance(substeps, bool) or not isinstance(substeps, (int, np.integer)) or substeps < 1:
        raise InputError(f"substeps must be a positive whole number, got {substeps!r}")
    if any(not 0 <= a < states.ndim for a in invariant_axes):
        raise InputError(f"invariant_axes must be axes of the state grid (0..{states.ndim - 1}), got {invariant_axes}")
    obstacle = np.zeros(states.n_cells, dtype=bool) if obstacle is None else np.asarray(obstacle, dtype=bool)
    if obstacle.shape != (states.n_cells,):
        raise InputError(f"obstacle must be a bool mask of shape ({states.n_cells},), got {obstacle.shape}")
    cells = np.flatnonzero(~obstacle)
    post = _post_centres(f, states, inputs, states.centres(cells), tau, substeps, params, invariant_axes)
    z = states.eta * 1e-10
    radius = np.stack([growth(states.eta / 2 + z, u, params) for u in inputs.centres()])   # (n_inputs, n)
    reach = radius[None, :, :] + z
    # memory: the post boxes' corners in place of the centres, and narrow integer types after
    lo_pt = post - reach
    hi_pt = post
    hi_pt += reach
    del post
    usable = np.all((lo_pt > states.first - states.eta / 2) & (hi_pt < states.last + states.eta / 2), axis=-1)
    pc, pu = np.nonzero(usable)                         # pairs, sorted by cell then input
    del usable
    pc, pu = pc.astype(np.int32), pu.astype(np.int32)
    lo = np.floor((lo_pt[pc, pu] - states.first + states.eta / 2) / states.eta).astype(np.int32)
    del lo_pt
    width = (np.floor((hi_pt[pc, pu] - states.first + states.eta / 2) / states.eta).astype(np.int32) - lo + 1)
    del hi_pt
    counts = np.prod(width, axis=1, dtype=np.int64)
    indptr = np.zeros(pc.shape[0] + 1, dtype=np.int64)
    np.cumsum(counts, out=indptr[1:])
    strides = c_strides(states.shape)
    shape = width.max(axis=0)
    offsets = np.array(list(itertools.product(*[range(int(w)) for w in shape])), dtype=np.int64)
    flat_offsets = offsets @ strides
    indices = np.empty(int(indptr[-1]), dtype=np.int32)
    chunk = max(1, 2**21 // max(1, offsets.shape[0]))
    base = inside = None
    for start in range(0, pc.shape[0], chunk):    # chunks bound the (pairs x offsets) temporaries
        stop = min(pc.shape[0], start + chunk)
        w = width[start:stop]
        inside = np.ones((stop - start, offsets.shape[0]), dtype=bool)
        for axis in range(states.ndim):
            inside &= offsets[None, :, axis] < w[:, axis, None]
        base = (lo[start:stop].astype(np.int64) @ strides)[:, None] + flat_offsets[None, :]
        indices[indptr[start]:indptr[stop]] = base[inside]
    pair_cell = cells[pc].astype(np.int32)
    if indptr[-1] < 2**31 - 1:
        indptr = indptr.astype(np.int32)
    del lo, width, counts, pc, base, inside  # before the predecessor relation is sorted: the peak
    return ContinuousAbstraction(states=states, inputs=inputs, obstacle=obstacle, pair_cell=pair_cell,
                                 pair_input=pu, succ_indptr=indptr, succ_indices=indices)

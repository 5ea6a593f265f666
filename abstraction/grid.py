"""The grid abstraction: a hyper-interval X cut into cells of half-width h.

Paper notation: X = [lo, hi] ⊂ R^n (n = 2 or 3), cells
Φ_h(x̂) = x̂ ⊕ [-h, h] with centres 2h apart starting at lo + h::

    X = [0, 1.2] x [0, 0.8], h = 0.2  ->  3 x 2 cells

      y 0.8 +-----+-----+-----+
            | 1   | 3   | 5   |      cell (i, j) has flat index
        0.4 +-----+-----+-----+      i * ny + j (C order over (nx, ny))
            | 0   | 2   | 4   |
        0.0 +-----+-----+-----+
            0    0.4   0.8   1.2  x

A point maps to the cell containing it; the upper boundary belongs to the
last cell.  A point outside X is an error.  Axis 0 is x, axis 1 is y,
axis 2 (3D) is z.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np

from abstraction.errors import InputError
from abstraction.validation import _finite_array, check_box

__all__ = ["Grid", "MAX_CELLS", "OBSTACLE_RULES", "c_strides", "corner_rule"]

#: Refuse grids with more cells than this (memory for labels and moves).
MAX_CELLS = 50_000_000


def c_strides(shape) -> np.ndarray:
    """Flat-index strides of a C-ordered array of ``shape`` (the last axis varies fastest).

    Parameters
    ----------
    shape : sequence of int
        Cells per axis.

    Returns
    -------
    int64[len(shape)]

    Examples
    --------
    >>> c_strides((25, 20)).tolist()
    [20, 1]
    """
    shape = np.asarray(shape, dtype=np.int64)
    return np.concatenate([np.cumprod(shape[::-1])[::-1][1:], [1]]).astype(np.int64)


#: When a box blocks a cell (see :class:`Grid`).
OBSTACLE_RULES: tuple[str, ...] = ("overlap", "touch")


def corner_rule(grid: "Grid", corner_cutting: bool | None) -> bool:
    """``corner_cutting`` if given, else the grid's rule.

    Parameters
    ----------
    grid : Grid
        The workspace's grid.
    corner_cutting : bool or None
        The rule asked for (None: the grid's own).

    Returns
    -------
    bool

    Examples
    --------
    >>> corner_rule(Grid([[0, 1], [0, 1]], 0.5, corner_cutting=True), None)
    True
    """
    return grid.corner_cutting if corner_cutting is None else bool(corner_cutting)


class CellIndexing:
    """What every grid derives from its ``shape``: sizes and the C-order flat index.

    Shared by :class:`Grid` and :class:`abstraction.continuous.UniformGrid`.
    """

    shape: tuple[int, ...]

    @property
    def ndim(self) -> int:
        """Number of axes."""
        return len(self.shape)

    @property
    def n_cells(self) -> int:
        """Total number of cells."""
        return int(np.prod(self.shape))

    @property
    def strides(self) -> np.ndarray:
        """int64[n]: flat-index change of a unit step along each axis (:func:`c_strides`)."""
        return c_strides(self.shape)

    def ravel(self, index: Any) -> np.ndarray:
        """Multi-index -> flat index (C order over :attr:`shape`).

        Parameters
        ----------
        index : int array (..., n)
            Grid indices, one per axis.

        Returns
        -------
        int64[...]
        """
        idx = np.asarray(index, dtype=np.int64)
        return np.ravel_multi_index(tuple(np.moveaxis(idx, -1, 0)), self.shape)

    def unravel(self, flat: Any) -> np.ndarray:
        """Flat index -> multi-index.

        Parameters
        ----------
        flat : int or int array
            Flat cell indices.

        Returns
        -------
        int64[..., n]
        """
        return np.stack(np.unravel_index(np.asarray(flat, dtype=np.int64), self.shape), axis=-1)


@dataclass(frozen=True, eq=False)
class Grid(CellIndexing):
    """A uniform grid over the box ``bounds`` with cell half-width ``h``.

    Parameters
    ----------
    bounds : array-like of shape (n, 2)
        ``[[lo_x, hi_x], [lo_y, hi_y](, [lo_z, hi_z])]``, n = 2 or 3.
    h : float
        Cell half-width (cells are 2h wide).  The extent on each axis must be
        a whole number of cells (to 1e-9 relative).

    corner_cutting : bool
        The paper-literal move rule: a diagonal move needs only its
        destination free.  Default False: every cell a diagonal sweeps must
        be free too.
    obstacle_rule : {"overlap", "touch"}
        When a box blocks a cell.  ``"overlap"`` (default): the cell overlaps
        the box with positive length on every axis.  ``"touch"``: the paper's
        ``IsObstacle``, the closed cell meets the closed box (touching at a
        face, edge or corner blocks).

    The two rules travel with the grid so that every planner, game and
    simulator built on it applies them alike; functions that take a
    ``corner_cutting`` argument use the grid's rule when it is None.

    Examples
    --------
    >>> grid = Grid([[0, 10], [0, 8]], 0.2)
    >>> grid.shape, grid.n_cells
    ((25, 20), 500)
    >>> grid.point_to_cell([0.6, 0.6]).tolist()
    [1, 1]
    >>> grid.cell_centre([1, 1]).round(9).tolist()
    [0.6, 0.6]
    """

    bounds: np.ndarray
    h: float
    corner_cutting: bool = False
    obstacle_rule: str = "overlap"

    def __post_init__(self) -> None:
        if not isinstance(self.corner_cutting, (bool, np.bool_)):
            raise InputError(f"corner_cutting must be true or false, got {self.corner_cutting!r}")
        if self.obstacle_rule not in OBSTACLE_RULES:
            raise InputError(f"obstacle_rule must be one of {list(OBSTACLE_RULES)}, got {self.obstacle_rule!r}")
        object.__setattr__(self, "corner_cutting", bool(self.corner_cutting))
        bounds = _finite_array(self.bounds, "bounds")
        if bounds.ndim != 2 or bounds.shape[1] != 2 or bounds.shape[0] not in (2, 3):
            raise InputError(f"bounds must be 2 or 3 [lo, hi] pairs, got shape {bounds.shape}")
        bounds = check_box(bounds, bounds.shape[0], "bounds")
        if isinstance(self.h, (bool, np.bool_)):
            raise InputError(f"h must be a number, got {self.h!r}")
        try:
            h = float(self.h)
        except (TypeError, ValueError):
            raise InputError(f"h must be a number, got {self.h!r}") from None
        if not np.isfinite(h) or h <= 0:
            raise InputError(f"h (the cell half-width) must be positive and finite, got {self.h!r}")
        extent = (bounds[:, 1] - bounds[:, 0]) / (2 * h)
        counts = np.rint(extent)
        if np.any(np.abs(extent - counts) > 1e-9 * np.maximum(1, extent)) or np.any(counts < 1):
            axis = int(np.flatnonzero((np.abs(extent - counts) > 1e-9 * np.maximum(1, extent)) | (counts < 1))[0])
            raise InputError(
                f"h = {h} does not divide the bounds on axis {axis}: "
                f"{bounds[axis, 1] - bounds[axis, 0]} / (2h) = {extent[axis]:.6g} cells"
            )
        total = float(np.prod(counts))
        if total > MAX_CELLS:
            raise InputError(
                f"h = {h} gives {total:.3g} cells, more than the limit of {MAX_CELLS:,}; use a coarser h"
            )
        bounds.flags.writeable = False
        object.__setattr__(self, "bounds", bounds)
        object.__setattr__(self, "h", h)
        object.__setattr__(self, "_shape", tuple(int(c) for c in counts))

    # ----------------------------------------------------------------- sizes
    @property
    def shape(self) -> tuple[int, ...]:
        """Cells per axis."""
        return self._shape  # type: ignore[attr-defined]

    @property
    def lo(self) -> np.ndarray:
        return self.bounds[:, 0]

    @property
    def hi(self) -> np.ndarray:
        return self.bounds[:, 1]

    @property
    def cell_width(self) -> float:
        """2h."""
        return 2 * self.h

    # ------------------------------------------------------------- indexing
    def contains(self, points: Any) -> np.ndarray:
        """Which points lie inside the closed box X.

        Parameters
        ----------
        points : float array (..., n)
            Points (metres), the last axis the coordinates.

        Returns
        -------
        bool[...]
        """
        pts = np.asarray(points, dtype=float)
        return np.all((pts >= self.lo) & (pts <= self.hi), axis=-1) & np.all(np.isfinite(pts), axis=-1)

    def point_to_index(self, points: Any, name: str = "point") -> np.ndarray:
        """Multi-index of the cell containing each point.

        Parameters
        ----------
        points : float array (..., n)
            Points (metres), the last axis the coordinates.
        name : str
            The argument's name, for messages.

        Returns
        -------
        int64[..., n]

        Raises
        ------
        InputError
            When a point is outside X or not finite.
        """
        pts = np.asarray(points, dtype=float)
        if pts.shape[-1:] != (self.ndim,):
            raise InputError(f"{name} must have {self.ndim} coordinates, got shape {pts.shape}")
        if not np.isfinite(pts).all():
            raise InputError(f"{name} must be finite (no NaN or inf), got {points!r}")
        outside = ~self.contains(pts)
        if np.any(outside):
            bad = pts[outside].reshape(-1, self.ndim)[0]
            raise InputError(
                f"{name} {bad.tolist()} lies outside X = {self.bounds.tolist()}"
            )
        # exact on the lattice: a point on a grid line (to 1e-9 of a cell) belongs to the upper cell,
        # whatever the rounding of (x - lo) / 2h (1.2 / 0.4 is 2.9999999999999996)
        q = (pts - self.lo) / self.cell_width
        nearest = np.rint(q)
        idx = np.where(np.abs(q - nearest) <= 1e-9, nearest, np.floor(q)).astype(np.int64)
        return np.minimum(idx, np.asarray(self.shape) - 1)

    def point_to_cell(self, points: Any, name: str = "point") -> np.ndarray:
        """Alias of :meth:`point_to_index` (multi-index of the containing cell).

        Parameters
        ----------
        points, name : as for :meth:`point_to_index`
            Points (metres) and how messages name them.

        Returns
        -------
        int64[..., n]
        """
        return self.point_to_index(points, name)

    def point_to_flat(self, points: Any, name: str = "point") -> np.ndarray:
        """Flat index of the cell containing each point.

        Parameters
        ----------
        points, name : as for :meth:`point_to_index`
            Points (metres) and how messages name them.

        Returns
        -------
        int64[...]
        """
        return self.ravel(self.point_to_index(points, name))

    def cell_centre(self, index: Any) -> np.ndarray:
        """Centre x̂ of the cell(s) with the given multi-index.

        Parameters
        ----------
        index : int array (..., n)
            Grid indices, one per axis.

        Returns
        -------
        float[..., n]
        """
        idx = np.asarray(index, dtype=float)
        return self.lo + self.h + self.cell_width * idx

    def flat_centre(self, flat: Any) -> np.ndarray:
        """Centre of the cell(s) with the given flat index.

        Parameters
        ----------
        flat : int or int array
            Flat cell indices.

        Returns
        -------
        float[..., n]
        """
        return self.cell_centre(self.unravel(flat))

    @cached_property
    def centres(self) -> np.ndarray:
        """Centres of all cells, shape (n_cells, n), in flat order."""
        return self.flat_centre(np.arange(self.n_cells))

    def cell_box(self, flat: int) -> np.ndarray:
        """The closed box Φ_h(x̂) of one cell.

        Parameters
        ----------
        flat : int
            A flat cell index.

        Returns
        -------
        float[n, 2]
        """
        c = self.flat_centre(flat)
        return np.stack([c - self.h, c + self.h], axis=-1)

    # -------------------------------------------------------------- blocking
    def box_index_range(self, box: Any, rule: str | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Per axis, the half-open index range ``[first, stop)`` of cells the box blocks.

        Under ``"overlap"`` a cell is blocked when it overlaps the box with
        positive length on every axis (touching does not block); under
        ``"touch"`` when the closed cell meets the closed box.  The box is
        clipped to X.  Coordinates within 1e-9 cells of a grid line count
        as on it.

        Parameters
        ----------
        box : float array (n, 2)
            A box, one [lo, hi] pair per axis (metres).
        rule : {"overlap", "touch"}, optional
            Default: the grid's ``obstacle_rule``.

        Returns
        -------
        first, stop : int64[n]

        Raises
        ------
        InputError
            For a malformed box or an unknown rule.
        """
        b = check_box(box, self.ndim)
        first, stop = self._index_ranges(b[None, :, 0], b[None, :, 1], rule)
        return first[0], stop[0]

    def _index_ranges(self, lo: np.ndarray, hi: np.ndarray, rule: str | None) -> tuple[np.ndarray, np.ndarray]:
        """Per box (rows of ``lo``, ``hi``) and axis, the cell indices [first, stop) it blocks under ``rule``.

        Cell k spans [k, k + 1] in cell widths; ``overlap`` needs k < hi and
        k + 1 > lo, ``touch`` k <= hi and k + 1 >= lo (a 1e-9 lattice tolerance).
        """
        rule = self.obstacle_rule if rule is None else rule
        if rule not in OBSTACLE_RULES:
            raise InputError(f"rule must be one of {list(OBSTACLE_RULES)}, got {rule!r}")
        rel_lo, rel_hi = (lo - self.lo) / self.cell_width, (hi - self.lo) / self.cell_width
        if rule == "overlap":
            first = np.floor(rel_lo + 1e-9).astype(np.int64)
            stop = np.ceil(rel_hi - 1e-9).astype(np.int64)
        else:
            first = np.ceil(rel_lo - 1 - 1e-9).astype(np.int64)
            stop = np.floor(rel_hi + 1e-9).astype(np.int64) + 1
        shape = np.asarray(self.shape)
        first, stop = np.clip(first, 0, shape), np.clip(stop, 0, shape)
        return first, np.maximum(stop, first)

    def cells_of_each_box(self, lo: np.ndarray, hi: np.ndarray, rule: str | None = None) -> np.ndarray:
        """One row per box: the cells it blocks, as :meth:`blocked_by_boxes` of that box alone (vectorised).

        Parameters
        ----------
        lo, hi : float array (k, n)
            The boxes' lower and upper corners (``lo <= hi``).
        rule : {"overlap", "touch"}, optional
            Default: the grid's ``obstacle_rule``.

        Returns
        -------
        bool[k, n_cells]

        Raises
        ------
        InputError
            For an unknown rule.

        Examples
        --------
        >>> grid = Grid([[0, 1.2], [0, 0.8]], 0.2)
        >>> grid.cells_of_each_box(np.array([[0.4, 0.0], [0.8, 0.4]]), np.array([[0.8, 0.4], [1.0, 0.8]])).tolist()
        [[False, False, True, False, False, False], [False, False, False, False, False, True]]
        """
        lo = np.atleast_2d(np.asarray(lo, dtype=float))
        hi = np.atleast_2d(np.asarray(hi, dtype=float))
        first, stop = self._index_ranges(lo, hi, rule)
        out = np.ones((lo.shape[0],) + self.shape, dtype=bool)
        for axis, size in enumerate(self.shape):
            index = np.arange(size)
            inside = (index[None, :] >= first[:, axis:axis + 1]) & (index[None, :] < stop[:, axis:axis + 1])
            view = [lo.shape[0]] + [1] * self.ndim
            view[axis + 1] = size
            out &= inside.reshape(view)
        return out.reshape(lo.shape[0], self.n_cells)  # explicit: no boxes gives (0, n_cells)

    def box_cell_lists(self, lo: np.ndarray, hi: np.ndarray, rule: str | None = None) -> np.ndarray:
        """One row per box: the flat cells it blocks (as :meth:`cells_of_each_box`), -1 padded.

        Memory is the boxes times the cells one box can block, never the
        whole grid per box (a 3D mover's thousands of positions on a grid of
        tens of thousands of cells).

        Parameters
        ----------
        lo, hi : float array (k, n)
            The boxes' lower and upper corners (``lo <= hi``).
        rule : {"overlap", "touch"}, optional
            Default: the grid's ``obstacle_rule``.

        Returns
        -------
        int64[k, width]

        Raises
        ------
        InputError
            For an unknown rule.

        Examples
        --------
        >>> grid = Grid([[0, 1.2], [0, 0.8]], 0.2)
        >>> grid.box_cell_lists(np.array([[0.4, 0.0]]), np.array([[0.8, 0.8]])).tolist()
        [[2, 3]]
        """
        lo = np.atleast_2d(np.asarray(lo, dtype=float))
        hi = np.atleast_2d(np.asarray(hi, dtype=float))
        first, stop = self._index_ranges(lo, hi, rule)
        length = np.maximum(stop - first, 0)
        span = [int(length[:, d].max(initial=0)) for d in range(self.ndim)]
        k = lo.shape[0]
        if k == 0 or 0 in span:
            return np.full((k, 1), -1, dtype=np.int64)
        steps = np.stack(np.meshgrid(*[np.arange(s) for s in span], indexing="ij"), axis=-1).reshape(-1, self.ndim)
        index = first[:, None, :] + steps[None, :, :]
        valid = np.all(steps[None, :, :] < length[:, None, :], axis=2)
        flat = index @ self.strides
        return np.where(valid, flat, -1).astype(np.int64)

    def blocked_by_boxes(self, boxes: Any, rule: str | None = None) -> np.ndarray:
        """Cells blocked by any of the closed boxes, under the grid's obstacle rule.

        Parameters
        ----------
        boxes : float array (k, n, 2)
            Boxes, one [lo, hi] pair per axis each (metres).
        rule : {"overlap", "touch"}, optional
            Default: the grid's ``obstacle_rule``.

        Returns
        -------
        bool[n_cells]

        Examples
        --------
        >>> grid = Grid([[0, 1.2], [0, 0.8]], 0.2)
        >>> grid.blocked_by_boxes([[[0.4, 0.8], [0.0, 0.4]]]).tolist()
        [False, False, True, False, False, False]
        >>> grid.blocked_by_boxes([[[0.8, 1.0], [0.4, 0.8]]]).tolist()  # touches cell 3's face only
        [False, False, False, False, False, True]
        >>> grid.blocked_by_boxes([[[0.8, 1.0], [0.4, 0.8]]], rule="touch").tolist()  # and the cells it touches
        [False, False, True, True, True, True]
        """
        mask = np.zeros(self.shape, dtype=bool)
        for box in boxes:
            first, stop = self.box_index_range(box, rule)
            mask[tuple(slice(a, b) for a, b in zip(first, stop))] = True
        return mask.reshape(-1)

"""The drone's move set: the grid moves the paper's drone can fly.

With the paper's bounds (yaw and pitch within ±30°) the drone cannot fly
most grid moves: a pure y step needs 90° of yaw, even a y-diagonal 45°.
The drone's moves (:func:`drone_moves`) are ±1 cell in x and the "knight"
moves ±2 in x with at most 1 in y and 1 in z (26.6° of yaw, at most 24° of
climb); a move is legal when every cell along its segment is free
(:func:`drone_legal_moves`).  Reverse moves are included (the drone may
fly backwards, v < 0), so the move set is symmetric and the wavefront BFS
from the goal is exact on it.
"""

from __future__ import annotations

import itertools

import numpy as np

from abstraction.errors import InputError
from abstraction.grid import Grid

__all__ = ["drone_moves", "drone_legal_moves"]


def drone_moves(ndim: int = 3) -> tuple[np.ndarray, list[np.ndarray]]:
    """The drone's moves: offsets (row 0 = stay) and the cells each one sweeps.

    Parameters
    ----------
    ndim : int
        Must be 3.

    Returns
    -------
    offsets : int64[m, 3]
    sweeps : list of int64[s, 3]
        ``sweeps[m]`` are the cell offsets that the straight segment from
        the cell centre to the destination's centre touches (boundary
        points count for both cells).

    Raises
    ------
    InputError
        When ``ndim`` is not 3.

    Examples
    --------
    >>> offsets, sweeps = drone_moves()
    >>> offsets.shape, offsets[1].tolist()
    ((21, 3), [1, 0, 0])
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
    """Which drone moves are legal from every cell: every swept cell free.

    Parameters
    ----------
    grid : Grid
        3D.
    blocked : bool[n_cells]
        Cells the robot may not enter (static and dynamic obstacles).

    Returns
    -------
    legal : bool[n_cells, m]
    offsets : int64[m]
        Flat-index change of each move.

    Raises
    ------
    InputError
        When the grid is not 3D.

    Examples
    --------
    >>> g = Grid([[0, 2], [0, 2], [0, 2]], 0.5)
    >>> legal, offsets = drone_legal_moves(g, np.zeros(g.n_cells, bool))
    >>> bool(legal[0, 0]), bool(offsets[1] == g.strides[0])
    (True, True)
    """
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
    return np.ascontiguousarray(legal.reshape(offsets.shape[0], -1).T), offsets @ grid.strides

"""The bitset attractor of "agent on a grid vs. a one-cell mover" games (``method="bitset"``).

The product game of an agent moving on a 2D grid (stay or one of the 4
neighbours) against one obstacle that does the same inside a zone (the
pursuit game of shared/BENCHMARKS.md, and one-mover cases on a grid) has
a regular structure: the agent's moves are *shifts* of the agent-cell
index and the mover's moves shifts of the mover-cell index.  This module
solves its reachability game without ever storing an edge:

* vertex sets are bitsets of shape (zone rows, zone cols, grid rows,
  words), one bit per (mover cell, agent cell), a grid row packed into
  64-bit words;
* the planner's predecessor operator is four bit/word shifts and ORs;
* the environment's is five slices along the mover axes and ANDs;
* each layer of the attractor is ~30 array operations on ~200 KB at
  50 x 40, whatever the number of edges (7.8 M there).

It computes exactly what :func:`solvers.attractor` computes on the
explicit game built by :func:`abstraction.build_product_game` (same
regions, same ranks; tested), for the planner's and the environment's
vertices.  The explicit route stays the general one; this is the fast
path for its most common special case.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from abstraction.errors import InputError
from abstraction.grid import Grid

__all__ = ["MoverGameAttractor", "mover_game_attractor"]

_AGENT_MOVES = ((0, 0), (1, 0), (-1, 0), (0, 1), (0, -1))
_DIAGONALS = ((1, 1), (1, -1), (-1, 1), (-1, -1))
_ONES = np.uint64(0xFFFFFFFFFFFFFFFF)


@dataclass(frozen=True, eq=False)
class MoverGameAttractor:
    """Regions and ranks of the planner's and environment's vertices.

    Ranks are kept in the zone's bounding box, ``[zone row, zone col, grid
    row, grid col]``; query them by flat cells with :meth:`planner_rank` and
    :meth:`env_rank` (vectorised).  Invalid pairs (a wall, the agent on the
    mover, a mover outside its zone) have rank -1.

    Attributes
    ----------
    layers : int
        Number of attractor layers.
    """

    grid: Grid
    origin: tuple[int, int]          # grid (row, col) of the zone box's corner
    rank_p: np.ndarray = field(repr=False)
    rank_e: np.ndarray = field(repr=False)
    layers: int = 0
    diagonal: bool = False

    def _lookup(self, rank: np.ndarray, mover_cells, agent_cells) -> np.ndarray:
        ncol = self.grid.shape[1]
        w = np.asarray(mover_cells, dtype=np.int64)
        a = np.asarray(agent_cells, dtype=np.int64)
        wr, wc = np.divmod(w, ncol)
        wr, wc = wr - self.origin[0], wc - self.origin[1]
        ar, ac = np.divmod(a, ncol)
        inside = (wr >= 0) & (wr < rank.shape[0]) & (wc >= 0) & (wc < rank.shape[1])
        out = np.full(np.broadcast(w, a).shape, -1, dtype=np.int32)
        vals = rank[np.clip(wr, 0, rank.shape[0] - 1), np.clip(wc, 0, rank.shape[1] - 1), ar, ac]
        return np.where(inside, vals, out)

    def planner_rank(self, mover_cells, agent_cells) -> np.ndarray:
        """Rank of the planner vertices (agent to move); -1 outside the region."""
        return self._lookup(self.rank_p, mover_cells, agent_cells)

    def env_rank(self, mover_cells, agent_cells) -> np.ndarray:
        """Rank of the environment vertices (mover to move); -1 outside the region."""
        return self._lookup(self.rank_e, mover_cells, agent_cells)

    def winnable(self, agent_cell: int, mover_cell: int) -> bool:
        """Can the agent force the goal from (agent, mover), agent to move?"""
        return bool(self.planner_rank(mover_cell, agent_cell) >= 0)

    def planner_move(self, agent_cell: int, mover_cell: int) -> int:
        """The strategy: the agent's next cell (rank-decreasing), or -1 outside the region."""
        r = int(self.planner_rank(mover_cell, agent_cell))
        if r <= 0:
            return -1
        nrow, ncol = self.grid.shape
        row, col = divmod(int(agent_cell), ncol)
        best, best_rank = -1, r
        for dr, dc in _AGENT_MOVES + (_DIAGONALS if self.diagonal else ()):
            rr, cc = row + dr, col + dc
            if 0 <= rr < nrow and 0 <= cc < ncol:
                nxt = rr * ncol + cc
                er = int(self.env_rank(mover_cell, nxt))
                if 0 <= er < best_rank:
                    best, best_rank = nxt, er
        return best


def _pack(mask: np.ndarray, words: int) -> np.ndarray:
    """(..., rows, cols) bool -> (..., rows, words) uint64, bit j of a row = column j."""
    cols = mask.shape[-1]
    pad = np.zeros(mask.shape[:-1] + (words * 64,), dtype=bool)
    pad[..., :cols] = mask
    packed = np.packbits(pad.reshape(pad.shape[:-1] + (words, 64)), axis=-1, bitorder="little")
    return np.ascontiguousarray(packed).view(np.uint64).reshape(mask.shape[:-1] + (words,))


def _window(size: int, d: int) -> tuple[slice, slice]:
    """Slices (dst, src) with ``out[dst] = arr[src]`` meaning ``out[i] = arr[i + d]``."""
    if d >= 0:
        return slice(0, max(0, size - d)), slice(min(d, size), size)
    return slice(min(-d, size), size), slice(0, max(0, size + d))


def _column_shifts(won: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(plus, minus)``: plus[.., j] = won[.., j + 1] and minus[.., j] = won[.., j - 1] (bitwise, with carries)."""
    one, sixty_three = np.uint64(1), np.uint64(63)
    plus = won >> one
    plus[..., :-1] |= won[..., 1:] << sixty_three
    minus = won << one
    minus[..., 1:] |= won[..., :-1] >> sixty_three
    return plus, minus


def _agent_predecessors(won: np.ndarray, diagonal: bool) -> np.ndarray:
    """Pairs from which one agent move (stay, a neighbour, a diagonal) lands in ``won``."""
    plus, minus = _column_shifts(won)
    out = won | plus | minus
    # row + 1 and row - 1 are whole words; with diagonals, of the column-shifted sets too
    rows = (won, plus, minus) if diagonal else (won,)
    for x in rows:
        out[..., :-1, :] |= x[..., 1:, :]
        out[..., 1:, :] |= x[..., :-1, :]
    return out


class _BitPlaneRank:
    """Ranks kept as bit-planes: a layer's new bits are ORed into the planes of
    its number, ~log2(layers) word operations a layer; decoded once at the end."""

    def __init__(self, shape: tuple[int, ...]) -> None:
        self.shape = shape
        self.planes: list[np.ndarray] = []

    def add(self, new: np.ndarray, layer: int) -> None:
        while (1 << len(self.planes)) <= layer:
            self.planes.append(np.zeros(self.shape, dtype=np.uint64))
        for b, plane in enumerate(self.planes):
            if layer >> b & 1:
                plane |= new

    def decode(self, won: np.ndarray, ncol: int) -> np.ndarray:
        def unpack(bits: np.ndarray) -> np.ndarray:
            raw = np.unpackbits(bits.view(np.uint8), axis=-1, bitorder="little")
            return raw.reshape(bits.shape[:-1] + (-1,))[..., :ncol]

        rank = np.zeros(self.shape[:-1] + (ncol,), dtype=np.int32)
        for b, plane in enumerate(self.planes):
            rank |= unpack(plane).astype(np.int32) << b
        rank[~unpack(won).astype(bool)] = -1
        return rank


def mover_game_attractor(
    grid: Grid,
    static_blocked: np.ndarray,
    zone: np.ndarray,
    goal_cell: int,
    *,
    collision: Literal["forbid", "lose"] = "lose",
    connectivity: Literal["axis", "full"] = "axis",
) -> MoverGameAttractor:
    """Attractor of "agent reaches the goal" in the agent-vs-mover game, by shifts.

    Parameters
    ----------
    grid : Grid
        2D; the agent and the mover move stay + 4 neighbours.
    static_blocked : bool[n_cells]
        Cells blocked by static obstacles.
    zone : bool[n_cells]
        Cells the mover may occupy (static cells excluded automatically).
    goal_cell : int
        The goal's flat cell.
    collision : {"forbid", "lose"}
        "lose": the mover may step onto the agent, which loses (the
        pursuit benchmark); "forbid": it may not (the paper's rule).
    connectivity : {"axis", "full"}
        4 neighbours, or 8 with diagonals and no corner rule (both players).

    Returns
    -------
    MoverGameAttractor

    Notes
    -----
    Round structure as in :func:`abstraction.build_product_game` with
    T = 1: the agent moves (never onto the mover or a wall), then the
    mover; the agent wins when its move lands on the goal (the mover is
    never there then).  Cost per layer: O(zone · rows · words) word
    operations; no edge is ever stored.

    Examples
    --------
    >>> g = Grid([[0, 5], [0, 5]], 0.5)
    >>> zone = np.zeros(25, bool); zone[[12]] = True          # a mover that cannot move
    >>> sol = mover_game_attractor(g, np.zeros(25, bool), zone, goal_cell=24)
    >>> sol.winnable(0, 12), int(sol.planner_rank(12, 0))     # 8 agent moves, 7 mover turns
    (True, 15)
    """
    if grid.ndim != 2:
        raise InputError("the bitset attractor handles 2D grids")
    if collision not in ("forbid", "lose"):
        raise InputError(f"collision must be 'forbid' or 'lose', got {collision!r}")
    if connectivity not in ("axis", "full"):
        raise InputError(f"connectivity must be 'axis' or 'full', got {connectivity!r}")
    diagonal = connectivity == "full"
    nrow, ncol = grid.shape
    free = ~np.asarray(static_blocked, dtype=bool).reshape(nrow, ncol)
    zone2 = np.asarray(zone, dtype=bool).reshape(nrow, ncol) & free
    if not zone2.any():
        raise InputError("the mover's zone has no free cell")
    rows_z, cols_z = np.nonzero(zone2)
    r0, r1, c0, c1 = rows_z.min(), rows_z.max() + 1, cols_z.min(), cols_z.max() + 1
    zr, zc = r1 - r0, c1 - c0
    words = (ncol + 63) // 64
    in_zone = zone2[r0:r1, c0:c1]                               # mover positions that exist
    # valid (mover, agent) pairs: agent on a free cell, not on the mover, mover in the zone
    valid = np.broadcast_to(free, (zr, zc, nrow, ncol)).copy()
    oi, oj = np.meshgrid(np.arange(zr), np.arange(zc), indexing="ij")
    valid[oi, oj, oi + r0, oj + c0] = False
    valid &= in_zone[:, :, None, None]
    valid_bits = _pack(valid, words)
    goal = np.zeros((nrow, ncol), dtype=bool)
    goal.flat[goal_cell] = True
    target = _pack(np.broadcast_to(goal, (zr, zc, nrow, ncol)), words) & valid_bits
    # mover moves: (dr, dc, available at each mover position, pairs it would land on the agent)
    mover_moves = []
    for dr, dc in _AGENT_MOVES + (_DIAGONALS if diagonal else ()):
        (dst_r, src_r), (dst_c, src_c) = _window(zr, dr), _window(zc, dc)
        ok = np.zeros((zr, zc), dtype=bool)
        ok[dst_r, dst_c] = in_zone[dst_r, dst_c] & in_zone[src_r, src_c]
        onto = np.zeros((zr, zc, nrow, ncol), dtype=bool)
        ii, jj = np.nonzero(ok)
        onto[ii, jj, ii + r0 + dr, jj + c0 + dc] = True
        # bits that pass this move's test regardless: the move is not available there,
        # or ("forbid") it would land on the agent, which the mover may not do
        pass_mask = np.where(ok[:, :, None, None], np.uint64(0), _ONES) * np.ones((1, 1, nrow, words), np.uint64)
        if collision == "forbid":
            pass_mask |= _pack(onto, words)
        mover_moves.append(((dst_r, dst_c), (src_r, src_c), pass_mask))

    won_p = target.copy()
    won_e = target.copy()
    rank_p = _BitPlaneRank(won_p.shape)
    rank_e = _BitPlaneRank(won_e.shape)
    layer = 0
    all_ok = np.empty_like(won_p)
    moved = np.zeros_like(won_p)
    while True:
        layer += 1
        new_p = _agent_predecessors(won_e, diagonal) & valid_bits & ~won_p
        all_ok.fill(_ONES)
        for dst, src, pass_mask in mover_moves:
            moved[dst] = won_p[src]  # moved[o] = won_p[o + move]; outside the window pass_mask is all ones
            np.bitwise_or(moved, pass_mask, out=moved)
            all_ok &= moved
        new_e = all_ok & valid_bits & ~won_e
        if not new_p.any() and not new_e.any():
            break
        won_p |= new_p
        won_e |= new_e
        rank_p.add(new_p, layer)
        rank_e.add(new_e, layer)
    return MoverGameAttractor(grid=grid, origin=(int(r0), int(c0)), rank_p=rank_p.decode(won_p, ncol),
                              rank_e=rank_e.decode(won_e, ncol), layers=layer - 1, diagonal=diagonal)

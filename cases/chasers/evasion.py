"""The evasion fixpoint: can the robot keep out of a chasing block forever?  Bit arrays, no explicit game.

Arrays over every (robot cell, block position) pair, the last axis packed
64 to a word; the robot's moves are a dilation along the robot's axes, the
block's an erosion along its own; one greatest fixpoint per glitch count.
See :func:`evasion_winning`.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np

__all__ = ["evasion_winning"]

#: The evasion fixpoint works on slabs of rows of about this many bytes (they stay in the cache), on two threads.
_BLOCK_BYTES = 1 << 20
_THREADS = 2


class _Bits:
    """Boolean arrays over (robot cell, block position), the last axis packed 64 to a word.

    Bits past the last position along the packed axis are kept 1 (what an
    erosion reads past the edge: "no move there").  ``shift(a, axis, by,
    fill)`` gives ``out[i] = a[i + by]`` with ``fill`` past the edge; along
    the packed axis only ``fill = True`` is needed (the obstacle's moves).
    """

    def __init__(self, n_last: int) -> None:
        self.n_last = int(n_last)
        self.n_words = max(1, -(-self.n_last // 64))
        pad = self.n_words * 64 - self.n_last
        self.pad = np.uint64(0) if pad == 0 else np.uint64(((1 << pad) - 1) << (64 - pad))
        self.ones = np.uint64(0xFFFFFFFFFFFFFFFF)

    def pack(self, a: np.ndarray) -> np.ndarray:
        padded = np.ones(a.shape[:-1] + (self.n_words * 64,), dtype=bool)
        padded[..., : self.n_last] = a
        packed = np.packbits(padded.reshape(a.shape[:-1] + (self.n_words, 64)), axis=-1, bitorder="little")
        return np.ascontiguousarray(packed).view(np.uint64).reshape(a.shape[:-1] + (self.n_words,))

    def bit(self, a: np.ndarray, index: tuple[int, ...]) -> bool:
        *head, last = index
        return bool((int(a[tuple(head) + (last // 64,)]) >> (last % 64)) & 1)

    def shift(self, a: np.ndarray, axis: int, by: int, fill: bool) -> np.ndarray:
        if axis == a.ndim - 1:
            return self._shift_packed(a, by)
        out = np.empty_like(a)
        n = a.shape[axis]
        src = [slice(None)] * a.ndim
        dst = [slice(None)] * a.ndim
        edge = [slice(None)] * a.ndim
        if by > 0:
            src[axis], dst[axis], edge[axis] = slice(by, n), slice(0, n - by), slice(n - by, n)
        else:
            src[axis], dst[axis], edge[axis] = slice(0, n + by), slice(-by, n), slice(0, -by)
        out[tuple(dst)] = a[tuple(src)]
        out[tuple(edge)] = self.ones if fill else np.uint64(0)
        if not fill:
            out[tuple(edge)][..., -1] |= self.pad
        return out

    def _shift_packed(self, a: np.ndarray, by: int) -> np.ndarray:
        one, top = np.uint64(1), np.uint64(63)
        if by > 0:  # bit i <- bit i + 1: the next word's low bit comes in at the top
            out = a >> one
            out[..., :-1] |= a[..., 1:] << top
            out[..., -1] |= one << top  # past the end: "no move" (1)
        else:  # bit i <- bit i - 1
            out = a << one
            out[..., 1:] |= a[..., :-1] >> top
            out[..., 0] |= one
        out[..., -1] |= self.pad
        return out

    @staticmethod
    def _halves(a: np.ndarray, axis: int):
        lo = [slice(None)] * a.ndim
        hi = [slice(None)] * a.ndim
        lo[axis], hi[axis] = slice(0, -1), slice(1, None)
        return tuple(lo), tuple(hi)

    def line_min(self, a: np.ndarray, axis: int) -> np.ndarray:
        """AND over offsets -1, 0, +1 along ``axis`` (1 past the edge: nothing to AND there)."""
        if axis == a.ndim - 1:
            return a & self.shift(a, axis, 1, True) & self.shift(a, axis, -1, True)
        lo, hi = self._halves(a, axis)
        out = a.copy()
        out[lo] &= a[hi]
        out[hi] &= a[lo]
        return out

    def line_max(self, a: np.ndarray, axis: int) -> np.ndarray:
        """OR over offsets -1, 0, +1 along ``axis`` (0 past the edge: nothing to OR there)."""
        lo, hi = self._halves(a, axis)
        out = a.copy()
        out[lo] |= a[hi]
        out[hi] |= a[lo]
        return out

    def every_move(self, a: np.ndarray, axes: tuple[int, ...], moves: str, stay: bool) -> np.ndarray:
        """AND of ``a`` over the block's offsets along ``axes`` (with or without staying)."""
        if moves == "king":
            if stay:
                out = a
                for ax in axes:
                    out = self.line_min(out, ax)
                return out
            # every offset but 0: those with a nonzero last coordinate, then the rest with it 0
            last = axes[-1]
            rest = a
            for ax in axes[:-1]:
                rest = self.line_min(rest, ax)
            out = self.shift(rest, last, 1, True) & self.shift(rest, last, -1, True)
            if len(axes) > 1:
                out &= self.every_move(a, axes[:-1], moves, stay=False)
            return out
        out = a.copy() if stay else np.full_like(a, self.ones)
        for ax in axes:
            out &= self.shift(a, ax, 1, True) & self.shift(a, ax, -1, True)
        return out

    def some_move(self, a: np.ndarray, axes: tuple[int, ...]) -> np.ndarray:
        """OR of ``a`` over the robot's moves (-1, 0, +1 on every axis)."""
        out = a
        for ax in axes:
            out = self.line_max(out, ax)
        return out


def evasion_winning(grid_shape, lattice_shape, lattice_lo, block, moves: str, half_speed: bool, glitches: int,
                    start_cell: int, start_position: int, *, max_work: int, cells_per_round: int
                    ) -> tuple[bool | None, int]:
    """Whether the robot can keep out of a chasing block forever, from the start (module docstring).

    Arrays over (robot cell, block position): ``W[m][g]`` holds the states at
    the robot's turn (after both moved) from which it stays safe, ``m`` the
    block's "moved at the last change", ``g`` glitches spent.  The layers are
    solved from ``g = c`` down (a glitch only leads up), each as a greatest
    fixpoint started from the layer above (a superset: fewer glitches left
    is a stronger environment), so every layer takes a few rounds.

    Parameters
    ----------
    grid_shape : tuple of int
        The robot's grid.
    lattice_shape : tuple of int
        The block's positions per axis.
    lattice_lo : int array
        The lowest cell index of position 0 per axis.
    block : int array
        The block's size in cells per axis.
    moves : {"king", "rook"}
        The block's offsets (the robot's are the king's).
    half_speed : bool
        The glitch rule.
    glitches : int
        The budget c.
    start_cell, start_position : int
        The initial robot cell (flat) and block position (lattice index).
    max_work : int
        Budget in (cell, position) pairs times rounds.
    cells_per_round : int
        Pairs per round (the arrays' size).

    Returns
    -------
    won : bool or None
        None when the budget ran out.
    rounds : int
        Fixpoint rounds computed.
    """
    ndim = len(grid_shape)
    r_axes = tuple(range(ndim))
    o_axes = tuple(range(ndim, 2 * ndim))
    bits = _Bits(lattice_shape[-1])
    # safe[r, o]: the robot's cell r is outside the block at position o (packed along the last position axis)
    inside = np.ones(tuple(grid_shape) + tuple(lattice_shape), dtype=bool)
    for d in range(ndim):
        r = np.arange(grid_shape[d])
        o = np.arange(lattice_shape[d]) + lattice_lo[d]
        along = (r[:, None] >= o[None, :]) & (r[:, None] < o[None, :] + block[d])
        shape = [1] * (2 * ndim)
        shape[d], shape[ndim + d] = grid_shape[d], lattice_shape[d]
        inside &= along.reshape(shape)
    safe = bits.pack(~inside)
    del inside
    start = tuple(int(x) for x in np.unravel_index(start_cell, grid_shape)) + \
        tuple(int(x) for x in np.unravel_index(start_position, lattice_shape))
    budget_rounds = max(1, max_work // max(1, cells_per_round))
    n0 = int(grid_shape[0])
    row_bytes = max(1, safe[:1].nbytes)
    step = max(1, _BLOCK_BYTES // row_bytes)
    blocks = [(lo, min(lo + step, n0)) for lo in range(0, n0, step)]

    def dilate_rows(e: np.ndarray, lo: int, hi: int, a: int) -> np.ndarray:
        # the robot's moves over a slab of rows [a, b) around [lo, hi): rows lo..hi-1 see both neighbours
        d = e
        for ax in r_axes[1:]:
            d = bits.line_max(d, ax)
        return bits.line_max(d, 0)[lo - a : hi - a]

    pool = ThreadPoolExecutor(max_workers=_THREADS) if len(blocks) > 1 else None

    def sweep(step_rows) -> bool:
        # one round over every block of rows (on two threads: numpy releases the GIL); True when nothing changed.
        # Every block must run (a short-circuit would cancel the rest): the results are listed first.
        if pool is None:
            return all([step_rows(block) for block in blocks])
        return all(list(pool.map(step_rows, blocks)))

    try:
        return _evasion_rounds(bits, safe, start, half_speed, glitches, moves, o_axes, sweep, dilate_rows, n0,
                               budget_rounds)
    finally:
        if pool is not None:
            pool.shutdown()


def _evasion_rounds(bits, safe, start, half_speed, glitches, moves, o_axes, sweep, dilate_rows, n0, budget_rounds):
    """The rounds of :func:`evasion_winning`: one layer per glitch count, each a greatest fixpoint."""
    rounds = 0

    if not half_speed:
        w = safe.copy()
        while True:
            rounds += 1
            if rounds > budget_rounds:
                return None, rounds
            new = np.empty_like(w)

            def one(block, w=w, new=new) -> bool:
                lo, hi = block
                a, b = max(lo - 1, 0), min(hi + 1, n0)
                new[lo:hi] = safe[lo:hi] & dilate_rows(bits.every_move(w[a:b], o_axes, moves, stay=True), lo, hi, a)
                return np.array_equal(new[lo:hi], w[lo:hi])

            done = sweep(one)
            w = new
            if done:
                break
        return bits.bit(w, start), rounds
    w0 = safe.copy()  # m = 0 (free to move)
    w1 = safe.copy()  # m = 1 (must stand still unless it glitches)
    above_moves = None  # every non-staying move into layer g + 1's W1
    for g in range(glitches, -1, -1):
        while True:
            rounds += 1
            if rounds > budget_rounds:
                return None, rounds
            new0, new1 = np.empty_like(w0), np.empty_like(w1)

            def one(block, w0=w0, w1=w1, new0=new0, new1=new1, above=above_moves) -> bool:
                lo, hi = block
                a, b = max(lo - 1, 0), min(hi + 1, n0)
                e0 = w0[a:b] & bits.every_move(w1[a:b], o_axes, moves, stay=False)
                new0[lo:hi] = safe[lo:hi] & dilate_rows(e0, lo, hi, a)
                e1 = w0[a:b] if above is None else w0[a:b] & above[a:b]
                new1[lo:hi] = safe[lo:hi] & dilate_rows(e1, lo, hi, a)
                return np.array_equal(new0[lo:hi], w0[lo:hi]) and np.array_equal(new1[lo:hi], w1[lo:hi])

            done = sweep(one)
            w0, w1 = new0, new1
            if done:
                break
        if g > 0:
            above_moves = bits.every_move(w1, o_axes, moves, stay=False)
    return bits.bit(w1, start), rounds

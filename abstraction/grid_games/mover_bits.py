"""The game against any number of movers, as bit rows over the grid's cells: no edge is stored.

The movers' joint position is the leading axes of every set (one axis per
axis of each mover's position grid, :mod:`cases.kinds.case4.lattice`), the
robot's cell the bits of the last axis (64 cells a word).  The planner's
moves are shifts of the bit rows, masked by where the moves are legal; a
mover's choice is an *erosion* of the set along its own position axes: the
mover may go to any position within its reach (a box of positions), so the
robot wins at (movers, cell) when it wins after every such move, which is
an AND over a window along each of the mover's axes (separable: one window
per axis).  Positions the mover may never take (a static obstacle, the
goal) and positions that would take the robot's cell are neutral in that
AND (they are not moves).

One iteration adds one agent move to what the robot can force, so the
iteration at which a vertex joins is its minimax number of agent moves
(every level of the period's counter is a layer: a constant period T has
T planner layers, then the movers' stages).

What it does not see: the covered path (the simulator's movers keep off
the cells the robot has covered), so its environment is at least as strong
as the real one: a win here is a real win within the same bound; a loss
is a real one only when a play of the environment's strategy that keeps
off the covered path replays (the caller checks).

>>> grid_cells = 3 * 64
>>> x = np.zeros((1, 3), dtype=np.uint64); x[0, 1] = 1      # cell 64
>>> int(np.flatnonzero(unpack_cells(shift_cells(x, -1), grid_cells)[0])[0])  # bit a of the result: x at a - 1
65
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from abstraction.grid import Grid, corner_rule
from abstraction.moves import Connectivity, legal_moves, move_set
from abstraction.strategy import StatelessStrategy, StrategyView

__all__ = ["MoverBits", "MoverAxes", "solve_mover_bits", "mover_bits_bytes", "shift_cells", "unpack_cells",
           "pack_cells", "MoverBitsStrategy", "trap_cells", "trapping_move", "UNWON"]

_ALL = np.uint64(0xFFFFFFFFFFFFFFFF)


def pack_cells(mask: np.ndarray) -> np.ndarray:
    """bool[..., n_cells] -> uint64[..., words]: bit a of the row is cell a.

    Parameters
    ----------
    mask : bool[..., n_cells]
        Rows of cells.

    Returns
    -------
    uint64[..., ceil(n_cells / 64)]
    """
    mask = np.asarray(mask, dtype=bool)
    n = mask.shape[-1]
    words = max(1, -(-n // 64))
    pad = np.zeros(mask.shape[:-1] + (words * 64,), dtype=bool)
    pad[..., :n] = mask
    packed = np.packbits(pad.reshape(mask.shape[:-1] + (words, 64)), axis=-1, bitorder="little")
    return np.ascontiguousarray(packed).view(np.uint64).reshape(mask.shape[:-1] + (words,))


def unpack_cells(words: np.ndarray, n_cells: int) -> np.ndarray:
    """The inverse of :func:`pack_cells`.

    Parameters
    ----------
    words : uint64[..., w]
        Packed rows.
    n_cells : int
        Cells to keep.

    Returns
    -------
    bool[..., n_cells]
    """
    words = np.ascontiguousarray(words, dtype=np.uint64)
    bits = np.unpackbits(words.view(np.uint8).reshape(words.shape[:-1] + (-1,)), axis=-1, bitorder="little")
    return bits[..., :n_cells].astype(bool)


def shift_cells(x: np.ndarray, d: int, out: np.ndarray | None = None, scratch: np.ndarray | None = None
                ) -> np.ndarray:
    """The rows with bit a taken from bit a + d of ``x`` (zero where that is outside the row).

    Parameters
    ----------
    x : uint64[..., w]
        Packed rows.
    d : int
        The cell offset.
    out, scratch : uint64[..., w], optional
        Buffers to write into (no allocation on the hot path); ``out`` must not be ``x``.

    Returns
    -------
    uint64[..., w]
    """
    w = x.shape[-1]
    out = np.empty_like(x) if out is None else out
    if d == 0:
        np.copyto(out, x)
        return out
    q, r = divmod(abs(int(d)), 64)
    if q >= w:
        out[...] = 0
        return out
    r64, back = np.uint64(r), np.uint64(64 - r)
    if d > 0:
        np.right_shift(x[..., q:], r64, out=out[..., : w - q])
        out[..., w - q:] = 0
        if r and w - q - 1 > 0:
            part = out[..., : w - q - 1] if scratch is None else scratch[..., : w - q - 1]
            if scratch is None:
                out[..., : w - q - 1] |= x[..., q + 1:] << back
            else:
                np.left_shift(x[..., q + 1:], back, out=part)
                out[..., : w - q - 1] |= part
    else:
        np.left_shift(x[..., : w - q], r64, out=out[..., q:])
        out[..., :q] = 0
        if r and w - q - 1 > 0:
            if scratch is None:
                out[..., q + 1:] |= x[..., : w - q - 1] >> back
            else:
                part = scratch[..., : w - q - 1]
                np.right_shift(x[..., : w - q - 1], back, out=part)
                out[..., q + 1:] |= part
    return out


@dataclass(frozen=True, eq=False)
class MoverAxes:
    """One mover as the bit game sees it: a grid of positions, the cells each blocks, its reach.

    Attributes
    ----------
    shape : tuple of int
        Positions per axis of its position grid.
    reach : int64[n_axes]
        The largest change of position per axis in one step.
    cells : bool[n_positions, n_cells]
        The cells each position blocks (positions in C order of ``shape``).
    allowed : bool[n_positions]
        Positions it may move to (not onto static obstacles or the goal).
    initial : int
        Its initial position.
    """

    shape: tuple[int, ...]
    reach: np.ndarray
    cells: np.ndarray = field(repr=False)
    allowed: np.ndarray = field(repr=False)
    initial: int

    @property
    def n_positions(self) -> int:
        """Positions."""
        return int(np.prod(self.shape))


def mover_bits_bytes(n_cells: int, movers, period: int, *, ranks: bool = True) -> int:
    """An upper bound of the bit game's peak memory (its sets, ranks and temporaries; no swept-cell masks).

    Parameters
    ----------
    n_cells : int
        Cells of the grid.
    movers : sequence of MoverAxes
        The movers.
    period : int
        The constant period T.
    ranks : bool
        With every vertex's value kept (:func:`solve_mover_bits`).

    Returns
    -------
    int
    """
    joint = int(np.prod([m.n_positions for m in movers], dtype=object))
    words = max(1, -(-n_cells // 64))
    one_set = joint * words * 8
    sets = (3 * period + 2 * len(movers) + 10) * one_set
    kept = (period + 1) * joint * n_cells * 2 if ranks else 0
    return int(sets + kept + joint * n_cells)


@dataclass(frozen=True, eq=False)
class MoverBits:
    """The solved bit game (see the module docstring).

    Attributes
    ----------
    movers : tuple of MoverAxes
        The movers.
    n_cells : int
        Cells of the grid.
    period : int
        The constant period T.
    rank : uint16[T, *positions, n_cells]
        The minimax number of agent moves from (counter c, positions, cell);
        :data:`UNWON` where the robot cannot force the goal (or did not
        need to be looked at: the start's value was reached first).
    env_rank : uint16[*positions, n_cells]
        The same for the environment's first stage after a period (the
        robot's cell after its last move of the period).
    won : list of uint64 arrays
        The final sets: the planner layers, then each stage of the movers.
    start_value : int
        The start's minimax number of agent moves (-1: the robot cannot force the goal).
    complete : bool
        The iteration ran to its fixed point (every vertex's value is known).
    iterations : int
        Iterations run.
    word_ops : int
        64-bit word operations they counted (the work the budget counts).
    """

    movers: tuple[MoverAxes, ...]
    n_cells: int
    period: int
    rank: np.ndarray = field(repr=False)
    env_rank: np.ndarray = field(repr=False)
    won: list = field(repr=False)
    start_value: int
    complete: bool
    iterations: int
    word_ops: int = 0

    @property
    def joint_shape(self) -> tuple[int, ...]:
        """The positions' axes: each mover's position grid, in order."""
        return tuple(s for m in self.movers for s in m.shape)

    def index(self, positions) -> tuple[int, ...]:
        """The leading-axes index of a joint position (one position id per mover).

        Parameters
        ----------
        positions : sequence of int
            Each mover's position.

        Returns
        -------
        tuple of int
        """
        out: list[int] = []
        for m, p in zip(self.movers, positions):
            out.extend(int(i) for i in np.unravel_index(int(p), m.shape))
        return tuple(out)


#: Rank of a vertex the robot cannot force to the goal.
UNWON = np.iinfo(np.uint16).max


def _broadcast(mask: np.ndarray, mover: int, movers) -> np.ndarray:
    """A mover's per-position array [n_positions, ...] as an array over every mover's axes."""
    lead = []
    for j, m in enumerate(movers):
        lead.extend(m.shape if j == mover else [1] * len(m.shape))
    return mask.reshape(tuple(lead) + mask.shape[1:])


def solve_mover_bits(grid: Grid, static_blocked: np.ndarray, start: int, goal: int, movers, period: int = 1, *,
                     corner_cutting: bool | None = None, connectivity: Connectivity = "full",
                     max_iterations: int = UNWON - 1, keep_off: np.ndarray | None = None, ranks: bool = True,
                     max_word_ops: int | None = None, mask_bytes: int = 1 << 30) -> MoverBits:
    """Solve the game against the movers by bit rows (module docstring).

    Parameters
    ----------
    grid : Grid
        The grid.
    static_blocked : bool[n_cells]
        Static obstacles.
    start, goal : int
        Flat cells.
    movers : sequence of MoverAxes
        The movers (their legality never depends on each other).
    period : int
        A constant period T (moves between changes).
    corner_cutting : bool, optional
        Default: the grid's rule.
    connectivity : {"full", "axis"}
        The robot's moves.
    max_iterations : int
        At most this many agent moves (values above it count as not won).
    keep_off : bool[n_cells], optional
        Cells no mover may move onto (a weaker environment: a position that
        would block one of them is no move; see :func:`trap_cells`).
    ranks : bool
        Keep every vertex's value (the strategy needs them; a proof of the
        environment's win does not: its sets suffice).
    max_word_ops : int, optional
        Work budget in 64-bit word operations (counted from the sizes, so
        the same on every machine); past it the run stops incomplete.
    mask_bytes : int
        Precompute each move's legality over every joint position when it
        fits in this many bytes (one shift per move per iteration instead of
        one per swept cell).

    Returns
    -------
    MoverBits
    """
    movers = tuple(movers)
    n = grid.n_cells
    static_blocked = np.asarray(static_blocked, dtype=bool)
    corner_cutting = corner_rule(grid, corner_cutting)
    ms = move_set(grid.ndim, connectivity)
    offsets = ms.offsets @ grid.strides
    static_legal = legal_moves(grid, static_blocked, corner_cutting=corner_cutting, connectivity=connectivity)
    ok_move = [pack_cells(static_legal[:, m]) for m in range(ms.n_moves)]
    joint_shape = tuple(s for m in movers for s in m.shape)
    # cells each joint position blocks (OR over the movers), then the cells free of everything
    blocked = np.zeros(joint_shape + (ok_move[0].shape[0],), dtype=np.uint64)
    covers = []
    for i, m in enumerate(movers):
        packed = pack_cells(m.cells)
        covers.append(_broadcast(packed, i, movers))
        blocked = blocked | covers[-1]
    free = ~blocked & pack_cells(~static_blocked[None, :])[0]  # the padding past the last cell stays 0
    goal_bits = pack_cells(np.eye(1, n, goal, dtype=bool))[0]
    neutral = []
    for i, m in enumerate(movers):
        allowed = m.allowed.copy()  # where it may move to (staying is a move of its own: see erode)
        if keep_off is not None:
            allowed &= ~(m.cells & np.asarray(keep_off, dtype=bool)[None, :]).any(axis=1)
        not_a_move = np.where(allowed, np.uint64(0), _ALL)[:, None] * np.ones(ok_move[0].shape[0], dtype=np.uint64)
        neutral.append(_broadcast(not_a_move, i, movers) | covers[i])

    sweeping = [m for m in range(1, ms.n_moves) if not corner_cutting and ms.sweeps[m]]
    one_set = int(np.prod(joint_shape, dtype=object)) * ok_move[0].shape[0] * 8
    masks = {}
    if len(sweeping) * one_set <= mask_bytes:  # each diagonal's swept cells, free for every joint position
        for m in sweeping:
            mask = np.broadcast_to(ok_move[m], free.shape).copy()
            for sub in ms.sweeps[m]:
                mask &= shift_cells(free, int(offsets[sub]))
            masks[m] = mask

    buf, buf2, scratch = np.empty_like(free), np.empty_like(free), np.empty_like(free)

    def planner_pre(x: np.ndarray) -> np.ndarray:
        """Vertices with a legal move into ``x`` (the goal counts as won)."""
        target = (x | goal_bits) & free
        out = target.copy()  # "stay" (the cell itself, free)
        for m in range(1, ms.n_moves):
            got = shift_cells(target, int(offsets[m]), buf, scratch)
            if m in masks:
                got &= masks[m]
            else:
                got &= ok_move[m]
                for sub in ([] if corner_cutting else ms.sweeps[m]):
                    got &= shift_cells(free, int(offsets[sub]), buf2, scratch)
            out |= got
        out &= free
        return out

    # word operations of one iteration: a shift and two masks per move and layer, a window per mover axis
    per_iteration = one_set // 8 * (period * (4 * ms.n_moves + 4) + sum(2 * int(r.sum()) + 3 for r in
                                                                         (m.reach for m in movers)))
    if max_word_ops is not None:
        max_iterations = min(max_iterations, max(1, int(max_word_ops) // max(1, per_iteration)))

    def erode(y: np.ndarray, i: int) -> np.ndarray:
        """Mover i's choice: won where every position within reach (a move) leads into ``y``, staying too."""
        stay = y | covers[i]  # staying is always a move (a position on the robot's cell is no state)
        y = y | neutral[i]
        start_axis = sum(len(movers[j].shape) for j in range(i))
        for d, r in enumerate(movers[i].reach.tolist()):
            axis = start_axis + d
            if r == 0:
                continue
            out = y.copy()
            size = y.shape[axis]
            for delta in range(1, r + 1):
                if delta >= size:
                    break
                lo = [slice(None)] * y.ndim
                hi = [slice(None)] * y.ndim
                lo[axis], hi[axis] = slice(0, size - delta), slice(delta, size)
                out[tuple(lo)] &= y[tuple(hi)]   # position q looks at q + delta
                out[tuple(hi)] &= y[tuple(lo)]   # and at q - delta
            y = out
        return y & stay

    start_index = tuple(s for m in movers for s in np.unravel_index(m.initial, m.shape))
    rank_shape = (period,) + joint_shape + (n,) if ranks else (period,) + (1,) * len(joint_shape) + (1,)
    rank = np.full(rank_shape, UNWON, dtype=np.uint16)
    env_rank = np.full(rank_shape[1:], UNWON, dtype=np.uint16)
    layers = [np.broadcast_to(goal_bits, joint_shape + goal_bits.shape).copy() & free for _ in range(period)]
    if ranks:
        for c in range(period):
            rank[(c,) + (slice(None),) * len(joint_shape) + (goal,)] = 0
    stages = [None] * len(movers)
    k, complete = 0, False
    start_value = 0 if start == goal else -1
    before_env = np.zeros_like(layers[0])
    while start_value < 0 and k < max_iterations:
        y = layers[0] | goal_bits
        for i in reversed(range(len(movers))):
            y = erode(y, i)
            stages[i] = y
        if ranks:
            _stamp(env_rank, stages[0] & ~before_env, k, n)
        before_env = stages[0]
        new = []
        for c in range(period):
            nxt = layers[c + 1] if c + 1 < period else stages[0]
            new.append(layers[c] | planner_pre(nxt))
        k += 1
        changed = False
        for c in range(period):
            grown = new[c] & ~layers[c]
            if ranks:
                changed |= _stamp(rank[c], grown, k, n)
            else:
                changed |= bool(grown.any())
        layers = new
        if (unpack_cells(layers[0][start_index][None, :], n)[0, start]):
            start_value = k
        if not changed:
            complete = True
            break
    return MoverBits(movers=movers, n_cells=n, period=period, rank=rank, env_rank=env_rank,
                     won=layers + stages, start_value=int(start_value), complete=complete, iterations=k,
                     word_ops=int(k * per_iteration))


def _stamp(rank: np.ndarray, bits: np.ndarray, value: int, n_cells: int) -> bool:
    """Write ``value`` into ``rank`` (positions x cells) at the set bits of ``bits``; whether any was set.

    Only the non-zero words are unpacked: a level adds few vertices.
    """
    flat = bits.reshape(-1)
    nonzero = np.flatnonzero(flat)
    if not nonzero.shape[0]:
        return False
    words = bits.shape[-1]
    unpacked = np.unpackbits(flat[nonzero].view(np.uint8).reshape(-1, 8), axis=1, bitorder="little").astype(bool)
    which, bit = np.nonzero(unpacked)
    cell = (nonzero[which] % words) * 64 + bit
    joint = nonzero[which] // words
    keep = cell < n_cells
    rank.reshape(-1, n_cells)[joint[keep], cell[keep]] = value
    return True


@dataclass(frozen=True, eq=False)
class MoverBitsStrategy(StatelessStrategy):
    """The bit game's minimax strategy, played period by period.

    Its view's observation is every mover's position (one id per mover).

    Attributes
    ----------
    solved : MoverBits
        The solved game.
    grid : Grid
        The grid.
    static_blocked : bool[n_cells]
        Static obstacles.
    corner_cutting : bool, optional
        Default: the grid's rule.
    """

    solved: MoverBits
    grid: Grid
    static_blocked: np.ndarray = field(repr=False)
    corner_cutting: bool | None = None

    def plan(self, view: StrategyView) -> np.ndarray | None:
        """The moves of a period that keep decreasing the value, or None outside the won region.

        Parameters
        ----------
        view : StrategyView
            Its observation: the movers' positions.

        Returns
        -------
        int64[k] or None
        """
        if view.observation is None:
            return None
        solved = self.solved
        idx = solved.index(view.observation)
        cell = int(view.cell)
        value = int(solved.rank[(0,) + idx + (cell,)])
        if value == UNWON:
            return None
        blocked = self.static_blocked | view.blocked
        legal = legal_moves(self.grid, blocked, corner_cutting=self.corner_cutting)
        offsets = move_set(self.grid.ndim).offsets @ self.grid.strides
        path = [cell]
        for c in range(solved.period):
            if cell == view.goal:
                break
            dest = cell + offsets
            ok = legal[cell] & (dest >= 0) & (dest < solved.n_cells)
            best, best_cell = UNWON, -1
            for m in np.flatnonzero(ok).tolist():
                d = int(dest[m])
                if d == view.goal:
                    best, best_cell = 0, d
                    break
                r = solved.rank[(c + 1,) + idx + (d,)] if c + 1 < solved.period else solved.env_rank[idx + (d,)]
                r = int(r)
                if r < best:
                    best, best_cell = r, d
            if best_cell < 0 or best == UNWON:
                return None
            cell = best_cell
            path.append(cell)
        return np.asarray(path, dtype=np.int64)


def trap_cells(grid: Grid, static_blocked: np.ndarray, start: int, goal: int, solved: MoverBits, *,
               corner_cutting: bool | None = None, connectivity: Connectivity = "full") -> np.ndarray:
    """Every cell the robot can stand on while the movers keep it out of its winning region.

    A forward search from the start over the vertices the robot does not
    win: its every legal move, and every choice of the movers that stays
    out of the robot's winning region.  When the robot does not win from
    the start, the cells it can ever cover, whatever it does and whichever
    trapping choices the movers make, are among these.

    Parameters
    ----------
    grid : Grid
        The grid.
    static_blocked : bool[n_cells]
        Static obstacles.
    start, goal : int
        Flat cells.
    solved : MoverBits
        A solved game, run to its fixed point, the start not won.
    corner_cutting : bool, optional
        Default: the grid's rule.
    connectivity : {"full", "axis"}
        The robot's moves.

    Returns
    -------
    bool[n_cells]
    """
    movers = solved.movers
    n = grid.n_cells
    static_blocked = np.asarray(static_blocked, dtype=bool)
    corner_cutting = corner_rule(grid, corner_cutting)
    ms = move_set(grid.ndim, connectivity)
    offsets = ms.offsets @ grid.strides
    static_legal = legal_moves(grid, static_blocked, corner_cutting=corner_cutting, connectivity=connectivity)
    ok_move = [pack_cells(static_legal[:, m]) for m in range(ms.n_moves)]
    joint_shape = solved.joint_shape
    words = ok_move[0].shape[0]
    blocked = np.zeros(joint_shape + (words,), dtype=np.uint64)
    covers = []
    for i, m in enumerate(movers):
        covers.append(_broadcast(pack_cells(m.cells), i, movers))
        blocked = blocked | covers[-1]
    free = ~blocked & pack_cells(~static_blocked[None, :])[0]
    period = solved.period
    layers, stages = solved.won[:period], solved.won[period:]
    lost_layers = [free & ~w for w in layers]
    lost_stages = [~w for w in stages]
    start_index = tuple(s for m in movers for s in np.unravel_index(m.initial, m.shape))
    seen = [np.zeros(joint_shape + (words,), dtype=np.uint64) for _ in range(period)]
    seen[0][start_index] = pack_cells(np.eye(1, n, start, dtype=bool))[0]
    seen[0] &= lost_layers[0]
    allowed = []
    for i, m in enumerate(movers):
        allowed.append(_broadcast(np.where(m.allowed, _ALL, np.uint64(0))[:, None] * np.ones(words, dtype=np.uint64),
                                  i, movers))

    def moves_from(x: np.ndarray) -> np.ndarray:
        """Cells reached by one legal move (stay included) from ``x``, under the same positions."""
        out = x.copy()
        for m in range(1, ms.n_moves):
            got = shift_cells(x & ok_move[m], -int(offsets[m])) & free  # bit a + d from bit a
            for sub in ([] if corner_cutting else ms.sweeps[m]):
                got &= shift_cells(free, int(offsets[sub]) - int(offsets[m]))
            out |= got
        return out

    def dilate(y: np.ndarray, i: int) -> np.ndarray:
        """Mover i's choices from ``y``: staying, or any allowed position within reach off the robot's cell."""
        stay = y
        start_axis = sum(len(movers[j].shape) for j in range(i))
        for d, r in enumerate(movers[i].reach.tolist()):
            axis = start_axis + d
            out = y.copy()
            size = y.shape[axis]
            for delta in range(1, min(r, size - 1) + 1):
                lo = [slice(None)] * y.ndim
                hi = [slice(None)] * y.ndim
                lo[axis], hi[axis] = slice(0, size - delta), slice(delta, size)
                out[tuple(hi)] |= y[tuple(lo)]
                out[tuple(lo)] |= y[tuple(hi)]
            y = out
        return (y & allowed[i] & ~covers[i]) | stay

    while True:
        grown = False
        ends = moves_from(seen[period - 1]) & lost_stages[0] if stages else None
        for c in range(period - 1):
            new = moves_from(seen[c]) & lost_layers[c + 1]
            if (new & ~seen[c + 1]).any():
                seen[c + 1] |= new
                grown = True
        if ends is not None:
            y = ends
            for i in range(len(movers)):
                y = dilate(y, i)
                nxt = lost_stages[i + 1] if i + 1 < len(movers) else lost_layers[0]
                y &= nxt
            if (y & ~seen[0]).any():
                seen[0] |= y
                grown = True
        if not grown:
            break
    cells = np.zeros(n, dtype=bool)
    for layer in seen:
        cells |= unpack_cells(np.bitwise_or.reduce(layer.reshape(-1, words), axis=0)[None, :], n)[0]
    return cells


def trapping_move(solved: MoverBits, positions, cell: int, *, keep_off: np.ndarray | None = None) -> list[int] | None:
    """The movers' next positions that keep the robot out of its winning region (one mover after the other).

    Each mover in turn takes a position within its reach (or stays) that is
    a move (allowed, off ``keep_off``, off the robot's cell) and leads out of
    the robot's winning region of the next stage.

    Parameters
    ----------
    solved : MoverBits
        A solved game (the start not won).
    positions : sequence of int
        Every mover's position now.
    cell : int
        The robot's cell at the change.
    keep_off : bool[n_cells], optional
        Cells no mover may move onto (as the game was solved).

    Returns
    -------
    list of int or None
        None when every choice of some mover lets the robot win (the
        environment was not in its region).
    """
    movers, period = solved.movers, solved.period
    layers, stages = solved.won[:period], solved.won[period:]
    now = [int(p) for p in positions]
    word, bit = divmod(int(cell), 64)
    for i, m in enumerate(movers):
        after = stages[i + 1] if i + 1 < len(movers) else layers[0]
        q = np.asarray(np.unravel_index(now[i], m.shape))
        box = np.stack(np.meshgrid(*[np.arange(max(0, a - r), min(s, a + r + 1))
                                     for a, r, s in zip(q, m.reach, m.shape)], indexing="ij"), axis=-1)
        cand = np.ravel_multi_index(tuple(box.reshape(-1, len(m.shape)).T), m.shape)
        ok = m.allowed[cand] & ~m.cells[cand, cell]
        if keep_off is not None:
            ok &= ~(m.cells[cand] & keep_off[None, :]).any(axis=1)
        ok |= cand == now[i]  # staying is always a move
        chosen = None
        for p in [now[i]] + [int(c) for c in cand[ok] if c != now[i]]:
            trial = now[:i] + [p] + now[i + 1:]
            if not (int(after[solved.index(trial)][word]) >> bit) & 1:
                chosen = p
                break
        if chosen is None:
            return None
        now[i] = chosen
    return now

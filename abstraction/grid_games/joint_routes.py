"""Routes through two movers met together: seen both at once, cross the first, then outrun the second.

A sufficient condition for the robot to win against two movers whose cells
touch, so that they cannot be met one at a time (:mod:`abstraction.grid_games.gap_routes`
needs a cell no mover covers between them): a window roamed by mover 0 that
opens straight into the room roamed by mover 1.

* The robot walks a *prefix* from the start to a decision cell d that no
  mover covers and sees both movers' values (v0, v1).
* **First leg**, chosen for (v0, v1): a route through cells mover 1 never
  covers, safe against v0, to a cell c, then a *tail* of at most
  :data:`MAX_TAIL` moves from c into mover 1's cells, safe against both,
  ending at the first cell e that mover 0 never covers.
* **Second leg**, chosen at e for mover 1's value then: a route safe
  against it, off mover 0's cells, to a cell no mover covers from which
  the goal is reached without entering a mover's cells.

"Safe against v" is gap-routes' rule, paced by the period: the robot sees
the movers at a period's start, and under a constant period T a mover has
changed at most ceil(j / T) - 1 times before the j-th move since then (at
most j - 1 under any schedule, which is what a varying one gets), so a
move is safe when every cell it enters or sweeps has an *arrival time*
a (:func:`abstraction.grid_games.gap_routes.arrival_times`) with j <= a * T.  Waiting
never helps against this rule (a move safe later is safe earlier), so every
leg is its earliest route, without waits.  Seen again at e (the next period
start after L moves), mover 1 has changed at most ceil(L / T) times since
v1, so the first leg is good for v1 when every value that near v1 (and not
covering e: the robot stands there) has a second leg from e.  A tail may be
empty: the route itself reaches e without meeting mover 1.

Every leg is found for all values at once, by time-expanded searches over
bit rows (one bit per value): the first leg's route by a forward search of
first arrival times against mover 0; the second leg by a backward search
with a deadline of B moves against mover 1, for every e at once; the tails
enumerated.  Then, for every v0, the tails it can start in time cover
every v1 (an OR of bit rows), the shortest first legs first, which gives
the first leg's longest length.

The bound: prefix, the wait for a period's start at d, the longest first
leg, the wait at e, and B (an upper bound, not the minimax).  Choices (not
fixed by the design): a tail has at most :data:`MAX_TAIL` moves, the first
leg's route at most :data:`_FIRST_LEG_MOVES`; the decision cells tried are
one to three moves in front of mover 0's cells, nearest its centre first;
the deadline B is the longest second leg's static distance plus each of
:data:`_SLACKS` in turn.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from abstraction.grid_games.cell_strategies import descend_first
from abstraction.env_model import EnvModel
from abstraction.errors import MemoryCeilingExceeded
from abstraction.grid_games.gap_routes import LegFollower, arrival_times
from abstraction.grid import Grid
from abstraction.moves import flat_offsets, legal_moves, move_set
from abstraction.search import bfs_distances, grid_distances

__all__ = ["JointRoutes", "JointObservedRoutes", "joint_routes", "joint_routes_bytes"]

#: Moves of a tail (the part of the first leg that meets both movers).
MAX_TAIL = 2

#: Decision cells tried (nearest to mover 0's cells first, then one and two cells farther back).
_CANDIDATES = 4

#: Longest first-leg route searched (moves before the tail).
_FIRST_LEG_MOVES = 12

#: Deadlines of the second leg tried, beyond its longest static distance to the goal.
_SLACKS = (0, 1, 2, 3, 5, 8)

_FAR = np.iinfo(np.int16).max // 2


# ---------------------------------------------------------------------------------------- bit rows
def _words(n_values: int) -> int:
    return max(1, (n_values + 63) // 64)


def _pack(bits: np.ndarray, words: int) -> np.ndarray:
    """uint64[rows, words]: bool[rows, n] packed little-endian, one bit per column."""
    padded = np.zeros((bits.shape[0], words * 64), dtype=bool)
    padded[:, :bits.shape[1]] = bits
    return np.packbits(padded, axis=1, bitorder="little").view(np.uint64)


def _unpack(rows: np.ndarray, n: int) -> np.ndarray:
    """bool[rows, n]: the inverse of :func:`_pack`."""
    return np.unpackbits(rows.view(np.uint8), axis=1, bitorder="little")[:, :n].astype(bool)


@dataclass(frozen=True, eq=False)
class _Mover:
    """A mover's arrival times over its cells, with per-step bit rows "safe to touch at move j"."""

    times: np.ndarray       # int32[n_values, k], at most _FAR
    column: np.ndarray      # int64[n_cells]: the cell's column in ``times``, k off the mover's cells
    n_values: int
    period: int             # T: move j after a period start is safe against arrival time a when j <= a * T

    @classmethod
    def of(cls, comp, static_blocked: np.ndarray, period: int) -> "_Mover":
        cells = np.flatnonzero(comp.occupancy.any(axis=0) & ~static_blocked)
        column = np.full(static_blocked.shape[0], cells.shape[0], dtype=np.int64)
        column[cells] = np.arange(cells.shape[0])
        return cls(np.minimum(arrival_times(comp, cells), _FAR), column, comp.n_values, int(period))

    def safe_rows(self, moves: int, values: np.ndarray | None = None) -> np.ndarray:
        """uint64[moves + 1, k + 1, words]: row [j, col] has the values against which move j may touch col.

        That is, whose arrival time a at col has j <= a * T.

        Column k (cells the mover never covers) is all ones; ``values``
        keeps only those values (a search for one observed value).
        """
        times = self.times if values is None else self.times[values]
        n = times.shape[0]
        words = _words(n)
        out = np.empty((moves + 1, times.shape[1] + 1, words), dtype=np.uint64)
        ones = _pack(np.ones((1, n), dtype=bool), words)[0]
        for j in range(moves + 1):
            out[j, :-1] = _pack((times.astype(np.int64) * self.period >= j).T, words)
            out[j, -1] = ones
        return out

    def slack(self, cells: np.ndarray, when: np.ndarray, values: np.ndarray | None = None) -> np.ndarray:
        """int16[rows, n_values]: the latest start for which every ``cells[r, s]`` (its move ``when[r, s]``) is safe.

        ``cells`` is padded with -1 (no cell).  A running minimum over the
        slots, each a gather of the scaled arrival times (int16 throughout:
        two rows-by-values arrays at most).
        """
        times = self.times if values is None else self.times[values]
        k = times.shape[1]
        scaled = np.empty((k + 1, times.shape[0]), dtype=np.int16)      # (columns, values): rows gather whole
        scaled[:k] = np.minimum(times.T.astype(np.int64) * self.period, _FAR)
        scaled[k] = _FAR
        col = np.where(cells >= 0, self.column[np.maximum(cells, 0)], k)
        out = np.full((cells.shape[0], times.shape[0]), _FAR, dtype=np.int16)
        for s in range(col.shape[1]):
            slot = scaled[col[:, s]]
            slot -= when[:, s].astype(np.int16)[:, None]
            np.minimum(out, slot, out=out)
        np.maximum(out, -1, out=out)
        return out


@dataclass(frozen=True, eq=False)
class _ZoneMoves:
    """The legal moves between cells of a zone, per move: source and destination rows, touched columns."""

    cells: np.ndarray           # int64[z]: the zone's flat cells
    moves: tuple                # (src rows, dst rows, int64[len, 1 + sweeps] mover columns) per move

    @classmethod
    def of(cls, grid: Grid, legal: np.ndarray, zone: np.ndarray, column: np.ndarray) -> "_ZoneMoves":
        cells = np.flatnonzero(zone)
        row = np.full(grid.n_cells, -1, dtype=np.int64)
        row[cells] = np.arange(cells.shape[0])
        offsets = flat_offsets(grid)
        sweeps = move_set(grid.ndim).sweeps
        moves = []
        for m in range(1, offsets.shape[0]):
            src = cells[legal[cells, m]]
            dst = src + offsets[m]
            inside = row[dst] >= 0
            src, dst = src[inside], dst[inside]
            touched = [dst] + [src + offsets[s] for s in sweeps[m]]
            moves.append((row[src], row[dst], np.stack([column[t] for t in touched], axis=1)))
        return cls(cells, tuple(moves))

    def row(self, n_cells: int) -> np.ndarray:
        out = np.full(n_cells, -1, dtype=np.int64)
        out[self.cells] = np.arange(self.cells.shape[0])
        return out


def _first_arrivals(zm: _ZoneMoves, safe: np.ndarray, start_row: int, n_values: int) -> np.ndarray:
    """int16[n_values, z]: the first move after which each zone cell is reached safely, per value (_FAR: never).

    A forward time-expanded search, every value at once (bit rows), from
    ``start_row`` at move 0, within ``safe.shape[0] - 1`` moves.
    """
    words = safe.shape[2]
    z = zm.cells.shape[0]
    reached = np.zeros((z, words), dtype=np.uint64)
    reached[start_row] = safe[0, -1]
    first = np.full((n_values, z), _FAR, dtype=np.int16)
    first[:, start_row] = 0
    for j in range(1, safe.shape[0]):
        grown = reached.copy()
        for src, dst, cols in zm.moves:
            bits = reached[src]
            for t in range(cols.shape[1]):
                bits = bits & safe[j, cols[:, t]]
            grown[dst] |= bits
        new = grown & ~reached
        rows = np.flatnonzero(new.any(axis=1))
        if not rows.size:
            break
        hit = _unpack(new[rows], n_values)       # (rows, values)
        r_idx, v_idx = np.nonzero(hit)
        first[v_idx, rows[r_idx]] = j
        reached = grown
    return first


def _deadline_sets(zm: _ZoneMoves, safe: np.ndarray, done_by: np.ndarray) -> np.ndarray:
    """uint64[z, words]: per zone cell, the values from which a safe route ends in time, seen at move 0.

    ``done_by[r]`` is the latest move at which standing on row r finishes
    (-1: never).  A backward search over the moves ``B = safe.shape[0] - 1``
    down to 0, every value at once.
    """
    words = safe.shape[2]
    if safe.shape[0] == 0 or zm.cells.shape[0] == 0:  # no move left, or no zone cell: no route ends in time
        return np.zeros((zm.cells.shape[0], words), dtype=np.uint64)
    ones = safe[0, -1]
    deadline = safe.shape[0] - 1
    won = np.zeros((zm.cells.shape[0], words), dtype=np.uint64)
    won[done_by >= deadline] = ones
    for j in range(deadline - 1, -1, -1):
        new = won.copy()
        new[done_by >= j] = ones
        for src, dst, cols in zm.moves:
            bits = won[dst]
            for t in range(cols.shape[1]):
                bits = bits & safe[j + 1, cols[:, t]]
            new[src] |= bits
        won = new
    return won


def _route_back(zm: _ZoneMoves, safe: np.ndarray, first: np.ndarray, end_row: int) -> list[int]:
    """Rows of the earliest safe route to ``end_row``, walked back over the first arrivals of one value.

    ``safe`` has one word (one value), ``first`` its first arrivals
    (:func:`_first_arrivals`).  A predecessor on a route reached at move
    j was itself first reached at move j - 1 (a move safe later is safe
    earlier), so the route has no waits.
    """
    path = [int(end_row)]
    for j in range(int(first[end_row]), 0, -1):
        here = path[-1]
        for src, dst, cols in zm.moves:
            hit = np.flatnonzero((dst == here) & (first[src] == j - 1))
            hit = hit[(np.bitwise_and.reduce(safe[j, cols[hit], 0], axis=1) & np.uint64(1)).astype(bool)]
            if hit.size:
                path.append(int(src[hit[0]]))
                break
        else:  # pragma: no cover - a first arrival has a predecessor
            raise AssertionError("no safe predecessor of a first arrival")
    return path[::-1]


# ---------------------------------------------------------------------------------------- the solver
@dataclass(frozen=True, eq=False)
class JointRoutes:
    """What :func:`joint_routes` found, with the tables its strategy chooses from.

    Attributes
    ----------
    prefix : tuple of int
        From the start to the decision cell.
    first, second : int
        The components met: ``first`` (its cells crossed first), ``second``.
    first_leg : int
        The longest first leg (moves from the decision cell to e).
    deadline : int
        B: from e the second leg reaches the goal within B moves.
    bound : int
        Moves from the start to the goal at most, waits for a period's start included.
    """

    prefix: tuple
    first: int
    second: int
    first_leg: int
    deadline: int
    bound: int
    tables: "_Tables"

    def first_leg_route(self, v0: int, v1: int) -> tuple:
        """Cells from the decision cell to a cell e for the movers' values (v0, v1) seen there.

        The shortest first leg of the module docstring for these values
        (the solver proved that one exists for every pair).

        Parameters
        ----------
        v0, v1 : int
            The values of components ``first`` and ``second`` on the face.

        Returns
        -------
        tuple of int
            From the decision cell to e, one legal move apart, no waits.

        Raises
        ------
        AssertionError
            If no first leg exists (the solver's cover would be wrong).
        """
        t = self.tables
        m0, m1 = t.movers
        v0s, v1s = np.array([v0]), np.array([v1])
        first = t.first0[v0]
        j = first[t.tail_start].astype(np.int64)
        ok = j <= np.minimum(m0.slack(t.tail_cells, t.tail_when, v0s)[:, 0],
                             m1.slack(t.tail_cells, t.tail_when, v1s)[:, 0])
        ok &= j <= _latest_start(t.near_bad[t.tail_end, v1][:, None], t.tail_length, m1.period)[:, 0]
        if not ok.any():
            raise AssertionError(f"no first leg for values {(v0, v1)}: the solver's cover is wrong")
        pick = int(np.flatnonzero(ok)[np.argmin((j + t.tail_length)[ok])])
        rows = _route_back(t.zone_a, m0.safe_rows(_FIRST_LEG_MOVES, v0s), first, int(t.tail_start[pick]))
        head = [int(c) for c in t.zone_a.cells[rows]]
        return tuple(head + [int(c) for c in t.tails[pick, 1:t.tail_length[pick] + 1]])

    def second_leg_route(self, e: int, v1: int) -> tuple:
        """Cells from e to the goal for the second mover's value v1 seen at e.

        Parameters
        ----------
        e : int
            The cell the first leg ended at (the robot stands there).
        v1 : int
            The value of component ``second`` now.

        Returns
        -------
        tuple of int
            The earliest safe route to a cell no mover covers, then the
            shortest path off the movers' cells to the goal: at most
            ``deadline`` moves.

        Raises
        ------
        AssertionError
            If no second leg exists (the solver's sets would be wrong).
        """
        t = self.tables
        zb = t.zone_b
        safe1 = t.movers[1].safe_rows(self.deadline, np.array([v1]))
        start = int(zb.row(t.to_goal.shape[0])[e])
        first = _first_arrivals(zb, safe1, start, 1)[0].astype(np.int64)
        finish = np.where((first < _FAR) & (first <= t.done_by), first + t.to_goal[zb.cells], _FAR)
        end = int(np.argmin(finish))
        if finish[end] > self.deadline:
            raise AssertionError(f"no second leg from {e} for value {v1}: the solver's sets are wrong")
        rows = _route_back(zb, safe1, first, end)
        route = [int(c) for c in zb.cells[rows]]
        return tuple(route[:-1] + descend_first(t.home_legal, t.offsets, t.to_goal, route[-1]))


@dataclass(frozen=True, eq=False)
class _Tables:
    """The zones, tails and sets behind :class:`JointRoutes`' choices."""

    movers: tuple               # (_Mover of first, _Mover of second)
    zone_a: _ZoneMoves          # the first leg's route: cells the second mover never covers
    first0: np.ndarray          # int16[n_values of first, zone-a rows]: first arrivals from the decision cell
    zone_b: _ZoneMoves          # the second leg: cells the first mover never covers
    tails: np.ndarray           # int64[n_tails, MAX_TAIL + 1], padded with -1
    tail_length: np.ndarray     # int64[n_tails]
    tail_start: np.ndarray      # zone-a row of each tail's first cell
    tail_end: np.ndarray        # index of each tail's last cell in ``ends``
    tail_cells: np.ndarray      # int64[n_tails, slots]: cells each tail enters or sweeps, -1 padded
    tail_when: np.ndarray       # int64[n_tails, slots]: at which of its moves
    near_bad: np.ndarray        # int16[n_ends, n_values]: changes from a value to one without a second leg
    done_by: np.ndarray         # int64[zone-b rows]: the latest move standing there finishes (-1 never)
    to_goal: np.ndarray         # int[n_cells]: moves to the goal off every mover's cells
    home_legal: np.ndarray
    offsets: np.ndarray


def joint_routes_bytes(env: EnvModel, n_tails: int = 0, deadline: int = 0) -> int:
    """An upper bound on the peak memory of :func:`joint_routes`, checked before each stage allocates.

    Parameters
    ----------
    env : EnvModel
        The environment's game face (its states and moves).
    n_tails : int
        The tails, once enumerated (0 before).
    deadline : int
        The second leg's deadline B, once known (0 before).

    Returns
    -------
    int
        Per mover: its arrival times and their search (7 bytes per value
        and cell), its per-move bit rows, a zone's bit rows and first
        arrivals over the whole grid, and per tail the int16 work arrays
        over its values (slack, a slot, the latest starts, the cover's
        bools) with the cover's bit rows; raised by a quarter, plus the
        grid-sized arrays.  Measured on paper-3d-b: 217 MiB of this bound's
        672 MiB.
    """
    n = env.n_cells
    total = 0
    for comp in env.components:
        cells = int(comp.occupancy.any(axis=0).sum())
        nv, words = comp.n_values, _words(comp.n_values)
        total += 7 * nv * cells
        total += (max(_FIRST_LEG_MOVES, deadline) + 1) * (cells + 1) * words * 8
        total += 2 * nv * n + 4 * n * words * 8
        total += n_tails * (8 * nv + (_FIRST_LEG_MOVES + 1) * words * 8)
    return int(1.25 * total) + 64 * n * 8


def joint_routes(grid: Grid, static_blocked: np.ndarray, start: int, goal: int, env: EnvModel, *,
                 corner_cutting: bool | None = None, max_bytes: int | None = None,
                 period: int = 1, change_at=None) -> JointRoutes | None:
    """Routes through two movers met together (the module docstring), or None.

    Parameters
    ----------
    grid : Grid
        The workspace's grid.
    static_blocked : bool[n_cells]
        Cells blocked by static obstacles.
    start, goal : int
        The robot's cell and the goal's (flat indices).
    env : EnvModel
        Exactly two components, each a mover.
    corner_cutting : bool, optional
        The new move rule (default: unchanged).
    max_bytes : int, optional
        Memory ceiling of its tables (:func:`joint_routes_bytes`), checked
        before anything large, once the tails are known and once the
        deadline is.
    period : int
        A constant period T: the movers change once every T moves, the
        first time T moves after the robot sees them (it sees them at
        period starts).  1 for a schedule whose periods vary: at most one
        change per move.
    change_at : callable, optional
        ``change_at(t)``: the first period start at or after move t (the
        robot sees the movers there); default ``T * ceil(t / T)``.

    Returns
    -------
    JointRoutes or None
        None when the movers' cells do not touch in this way, or some pair
        of values or some value at some e leaves no leg.

    Raises
    ------
    MemoryCeilingExceeded
        Before a table is allocated, when it would not fit in ``max_bytes``.

    Examples
    --------
    paper-3d-b: the window's mover and the one behind the wall, on the
    movers' step face (what the ``joint-routes`` method does, with the bound's
    waits for the period; T = 1 here):

    >>> from cases import build_case, get_world, paper_case
    >>> w = get_world("paper-3d-b")
    >>> model = build_case(w, paper_case("4", w))
    >>> from cases.kinds.case4.faces import gap_face
    >>> env = gap_face(model)
    >>> found = joint_routes(w.grid, w.static_blocked, w.start_cell, w.goal_cell, env)
    >>> len(found.prefix) - 1, found.first_leg, found.deadline, found.bound
    (10, 6, 8, 24)
    >>> joint_routes_bytes(env) < 2**30
    True
    """
    if len(env.components) != 2:
        return None

    def over(need: int) -> bool:
        if max_bytes is not None and need > max_bytes:
            raise MemoryCeilingExceeded("joint-routes", need, max_bytes)
        return False

    if over(joint_routes_bytes(env)):
        return None
    change_at = change_at or (lambda t: -(-t // period) * period)
    n = grid.n_cells
    comps = env.components
    coverable = [c.occupancy.any(axis=0) & ~static_blocked for c in comps]
    anywhere = coverable[0] | coverable[1]
    if anywhere[start] or anywhere[goal]:
        return None
    first, second = _order(grid, static_blocked, start, coverable, corner_cutting)
    cov_a, cov_b = coverable[first], coverable[second]
    if not (_touching(grid, static_blocked, cov_a, cov_b)):
        return None
    to_goal = grid_distances(grid, static_blocked | anywhere, goal, corner_cutting=corner_cutting)
    home = to_goal >= 0
    home_legal = legal_moves(grid, static_blocked | anywhere, corner_cutting=corner_cutting)
    to_d = grid_distances(grid, static_blocked | anywhere, start, corner_cutting=corner_cutting)
    movers = (_Mover.of(comps[first], static_blocked, period), _Mover.of(comps[second], static_blocked, period))
    blocked_b = static_blocked | cov_a
    zone_b_mask = _second_zone(grid, blocked_b, home, cov_b, corner_cutting)
    if zone_b_mask is None:
        return None
    legal_b = legal_moves(grid, blocked_b, corner_cutting=corner_cutting)
    zone_b = _ZoneMoves.of(grid, legal_b, zone_b_mask, movers[1].column)
    legal = legal_moves(grid, static_blocked, corner_cutting=corner_cutting)
    offsets = flat_offsets(grid)
    through_b = grid_distances(grid, blocked_b, goal, corner_cutting=corner_cutting)  # the second legs' least
    phase_two: dict[int, np.ndarray] = {}
    for d in _decision_cells(grid, static_blocked, anywhere, cov_a, to_d, corner_cutting):
        blocked_a = static_blocked | cov_b
        from_d = grid_distances(grid, blocked_a, d, corner_cutting=corner_cutting)
        zone_a_mask = (from_d >= 0) & (from_d <= _FIRST_LEG_MOVES)
        zone_a = _ZoneMoves.of(grid, legal_moves(grid, blocked_a, corner_cutting=corner_cutting), zone_a_mask,
                               movers[0].column)
        tails, length = _tails(grid, legal, offsets, zone_a_mask, zone_b_mask, cov_b, zone_a.cells)
        if not tails.shape[0]:
            continue
        if over(joint_routes_bytes(env, tails.shape[0])):
            return None
        cells, when = _touched(grid, legal, offsets, tails, length)
        row_a = zone_a.row(n)
        start_a = int(row_a[d])
        first0 = _first_arrivals(zone_a, movers[0].safe_rows(_FIRST_LEG_MOVES), start_a, movers[0].n_values)
        tail_start = row_a[tails[:, 0]]
        j0 = first0[:, tail_start]                                          # (values 0, tails)
        j0 = np.where(j0 <= movers[0].slack(cells, when).T, j0, _FAR).astype(np.int16)
        ends, tail_end = np.unique(tails[np.arange(tails.shape[0]), length], return_inverse=True)
        base = int(through_b[ends].max())
        for slack in _SLACKS:
            deadline = base + slack
            if over(joint_routes_bytes(env, tails.shape[0], deadline)):
                return None
            if deadline not in phase_two:
                phase_two[deadline] = _second_leg_sets(zone_b, movers[1], comps[second], to_goal, deadline)
            won, done_by = phase_two[deadline]
            near_bad = _near_bad(comps[second], won, zone_b.row(n)[ends], ends, _FIRST_LEG_MOVES + MAX_TAIL + 1)
            g1 = movers[1].slack(cells, when)                                   # (tails, values 1)
            # the latest starts by (end, length): few distinct pairs, gathered onto the tails
            pairs, which = np.unique(tail_end * (MAX_TAIL + 1) + length, return_inverse=True)
            latest = _latest_start(near_bad[pairs // (MAX_TAIL + 1)], pairs % (MAX_TAIL + 1), period)
            np.minimum(g1, latest[which], out=g1)
            longest = _cover(j0, g1, length)
            if longest is None:
                continue
            prefix = tuple(descend_first(home_legal, offsets, to_d, d)[::-1])
            seen = change_at(len(prefix) - 1)
            bound = change_at(seen + longest) + deadline
            tables = _Tables(movers, zone_a, first0, zone_b, tails, length, tail_start, tail_end, cells, when,
                             near_bad, done_by, to_goal, home_legal, offsets)
            return JointRoutes(prefix=prefix, first=first, second=second, first_leg=longest, deadline=deadline,
                               bound=bound, tables=tables)
    return None


def _order(grid, static_blocked, start, coverable, corner_cutting) -> tuple[int, int]:
    """The mover whose cells the robot meets first from the start (the nearest), then the other."""
    dist = grid_distances(grid, static_blocked, start, corner_cutting=corner_cutting)
    near = [int(dist[c & (dist >= 0)].min(initial=np.iinfo(np.int32).max)) for c in coverable]
    return (0, 1) if near[0] <= near[1] else (1, 0)


def _touching(grid, static_blocked, cov_a, cov_b) -> bool:
    """Whether some cell of ``cov_a`` is a move away from (or is) a cell of ``cov_b``."""
    legal = legal_moves(grid, static_blocked, corner_cutting=True)
    src, move = np.nonzero(legal[:, 1:] & cov_a[:, None])
    return bool((cov_a & cov_b).any() or cov_b[src + flat_offsets(grid)[1:][move]].any())


def _second_zone(grid, blocked_b, home, cov_b, corner_cutting) -> np.ndarray | None:
    """The cells of the second leg: off the first mover's cells, joined to the second's, with the home cells
    (no mover covers them, the goal is reached from them off the movers' cells) next to them."""
    legal = legal_moves(grid, blocked_b, corner_cutting=corner_cutting)[:, 1:]
    inner = ~blocked_b & ~home
    src, move = np.nonzero(legal & inner[:, None])
    dst = src + flat_offsets(grid)[1:][move]
    keep = inner[dst]
    graph = sp.csr_matrix((np.ones(int(keep.sum()), dtype=np.int8), (src[keep], dst[keep])), shape=(grid.n_cells,) * 2)
    label = connected_components(graph, directed=False)[1]
    mine = np.unique(label[inner & cov_b])
    zone = inner & np.isin(label, mine)
    if not zone.any():
        return None
    near = np.zeros(grid.n_cells, dtype=bool)
    out = zone[src]
    near[dst[out]] = True
    zone |= near & home
    return zone


def _decision_cells(grid, static_blocked, anywhere, cov_a, to_d, corner_cutting) -> list[int]:
    """Cells no mover covers, reachable from the start off the movers' cells, one to three moves from
    ``cov_a``, nearest to its centre first (a few of each distance)."""
    free = ~static_blocked & ~anywhere & (to_d >= 0)
    sources = np.flatnonzero(cov_a)
    dist = _distance_to_set(grid, static_blocked, cov_a, corner_cutting)
    centre = grid.unravel(sources).mean(axis=0)
    out = []
    for k in (1, 2, 3):
        cand = np.flatnonzero(free & (dist == k))
        d2 = ((grid.unravel(cand) - centre) ** 2).sum(axis=1)
        out += cand[np.argsort(d2, kind="stable")][:2 if k < 3 else 1].tolist()
    return out[:_CANDIDATES]


def _distance_to_set(grid, static_blocked, mask, corner_cutting) -> np.ndarray:
    """Moves from every cell to the nearest cell of ``mask`` (-1: none)."""
    legal = legal_moves(grid, static_blocked, corner_cutting=corner_cutting)
    return bfs_distances(legal, flat_offsets(grid), np.flatnonzero(mask))


def _tails(grid, legal, offsets, zone_a_mask, zone_b_mask, cov_b, zone_a_cells) -> tuple[np.ndarray, np.ndarray]:
    """Every tail: from a zone-a cell, a first move touching the second mover's cells, on through cells of
    neither zone, to the first cell of zone b; at most MAX_TAIL moves, no cell twice.  And the empty tails:
    the zone-a cells of zone b (the route reaches e without meeting the second mover)."""
    sweeps = move_set(grid.ndim).sweeps
    # first moves from zone-a cells that enter or sweep a cell of the second mover
    src, move = np.nonzero(legal[zone_a_cells, 1:])
    src, move = zone_a_cells[src], move + 1
    dst = src + offsets[move]
    touch = cov_b[dst].copy()
    for m in np.unique(move):
        sel = move == m
        for s in sweeps[m]:
            touch[sel] |= cov_b[src[sel] + offsets[s]]
    paths = np.stack([src[touch], dst[touch]], axis=1)
    # and the empty tail: the route itself reaches a cell of zone b without meeting the second mover
    direct = zone_a_cells[zone_b_mask[zone_a_cells]]
    done = [np.pad(direct[:, None], ((0, 0), (0, MAX_TAIL)), constant_values=-1)]
    out_len = [np.zeros(direct.shape[0], dtype=np.int64)]
    for k in range(1, MAX_TAIL + 1):
        last = paths[:, -1]
        ended = zone_b_mask[last]
        if ended.any():
            done.append(np.pad(paths[ended], ((0, 0), (0, MAX_TAIL + 1 - paths.shape[1])), constant_values=-1))
            out_len.append(np.full(int(ended.sum()), k))
        paths = paths[~ended & ~zone_a_mask[last]]      # a cell of zone a would make it the route's, not the tail's
        if k == MAX_TAIL or not paths.shape[0]:
            break
        p, m = np.nonzero(legal[paths[:, -1], 1:])
        nxt = paths[p, -1] + offsets[1:][m]
        grown = np.concatenate([paths[p], nxt[:, None]], axis=1)
        paths = grown[~(grown[:, :-1] == nxt[:, None]).any(axis=1)]
    return np.concatenate(done).astype(np.int64), np.concatenate(out_len).astype(np.int64)


def _touched(grid, legal, offsets, tails, length) -> tuple[np.ndarray, np.ndarray]:
    """Cells each tail's moves enter or sweep (-1 padded), with the move (1-based) of each."""
    sweeps = move_set(grid.ndim).sweeps
    width = 1 + max(len(s) for s in sweeps)
    cells = np.full((tails.shape[0], MAX_TAIL * width), -1, dtype=np.int64)
    when = np.zeros_like(cells)
    for i in range(MAX_TAIL):
        here = length > i
        src, dst = tails[here, i], tails[here, i + 1]
        move = np.argmax((offsets[None, :] == (dst - src)[:, None]) & legal[src], axis=1)
        rows = np.flatnonzero(here)
        cells[rows, i * width] = dst
        when[rows, i * width:(i + 1) * width] = i + 1
        for m in np.unique(move):
            sel = move == m
            for k, s in enumerate(sweeps[m]):
                cells[rows[sel], i * width + 1 + k] = src[sel] + offsets[s]
    return cells, when


def _second_leg_sets(zone_b: _ZoneMoves, mover: _Mover, comp, to_goal, deadline) -> tuple[np.ndarray, np.ndarray]:
    """The values with a second leg from every zone-b cell (bit rows), and the rows' finishing moves."""
    done_by = np.where(to_goal[zone_b.cells] >= 0, deadline - to_goal[zone_b.cells], -1).astype(np.int64)
    won = _deadline_sets(zone_b, mover.safe_rows(deadline), done_by)
    return won, done_by


def _latest_start(near_bad: np.ndarray, length: np.ndarray, period: int) -> np.ndarray:
    """int16[len(length), values]: the latest move a tail of ``length`` moves, ending where ``near_bad``'s
    rows say, may start at so that, seen again at its end (the next period start), the second mover is still
    fewer changes from v1 than a value without a second leg.

    Seen at e after L moves, the mover has changed at most ceil(L / T) times; it must stay below
    ``near_bad``: L <= (near_bad - 1) * T.
    """
    latest = (near_bad.astype(np.int32) - 1) * period - length.astype(np.int32)[:, None]
    return np.clip(latest, -1, _FAR).astype(np.int16)


def _near_bad(comp, won: np.ndarray, end_rows: np.ndarray, ends: np.ndarray, cap: int) -> np.ndarray:
    """int16[n_ends, n_values]: changes from each value to the nearest value without a second leg from e
    (values covering e excepted: the robot stands there), ``cap`` when none is that near."""
    n = comp.n_values
    bad = ~_unpack(won[end_rows], n) & ~comp.occupancy[:, ends].T          # (ends, values)
    succ = sp.csr_matrix((np.ones(comp.succ_indices.shape[0], dtype=np.float32), comp.succ_indices,
                          comp.succ_indptr), shape=(n, n))
    dist = np.where(bad, 0, cap).astype(np.int16)
    reached = bad.T.astype(np.float32)                                       # (values, ends)
    for k in range(1, cap):
        grown = (succ @ reached > 0) | (reached > 0)
        new = grown & ~(reached > 0)
        if not new.any():
            break
        dist[new.T] = k
        reached = grown.astype(np.float32)
    return dist


def _cover(j0: np.ndarray, g1: np.ndarray, length: np.ndarray) -> int | None:
    """The longest first leg needed: for every first value, the fewest moves by which its tails cover every
    second value; None when some first value's tails leave some second value uncovered.

    ``j0[v0, t]``: the move tail t can start at against v0 (_FAR: never);
    ``g1[t, v1]``: the latest start tail t allows against v1.
    """
    n1 = g1.shape[1]
    words = _words(n1)
    top = int(min(_FIRST_LEG_MOVES, j0[j0 < _FAR].max(initial=0)))
    rows = np.stack([_pack(g1 >= j, words) for j in range(top + 1)])   # (starts, tails, words)
    full = _pack(np.ones((1, n1), dtype=bool), words)[0]
    patterns, inverse = np.unique(j0, axis=0, return_inverse=True)
    longest = 0
    for pattern in patterns:
        ok = np.flatnonzero(pattern <= top)
        total = pattern[ok] + length[ok]
        acc = np.zeros(words, dtype=np.uint64)
        reach = None
        for level in np.unique(total):
            sel = ok[total == level]
            acc |= np.bitwise_or.reduce(rows[pattern[sel], sel], axis=0)
            if np.array_equal(acc, full):
                reach = int(level)
                break
        if reach is None:
            return None
        longest = max(longest, reach)
    return longest


@dataclass(frozen=True, eq=False)
class JointObservedRoutes(LegFollower):
    """Play :class:`JointRoutes`: the prefix, the first leg chosen at the decision cell, the second at e.

    A structural strategy that sees the movers (:class:`abstraction.grid_games.gap_routes.LegFollower`).
    The game planner plays it (the ``joint-routes`` method builds it; the
    example of :func:`joint_routes`).

    Attributes
    ----------
    routes : JointRoutes
    env : EnvModel
        The face whose values the choices are for.
    """

    routes: JointRoutes
    env: EnvModel

    def next_leg(self, leg: int, cell: int, values: np.ndarray) -> tuple | None:
        """Leg 0: the first leg for both movers' values; leg 1: the second leg for the second mover's.

        Parameters
        ----------
        leg : int
            Which leg of the route.
        cell : int
            A flat cell index.
        values : int64[n_components]
            One value per component.

        Returns
        -------
        tuple of int or None
        """
        found = self.routes
        v0, v1 = int(values[found.first]), int(values[found.second])
        if leg == 0:
            return found.first_leg_route(v0, v1) if cell == found.prefix[-1] else None
        return found.second_leg_route(cell, v1) if leg == 1 else ()

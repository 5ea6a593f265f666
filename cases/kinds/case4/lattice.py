"""Case 4's real rule, exactly, on a lattice of mover positions: the explicit game's environment.

A mover's box moves by any displacement within ``step`` per axis (the
closed box [-step, step], the paper's x += 2 U[-h, h], y += U[-h, h]),
staying inside its region, off the static obstacles, the goal and the
path the robot has covered (its current cell included); a draw that breaks
a rule is redrawn, and after :data:`cases.MOVER_RETRIES` the mover stays.
So its next position is any legal one within the step, or where it is.

**Exact positions as a finite set.**  On each axis let ``g`` be the
largest length that divides the cell width, the box's size, the region's
bounds, the step and the box's initial corner (all measured from the
grid's lower corner).  Which cells a box blocks depends only on where its
lower corner lies relative to the multiples of ``g``: on one of them, or
strictly between two.  Those are the mover's *positions*: ``q = 0, 1, 2,
...`` with the corner at ``lo_min + q g / 2`` (odd ``q``: the open interval
between two multiples, realised by its midpoint).  A step of ``m g`` moves
a position by at most ``2m``, and every such move is realisable by a
concrete displacement strictly inside the step (intervals keep their
offset), so the relation on positions is exactly the simulator's: nothing
over-approximated, and the cells a position blocks are the cells its
realised box blocks on the grid (the same rounding in the game and in the
replay).  Axes are independent, a position of the box is one per axis.

A mover's legality never depends on the other movers (they may overlap),
so a change is one choice per mover (stages).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from abstraction import InputError
from abstraction.exploration import pack_bits
from cases.env_state import EnvState
from cases.kinds.real_rule import RealRule
from solvers._kernels import expand_ranges

__all__ = ["MoverLattice", "MoverRule", "mover_lattice", "lattice_step", "MAX_POSITIONS", "box_is_legal"]

#: Refuse a mover with more exact positions than this.
MAX_POSITIONS = 200_000
_TOL = 1e-9


def box_is_legal(grid, box: np.ndarray, region: np.ndarray, banned: np.ndarray) -> bool:
    """The simulator's rule for one mover's box: inside its region and blocking no banned cell.

    The one legality test of case 4: the simulator's step, the replay of a
    game play and the game's positions all use it.

    Parameters
    ----------
    grid : Grid
        The grid.
    box : float[n, 2]
        The box.
    region : float[n, 2]
        Where it may roam.
    banned : bool[n_cells]
        Static obstacles, the goal and the covered path (the agent's cell included).

    Returns
    -------
    bool
    """
    if np.any(box[:, 0] < region[:, 0] - _TOL) or np.any(box[:, 1] > region[:, 1] + _TOL):
        return False
    return not banned[grid.blocked_by_boxes([box])].any()


def lattice_step(values: list[float], unit: float, *, max_denominator: int = 1000) -> float | None:
    """The largest length dividing every value (in ``unit`` multiples, rational with small denominators).

    Parameters
    ----------
    values : list of float
        Lengths (zeros are ignored).
    unit : float
        The cell width; values are read as fractions of it.
    max_denominator : int
        The finest fraction of a cell looked for.

    Returns
    -------
    float or None
        None when some value is no fraction of the cell with a small denominator.

    Examples
    --------
    >>> lattice_step([0.4, 0.2, 1.2], 0.4)
    0.2
    """
    fracs = []
    for v in values:
        r = abs(v) / unit
        if r < _TOL:
            continue
        f = Fraction(r).limit_denominator(max_denominator)
        if abs(float(f) - r) > 1e-7:
            return None
        fracs.append(f)
    if not fracs:
        return unit
    num = 0
    den = 1
    for f in fracs:
        den = den * f.denominator // math.gcd(den, f.denominator)
    for f in fracs:
        num = math.gcd(num, f.numerator * (den // f.denominator))
    return unit * num / den


@dataclass(frozen=True, eq=False)
class MoverLattice:
    """One mover's exact positions (module docstring).

    Attributes
    ----------
    lo_min : float[n]
        The lowest corner of the box in its region.
    half : float[n]
        Half the lattice step per axis: position q puts the corner at ``lo_min + q half``.
    shape : tuple of int
        Positions per axis.
    reach : int64[n]
        The largest change of q per axis in one step.
    size : float[n]
        The box's size.
    cells : int64[n_positions, k]
        The cells each position's box blocks (-1 padded).
    allowed : bool[n_positions]
        The position keeps off static obstacles and the goal.
    succ_indptr, succ_indices : int64 arrays
        The positions within one step of each (allowed ones, and itself).
    initial : int
        The position of the initial box.
    """

    lo_min: np.ndarray
    half: np.ndarray
    shape: tuple[int, ...]
    reach: np.ndarray
    size: np.ndarray
    cells: np.ndarray
    allowed: np.ndarray
    succ_indptr: np.ndarray
    succ_indices: np.ndarray
    initial: int

    @property
    def n_positions(self) -> int:
        """Positions of the mover."""
        return int(np.prod(self.shape))

    def boxes(self, positions: np.ndarray) -> np.ndarray:
        """float[k, n, 2]: the realised boxes of positions.

        Parameters
        ----------
        positions : int array
            Position ids.

        Returns
        -------
        float[k, n, 2]
        """
        q = np.stack(np.unravel_index(np.asarray(positions, dtype=np.int64), self.shape), axis=-1)
        lo = self.lo_min + q * self.half
        return np.stack([lo, lo + self.size], axis=-1)

    def position_of(self, box: np.ndarray) -> int:
        """The position of a concrete box (its corner on or between multiples of the lattice step).

        Parameters
        ----------
        box : float[n, 2]
            A box of this mover.

        Returns
        -------
        int

        Raises
        ------
        InputError
            When the box lies outside the mover's positions.
        """
        t = (np.asarray(box)[:, 0] - self.lo_min) / (2 * self.half)
        near = np.round(t)
        on = np.abs(t - near) < _TOL
        q = np.where(on, 2 * near, 2 * np.floor(t) + 1).astype(np.int64)
        if np.any(q < 0) or np.any(q >= np.asarray(self.shape)):
            raise InputError(f"box {np.asarray(box).tolist()} lies outside its mover's positions")
        return int(np.ravel_multi_index(tuple(q), self.shape))


def mover_lattice(grid, box: np.ndarray, region: np.ndarray, step: np.ndarray, static_blocked: np.ndarray,
                  goal: int, *, max_positions: int = MAX_POSITIONS) -> MoverLattice:
    """The exact positions of one mover (module docstring).

    Parameters
    ----------
    grid : Grid
        The grid.
    box, region : float[n, 2]
        The initial box and where it may roam.
    step : float[n]
        Its largest displacement per axis.
    static_blocked : bool[n_cells]
        Static obstacles.
    goal : int
        The goal cell (movers keep off it).
    max_positions : int
        Refuse more positions than this.

    Returns
    -------
    MoverLattice

    Raises
    ------
    InputError
        When no lattice step divides the geometry, or there are too many positions.
    """
    box = np.asarray(box, dtype=float)
    region = np.asarray(region, dtype=float)
    step = np.asarray(step, dtype=float)
    size = box[:, 1] - box[:, 0]
    lo_min = region[:, 0]
    lo_max = region[:, 1] - size
    g = []
    for d in range(grid.ndim):
        base = grid.lo[d]
        gd = lattice_step([grid.cell_width, size[d], lo_min[d] - base, lo_max[d] - base, step[d],
                           box[d, 0] - base], grid.cell_width)
        if gd is None:
            raise InputError(f"axis {d}: the mover's size, region, step and corner are not fractions of the cell "
                             "width with small denominators, so its positions cannot be made finite exactly")
        g.append(gd)
    g = np.asarray(g)
    half = g / 2
    counts = np.round((lo_max - lo_min) / half).astype(np.int64) + 1
    counts = np.maximum(counts, 1)
    total = int(np.prod(counts.astype(object)))
    if total > max_positions:
        raise InputError(f"the mover has {total:,} exact positions (limit {max_positions:,}); use a smaller region "
                         "or a step that is a whole number of cells")
    shape = tuple(int(c) for c in counts)
    # a step past the region's extent reaches all of it (and never overflows an integer)
    reach = np.minimum(np.floor(np.minimum(step / half, counts) + 1e-7), counts - 1).astype(np.int64)
    q = np.stack(np.unravel_index(np.arange(total), shape), axis=-1)
    lo = lo_min + q * half
    cells = grid.box_cell_lists(lo, lo + size)  # the cells each position's box blocks, -1 padded
    banned = np.append(np.asarray(static_blocked, dtype=bool), False)  # the padding column never banned
    banned[goal] = True
    allowed = ~banned[cells].any(axis=1)
    # successors: every position within reach on every axis that is allowed, and the position itself
    offs = np.stack(np.meshgrid(*[np.arange(-r, r + 1) for r in reach], indexing="ij"), axis=-1).reshape(-1, grid.ndim)
    dest = q[:, None, :] + offs[None, :, :]
    inside = np.all((dest >= 0) & (dest < counts), axis=2)
    flat = np.where(inside, np.ravel_multi_index(tuple(np.clip(dest, 0, counts - 1).transpose(2, 0, 1)), shape), 0)
    ok = inside & (allowed[flat] | (flat == np.arange(total)[:, None]))
    succ_indptr = np.concatenate([[0], np.cumsum(ok.sum(axis=1))]).astype(np.int64)
    succ_indices = flat[ok].astype(np.int64)
    t0 = (box[:, 0] - lo_min) / g
    near = np.round(t0)
    q0 = np.where(np.abs(t0 - near) < _TOL, 2 * near, 2 * np.floor(t0) + 1).astype(np.int64)
    initial = int(np.ravel_multi_index(tuple(np.clip(q0, 0, counts - 1)), shape))
    return MoverLattice(lo_min=lo_min, half=half, shape=shape, reach=reach, size=size, cells=cells, allowed=allowed,
                        succ_indptr=succ_indptr, succ_indices=succ_indices, initial=initial)


class MoverRule(RealRule):
    """Case 4's real rule for :func:`abstraction.explore_game` (module docstring).

    Parameters
    ----------
    n_cells : int
        Cells of the grid.
    lattices : sequence of MoverLattice
        One per mover.
    """

    memoryless = False
    #: env_moves reads the covered path over :attr:`covered_cells` only, as the explorer stores it.
    covered_layout = "kept"

    def __init__(self, n_cells: int, lattices) -> None:
        self.n_cells = int(n_cells)
        self.lattices = tuple(lattices)
        self.n_stages = len(self.lattices)
        self.n_words = max(1, -(-self.n_stages // 2))
        reach = np.zeros(self.n_cells, dtype=bool)
        for lat in self.lattices:
            c = lat.cells[lat.allowed]
            reach[c[c >= 0]] = True
        self.covered_cells = reach
        self._still = all(int(lat.reach.sum()) == 0 for lat in self.lattices)
        self.max_branching = max(int(np.diff(lat.succ_indptr).max(initial=1)) for lat in self.lattices)
        self._tables: dict[int, tuple[np.ndarray, np.ndarray]] = {}

    def _position_tables(self, i: int) -> tuple[np.ndarray, np.ndarray]:
        """Mover i's position rows as bits over the kept cells, and the words of those bits they touch.

        The bits are in the explorer's layout of the covered path (bit j is
        the j-th cell of :attr:`covered_cells`, ``covered_layout = "kept"``),
        and only the words some position of the mover takes are kept: a
        mover's reach is a small part of a 3D grid, and a move's test
        against the covered path reads only those words.  Built on first
        use, by scattering bits (no table over every cell).
        """
        if i not in self._tables:
            lat = self.lattices[i]
            kept_index = np.cumsum(self.covered_cells) - 1
            rows = np.repeat(np.arange(lat.n_positions), lat.cells.shape[1])
            cells = lat.cells.reshape(-1)
            valid = cells >= 0
            valid[valid] = self.covered_cells[cells[valid]]
            bit = kept_index[cells[valid]]
            span, local = np.unique(bit // 64, return_inverse=True)
            masks = np.zeros(lat.n_positions * max(1, span.shape[0]), dtype=np.uint64)
            np.bitwise_or.at(masks, rows[valid] * span.shape[0] + local.reshape(-1),
                             np.left_shift(np.uint64(1), (bit % 64).astype(np.uint64)))
            self._tables[i] = (masks.reshape(lat.n_positions, -1)[:, : span.shape[0]], span)
        return self._tables[i]

    def vertex_lower_bound(self, world, phases) -> int:
        """A lower bound of the explicit game's vertices: every joint position with the robot out of every reach.

        While the robot walks only cells no mover can ever block (the start's
        component of them), no mover is constrained by it, so every joint
        position reachable in the movers' relation occurs with the robot on
        every such cell, at every phase of the period that repeats (the
        constant one, or the paper schedule's tail), and at every stage of
        a change.

        Parameters
        ----------
        world : World
            The world (grid, static obstacles, start).
        phases : PhaseTable
            The schedule.

        Returns
        -------
        int
        """
        from scipy.sparse import csr_matrix
        from scipy.sparse.csgraph import breadth_first_order

        from abstraction.search import grid_distances

        grid, static_blocked, start = world.grid, world.static_blocked, world.start_cell
        free_of_movers = static_blocked | self.covered_cells
        if free_of_movers[start]:
            safe = 1
        else:
            safe = int((grid_distances(grid, free_of_movers, start) >= 0).sum())
        joint = 1
        for lat in self.lattices:
            n = lat.n_positions
            rel = csr_matrix((np.ones(lat.succ_indices.shape[0], dtype=np.int8), lat.succ_indices, lat.succ_indptr),
                             shape=(n, n))
            joint *= int(breadth_first_order(rel, lat.initial, directed=True, return_predecessors=False).shape[0])
        if self._still:
            return safe
        return safe * joint * (phases.kept[-1] + self.n_stages)

    def _field(self, words: np.ndarray, i: int) -> np.ndarray:
        w = np.asarray(words, dtype=np.uint64).reshape(-1, self.n_words)[:, i // 2]
        return ((w >> np.uint64(32 * (i % 2))) & np.uint64(0xFFFFFFFF)).astype(np.int64)

    def _set(self, words: np.ndarray, i: int, values: np.ndarray) -> np.ndarray:
        out = np.asarray(words, dtype=np.uint64).reshape(-1, self.n_words).copy()
        shift = np.uint64(32 * (i % 2))
        out[:, i // 2] &= ~(np.uint64(0xFFFFFFFF) << shift)
        out[:, i // 2] |= np.asarray(values, dtype=np.uint64) << shift
        return out

    def positions(self, words: np.ndarray) -> np.ndarray:
        """int64[m, k]: every mover's position in each state.

        Parameters
        ----------
        words : uint64[m, n_words]
            States.

        Returns
        -------
        int64[m, k]
        """
        return np.stack([self._field(words, i) for i in range(self.n_stages)], axis=1)

    def words_of(self, positions: np.ndarray) -> np.ndarray:
        """uint64[m, n_words]: the words of every mover's position (the inverse of :meth:`positions`).

        Parameters
        ----------
        positions : int64[m, k]
            Positions.

        Returns
        -------
        uint64[m, n_words]
        """
        positions = np.asarray(positions, dtype=np.int64).reshape(-1, self.n_stages)
        out = np.zeros((positions.shape[0], self.n_words), dtype=np.uint64)
        for i in range(self.n_stages):
            out = self._set(out, i, positions[:, i])
        return out

    def initial_words(self) -> np.ndarray:
        """uint64[n_words]: every mover at its initial box.

        Returns
        -------
        uint64[n_words]
        """
        return self.words_of(np.array([[lat.initial for lat in self.lattices]]))[0]

    def encode(self, state: EnvState) -> np.ndarray:
        """The words of a simulator state (each box's exact position).

        Parameters
        ----------
        state : EnvState
            The simulator's state.

        Returns
        -------
        uint64[n_words]
        """
        return self.words_of(np.array([[lat.position_of(state.movers[i]) for i, lat in enumerate(self.lattices)]]))[0]

    def boxes(self, words: np.ndarray) -> np.ndarray:
        """float[k, n, 2]: the realised boxes of one state's movers.

        Parameters
        ----------
        words : uint64[n_words]
            One state.

        Returns
        -------
        float[k, n, 2]
        """
        pos = self.positions(words)[0]
        return np.concatenate([lat.boxes([p]) for lat, p in zip(self.lattices, pos.tolist())])

    def state_of(self, words: np.ndarray, previous: EnvState, n_change: int) -> EnvState:
        """The simulator state of one state's words: every mover's realised box.

        Parameters
        ----------
        words : uint64[n_words]
            One state.
        previous : EnvState
            The state before.
        n_change : int
            Changes so far.

        Returns
        -------
        EnvState

        Notes
        -----
        A mover whose position is unchanged keeps its previous box exactly:
        a stay is a stay, even where the lattice's realisation of that
        position differs from the box in the last bit (a box drawn at
        0.2 * 6 = 1.2000000000000002 realised as 1.2 would read as a move,
        and a move onto a static obstacle the initial box overlaps is
        illegal).
        """
        boxes = self.boxes(words)
        positions = self.positions(np.asarray(words, dtype=np.uint64).reshape(1, -1))[0]
        for i, lat in enumerate(self.lattices):
            if i < len(previous.movers) and lat.position_of(np.asarray(previous.movers[i])) == int(positions[i]):
                boxes[i] = previous.movers[i]
        return EnvState(previous.cells, boxes, int(n_change))

    def occupancy(self, words: np.ndarray) -> np.ndarray:
        """bool[m, n_cells]: the cells the movers' boxes block in each state.

        Parameters
        ----------
        words : uint64[m, n_words]
            States.

        Returns
        -------
        bool[m, n_cells]
        """
        words = np.asarray(words, dtype=np.uint64).reshape(-1, self.n_words)
        m = words.shape[0]
        occ = np.zeros((m, self.n_cells + 1), dtype=bool)  # the last column takes the padding (-1)
        for i, lat in enumerate(self.lattices):
            cells = lat.cells[self._field(words, i)]
            occ[np.repeat(np.arange(m), cells.shape[1]), cells.reshape(-1)] = True
        return occ[:, : self.n_cells]

    #: Every mover may always stay: "no change" is one of the rule's moves at every change.
    can_stand_still = True

    def changes_until_settled(self) -> int | None:
        """0 when no mover can ever move, else None (movers never settle).

        Returns
        -------
        int or None
        """
        return 0 if self._still else None

    def mover_occupancy(self, words: np.ndarray, i: int) -> np.ndarray:
        """bool[m, n_cells]: the cells mover ``i``'s box blocks in each state (a mission's mover events).

        Parameters
        ----------
        words : uint64[m, n_words]
            States.
        i : int
            The mover (0-based).

        Returns
        -------
        bool[m, n_cells]
        """
        words = np.asarray(words, dtype=np.uint64).reshape(-1, self.n_words)
        cells = self.lattices[i].cells[self._field(words, i)]
        occ = np.zeros((cells.shape[0], self.n_cells + 1), dtype=bool)  # the last column takes the padding (-1)
        occ[np.repeat(np.arange(cells.shape[0]), cells.shape[1]), cells.reshape(-1)] = True
        return occ[:, : self.n_cells]

    def settled(self, words: np.ndarray) -> np.ndarray:
        """bool[m]: True only when no mover can move at all.

        Parameters
        ----------
        words : uint64[m, n_words]
            States.

        Returns
        -------
        bool[m]
        """
        return np.full(np.asarray(words).reshape(-1, self.n_words).shape[0], self._still, dtype=bool)

    def env_moves(self, stage: int, cells: np.ndarray, words: np.ndarray,
                  covered: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        """Mover ``stage``'s legal next positions (it may always stay).

        Parameters
        ----------
        stage : int
            Which mover chooses.
        cells : int64[m]
            The agent's cells.
        words : uint64[m, n_words]
            The states.
        covered : uint64[m, w] or None
            The covered path packed over :attr:`covered_cells` (the explorer's layout), the agent's cell
            included (None: the agent's cell only).

        Returns
        -------
        parent : int64[e]
        words : uint64[e, n_words]
        """
        words = np.asarray(words, dtype=np.uint64).reshape(-1, self.n_words)
        parent, nxt, _ = self.legal_positions(stage, cells, words, covered)
        return parent, self._set(words[parent], stage, nxt)

    def legal_positions(self, stage: int, cells: np.ndarray, words: np.ndarray,
                        covered: np.ndarray | None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Mover ``stage``'s legal next positions as ids, before any words are built.

        Parameters
        ----------
        stage, cells, words, covered
            As :meth:`env_moves` (``words`` uint64[m, n_words]).

        Returns
        -------
        parent : int64[e]
            The state each move belongs to (ascending).
        nxt : int64[e]
            The mover's next position.
        now : int64[m]
            Its position in each state.
        """
        lat = self.lattices[stage]
        m = words.shape[0]
        now = self._field(words, stage)
        positions, lengths = expand_ranges(lat.succ_indptr, now)
        parent = np.repeat(np.arange(m), lengths)
        nxt = lat.succ_indices[positions]
        if covered is None:
            hits = (lat.cells[nxt] == np.asarray(cells, dtype=np.int64)[parent][:, None]).any(axis=1)
        else:
            masks, span = self._position_tables(stage)
            hits = (masks[nxt] & covered[:, span][parent]).any(axis=1)
        ok = ~hits | (nxt == now[parent])
        return parent[ok], nxt[ok], now

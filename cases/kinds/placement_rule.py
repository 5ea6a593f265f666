"""The real rule of the appearing cases (1, 2a, 2b, 3) and the static world, for the explicit game.

An environment state is the set of obstacle cells, one bit per *placement
cell* (a cell where an obstacle may ever appear: R less the protected cells
for 1, 2a and 2b, every unprotected cell of X for 3), and for case 1 one
more bit: the change has happened.  At a change the rule is the
simulator's own (:meth:`cases.AppearingKind.appearing`), exactly:

* the candidates are the placement cells less the agent's cell, less the
  cells already there (2b, 3), less the covered path (3);
* exactly ``size = min(count, candidates)`` of them appear (2b and 3 also
  at most ``max_total`` in all): every such set is one move;
* old cells stay (1 after its change, 2b, 3) or vanish (2a).

Case 3 reads the covered path, so its explicit game keeps one covered bit
per placement cell until the environment settles (:class:`abstraction.ExplicitRule`).
"""

from __future__ import annotations

import itertools
import math
from functools import lru_cache

import numpy as np

from abstraction import InputError
from abstraction.exploration import pack_bits, unpack_bits
from cases.env_state import EnvState
from cases.kinds.real_rule import RealRule

__all__ = ["PlacementRule", "MAX_DRAWS"]

#: Refuse an explicit game whose change may draw more distinct sets than this from one state.
MAX_DRAWS = 200_000


@lru_cache(maxsize=64)
def _combinations(n: int, k: int) -> np.ndarray:
    """int64[C(n, k), k]: every k-subset of range(n), lexicographically."""
    if k == 0:
        return np.zeros((1, 0), dtype=np.int64)
    return np.fromiter(itertools.chain.from_iterable(itertools.combinations(range(n), k)), dtype=np.int64,
                       count=math.comb(n, k) * k).reshape(-1, k)


class PlacementRule(RealRule):
    """The appearing cases' rule on bit sets of placement cells (module docstring).

    Parameters
    ----------
    n_cells : int
        Cells of the grid.
    placement_cells : int64[p]
        Where obstacles may appear.
    count : int
        Cells drawn per change.
    accumulates : bool
        Old cells stay (2b, 3).
    max_total : int or None
        The cap on accumulated cells (2b, 3).
    once : bool
        One change only (case 1).
    off_covered : bool
        New cells keep off the covered path (case 3).
    static : bool
        Nothing ever changes.

    Raises
    ------
    InputError
        When one change could draw more than :data:`MAX_DRAWS` sets.
    """

    n_stages = 1

    def __init__(self, n_cells: int, placement_cells: np.ndarray, count: int, *, accumulates: bool = False,
                 max_total: int | None = None, once: bool = False, off_covered: bool = False,
                 static: bool = False) -> None:
        self.n_cells = int(n_cells)
        self.cells = np.asarray(placement_cells, dtype=np.int64)
        self.p = int(self.cells.shape[0])
        self.count = int(count)
        self.accumulates = accumulates
        self.max_total = None if max_total is None else int(max_total)
        self.once = once
        self.static = static or self.p == 0 or self.count == 0 or self.max_total == 0
        self.off_covered = off_covered and not self.static
        self.memoryless = not accumulates and not once and not self.static
        self.n_bits = self.p + (1 if once else 0)
        self.n_words = max(1, -(-self.n_bits // 64))
        self.index = np.full(self.n_cells, -1, dtype=np.int64)
        self.index[self.cells] = np.arange(self.p)
        self.covered_cells = None
        if self.off_covered:
            self.covered_cells = np.zeros(self.n_cells, dtype=bool)
            self.covered_cells[self.cells] = True
        draws = math.comb(self.p, min(self.count, self.p)) if not self.static else 1
        self.max_branching = int(draws)
        if draws > MAX_DRAWS:
            raise InputError(f"one change may draw any {min(self.count, self.p)} of {self.p} cells: {draws:,} sets "
                             f"(limit {MAX_DRAWS:,}); lower count or use a smaller region")

    # ------------------------------------------------------------- encoding
    def _bits(self, words: np.ndarray) -> np.ndarray:
        return unpack_bits(np.asarray(words, dtype=np.uint64).reshape(-1, self.n_words), self.n_bits)

    def _words(self, bits: np.ndarray) -> np.ndarray:
        return pack_bits(bits)

    def initial_words(self) -> np.ndarray:
        """uint64[n_words]: no obstacle yet (case 1: before its change).

        Returns
        -------
        uint64[n_words]
        """
        return np.zeros(self.n_words, dtype=np.uint64)

    def encode(self, state: EnvState) -> np.ndarray:
        """The words of a simulator state.

        Parameters
        ----------
        state : EnvState
            The simulator's state.

        Returns
        -------
        uint64[n_words]

        Raises
        ------
        InputError
            When the state holds a cell where no obstacle may appear.
        """
        bits = np.zeros((1, self.n_bits), dtype=bool)
        where = self.index[np.asarray(state.cells, dtype=np.int64)]
        if (where < 0).any():
            raise InputError("the state holds an obstacle cell outside the placement cells")
        bits[0, where] = True
        if self.once and state.changes > 0:
            bits[0, self.p] = True
        return self._words(bits)[0]

    def state_of(self, words: np.ndarray, previous: EnvState, n_change: int) -> EnvState:
        """The simulator state of one state's words: its obstacle cells.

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
        """
        return EnvState(self.cells_of(words), previous.movers, int(n_change))

    def cells_of(self, words: np.ndarray) -> np.ndarray:
        """int64[k]: the obstacle cells of one state's words, sorted.

        Parameters
        ----------
        words : uint64[n_words]
            One state.

        Returns
        -------
        int64[k]
        """
        return self.cells[np.flatnonzero(self._bits(words)[0, : self.p])]

    def vertex_lower_bound(self, world, phases) -> int:
        """A lower bound of the explicit game's vertices: the states the environment reaches while the robot stays.

        Parameters
        ----------
        world : World
            The world (its start cell).
        phases : PhaseTable
            The schedule (not read: the bound counts states only).

        Returns
        -------
        int
        """
        start = world.start_cell
        if self.static:
            return 1
        p = self.p - (1 if self.index[start] >= 0 else 0)
        k = min(self.count, p)
        if self.once or self.memoryless:
            return 1 + math.comb(p, k)
        cap = p if self.max_total is None else min(self.max_total, p)
        sizes = {min(m * self.count, cap) for m in range(0, -(-cap // max(1, self.count)) + 1)}
        return sum(math.comb(p, s) for s in sizes)

    # ------------------------------------------------------------ the rule
    def occupancy(self, words: np.ndarray) -> np.ndarray:
        """bool[m, n_cells]: the obstacle cells of each state.

        Parameters
        ----------
        words : uint64[m, n_words]
            States.

        Returns
        -------
        bool[m, n_cells]
        """
        bits = self._bits(words)
        occ = np.zeros((bits.shape[0], self.n_cells), dtype=bool)
        occ[:, self.cells] = bits[:, : self.p]
        return occ

    @property
    def can_stand_still(self) -> bool:
        """Whether "no change" is always one of the rule's moves: 2a's fresh draw may draw the set it has (the robot
        never stands on it); an accumulating draw must add cells, case 1 draws once.

        Returns
        -------
        bool
        """
        return bool(self.memoryless or self.static)

    def changes_until_settled(self) -> int | None:
        """The most changes before every play's state is :meth:`settled` (None: it may never settle).

        Static: 0; case 1: 1; 2b and 3: each change adds ``min(count, room)``
        cells while enough can appear, so ``ceil(cap / count)`` changes reach
        the cap (a hint: where candidates run out first, for instance case 3
        off a long covered path, plays may stay unsettled longer, and the
        mission solver, which checks every play, answers unknown); 2a: None
        (its fresh draws never settle).

        Returns
        -------
        int or None
        """
        if self.static:
            return 0
        if self.once:
            return 1
        if self.accumulates and self.max_total is not None:
            return -(-min(self.max_total, self.p) // self.count)
        return None

    def settled(self, words: np.ndarray) -> np.ndarray:
        """bool[m]: no change can ever alter the state (static; case 1 after its change; the cap reached).

        Parameters
        ----------
        words : uint64[m, n_words]
            States.

        Returns
        -------
        bool[m]
        """
        words = np.asarray(words, dtype=np.uint64).reshape(-1, self.n_words)
        if self.static:
            return np.ones(words.shape[0], dtype=bool)
        if self.once:
            return (words[:, self.p >> 6] >> np.uint64(self.p & 63)) & np.uint64(1) == 1
        if self.accumulates:
            size = _popcount(words)  # the words hold the p obstacle bits only
            return (size >= min(self.max_total, self.p)) if self.max_total is not None else size >= self.p
        return np.zeros(words.shape[0], dtype=bool)

    def draw_size(self, kept: np.ndarray, n_candidates: np.ndarray) -> np.ndarray:
        """How many cells appear at a change: ``min(count, candidates)``, capped by ``max_total``.

        Parameters
        ----------
        kept : int64[m]
            Obstacle cells that stay.
        n_candidates : int64[m]
            Candidate cells.

        Returns
        -------
        int64[m]
        """
        size = np.minimum(self.count, n_candidates)
        if self.accumulates and self.max_total is not None:
            size = np.minimum(size, np.maximum(0, self.max_total - kept))
        return size

    def env_moves(self, stage: int, cells: np.ndarray, words: np.ndarray,
                  covered: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        """Every set the simulator can draw at a change (module docstring).

        Parameters
        ----------
        stage : int
            Always 0 (one choice per change).
        cells : int64[m]
            The agent's cells.
        words : uint64[m, n_words]
            The states before the change.
        covered : uint64[m, w] or None
            The covered path, packed over every cell (case 3), the agent's
            cell included.

        Returns
        -------
        parent : int64[e]
        words : uint64[e, n_words]
        """
        words = np.asarray(words, dtype=np.uint64).reshape(-1, self.n_words)
        bits = self._bits(words)
        m = bits.shape[0]
        old = bits[:, : self.p]
        cand = np.ones((m, self.p), dtype=bool)
        agent = self.index[np.asarray(cells, dtype=np.int64)]
        on = agent >= 0
        cand[np.flatnonzero(on), agent[on]] = False
        if self.accumulates:
            cand &= ~old
        if self.off_covered and covered is not None:
            cand &= ~unpack_bits(covered, self.n_cells)[:, self.cells]
        kept = old.sum(axis=1) if self.accumulates else np.zeros(m, dtype=np.int64)
        size = self.draw_size(kept, cand.sum(axis=1))
        parents, children = [], []
        for k in np.unique(size).tolist():
            rows = np.flatnonzero(size == k)
            combos = _combinations(self.p, k)
            # rows per chunk: the candidate test (rows x combos x k) and the children's bits (rows x combos x bits)
            # stay within about 32 MB
            step = max(1, (1 << 25) // max(1, combos.shape[0] * (max(k, 1) + self.n_bits)))
            for lo in range(0, rows.shape[0], step):
                r = rows[lo : lo + step]
                ok = cand[r][:, combos].all(axis=2) if k else np.ones((r.shape[0], 1), dtype=bool)
                pr, pc = np.nonzero(ok)
                # the children's words directly: the old ones (accumulating) with one bit set per new cell
                new = (words[r[pr]].copy() if self.accumulates
                       else np.zeros((pr.shape[0], self.n_words), dtype=np.uint64))
                every = np.arange(pr.shape[0])
                for j in range(k):  # each row gets one bit per pass: no two writes to one word in a pass
                    bit = combos[pc, j]
                    new[every, bit >> 6] |= np.left_shift(np.uint64(1), (bit & 63).astype(np.uint64))
                if self.once:
                    new[:, self.p >> 6] |= np.uint64(1) << np.uint64(self.p & 63)
                parents.append(r[pr])
                children.append(new)
        if not parents:
            return np.zeros(0, np.int64), np.zeros((0, self.n_words), np.uint64)
        return np.concatenate(parents), np.concatenate(children)


def _popcount(words: np.ndarray) -> np.ndarray:
    """int64[m]: the bits set in each row of uint64[m, w]."""
    if hasattr(np, "bitwise_count"):  # numpy >= 2
        return np.bitwise_count(words).sum(axis=1, dtype=np.int64)
    return unpack_bits(words, words.shape[1] * 64).sum(axis=1)

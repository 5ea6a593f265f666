"""A set of fixed-width integer rows with stable ids: the visited set of a forward exploration.

Rows (uint64[n, width]) are numbered in the order they are first added.  The
table is a hash table with open addressing (linear probing), driven a
whole batch at a time: every row of a batch probes its slot at once, rows
that find an empty slot claim it together (one of the claimants of a slot
wins, the rest are compared with the winner: equal rows are the same
vertex, the others probe on), and the rounds repeat until every row is
placed.  No sort, no Python loop over rows: a lookup costs a few gathers.
A hash is never trusted alone: a row matches only when it equals the
stored one, so the table is exact.

>>> table = RowTable(2)
>>> table.add(np.array([[1, 2], [3, 4], [1, 2]], dtype=np.uint64)).tolist()
[0, 1, 0]
>>> table.find(np.array([[3, 4], [5, 6]], dtype=np.uint64)).tolist()
[1, -1]
"""

from __future__ import annotations

import numpy as np

__all__ = ["RowTable", "hash_rows"]

_MIX1 = np.uint64(0xBF58476D1CE4E5B9)
_MIX2 = np.uint64(0x94D049BB133111EB)


def hash_rows(rows: np.ndarray) -> np.ndarray:
    """A 64-bit hash of every row (splitmix64 steps over the columns).

    Parameters
    ----------
    rows : uint64[n, width]
        The rows.

    Returns
    -------
    uint64[n]
    """
    h = np.full(rows.shape[0], 0x9E3779B97F4A7C15, dtype=np.uint64)
    for c in range(rows.shape[1]):
        h ^= rows[:, c]
        h ^= h >> np.uint64(30)
        h *= _MIX1
        h ^= h >> np.uint64(27)
        h *= _MIX2
        h ^= h >> np.uint64(31)
    return h


class RowTable:
    """Rows with ids (see the module docstring).

    Parameters
    ----------
    width : int
        Columns of every row.
    """

    def __init__(self, width: int) -> None:
        self.width = int(width)
        self._rows = np.zeros((1024, self.width), dtype=np.uint64)
        self._hashes = np.zeros(1024, dtype=np.uint64)
        self._n = 0
        self._slots = np.full(2048, -1, dtype=np.int64)

    def __len__(self) -> int:
        return self._n

    @property
    def rows(self) -> np.ndarray:
        """uint64[n, width]: every row, by id (a view)."""
        return self._rows[: self._n]

    def nbytes(self) -> int:
        """Bytes held (rows, hashes and slots).

        Returns
        -------
        int
        """
        return int(self._rows.nbytes + self._hashes.nbytes + self._slots.nbytes)

    def find(self, rows: np.ndarray) -> np.ndarray:
        """The id of every row (-1 where it is not in the table).

        Parameters
        ----------
        rows : uint64[m, width]
            The rows to look up.

        Returns
        -------
        int64[m]
        """
        rows = np.ascontiguousarray(rows, dtype=np.uint64).reshape(-1, self.width)
        h = hash_rows(rows)
        ids, _ = self._probe(rows, h)
        return ids

    def _probe(self, rows: np.ndarray, h: np.ndarray, start: np.ndarray | None = None
               ) -> tuple[np.ndarray, np.ndarray]:
        """Each row's id (-1: absent) and, for the absent ones, the first empty slot of its probe sequence.

        The sequence starts at the row's home slot, or at ``start`` (rows
        whose earlier slots other rows have just taken).
        """
        mask = np.int64(self._slots.shape[0] - 1)
        pos = (h & np.uint64(mask)).astype(np.int64) if start is None else start.copy()
        ids = np.full(rows.shape[0], -1, dtype=np.int64)
        empty_at = np.full(rows.shape[0], -1, dtype=np.int64)
        todo = np.arange(rows.shape[0])
        while todo.shape[0]:
            sid = self._slots[pos[todo]]
            empty = sid < 0
            empty_at[todo[empty]] = pos[todo[empty]]
            live = ~empty
            t, s = todo[live], sid[live]
            same = self._hashes[s] == h[t]
            if same.any():
                same_idx = np.flatnonzero(same)
                same[same_idx] = (self._rows[s[same_idx]] == rows[t[same_idx]]).all(axis=1)
            ids[t[same]] = s[same]
            todo = t[~same]
            pos[todo] = (pos[todo] + 1) & mask
        return ids, empty_at

    def add(self, rows: np.ndarray) -> np.ndarray:
        """Add the rows not yet in the table; the id of every row.

        Parameters
        ----------
        rows : uint64[m, width]
            The rows (duplicates allowed).

        Returns
        -------
        int64[m]
            The id of each row; new rows get the next ids, in the order of
            their first occurrence.
        """
        rows = np.ascontiguousarray(rows, dtype=np.uint64).reshape(-1, self.width)
        m = rows.shape[0]
        if m == 0:
            return np.zeros(0, dtype=np.int64)
        self._reserve(self._n + m)
        n0 = self._n
        h = hash_rows(rows)
        ids, empty_at = self._probe(rows, h)
        todo = np.flatnonzero(ids < 0)
        pos = empty_at
        mask = np.int64(self._slots.shape[0] - 1)
        while todo.shape[0]:
            # every absent row claims its empty slot; one claimant per slot wins (whichever write lands last)
            claim = pos[todo]
            self._slots[claim] = -2 - todo  # a mark: which batch row holds the slot
            holder = -2 - self._slots[claim]
            won = holder == todo
            winners = todo[won]
            new_id = self._n + np.arange(winners.shape[0])
            self._rows[new_id] = rows[winners]
            self._hashes[new_id] = h[winners]
            self._slots[pos[winners]] = new_id
            self._n += winners.shape[0]
            ids[winners] = new_id
            lost = todo[~won]
            hold_id = ids[holder[~won]]
            dup = (h[holder[~won]] == h[lost]) & (rows[holder[~won]] == rows[lost]).all(axis=1)
            ids[lost[dup]] = hold_id[dup]
            rest = lost[~dup]
            # the others probe on from the slot they lost, past every slot that is now taken
            pos[rest] = (pos[rest] + 1) & mask
            again, again_empty = self._probe(rows[rest], h[rest], pos[rest])
            ids[rest] = again
            pos[rest] = again_empty
            todo = rest[again < 0]
        if self._n > n0:
            self._renumber(ids, n0)
        return ids

    def _renumber(self, ids: np.ndarray, n0: int) -> None:
        """Give this batch's new rows their ids in the order of their first occurrence (the claims gave any order)."""
        k = self._n - n0
        first = np.full(k, ids.shape[0], dtype=np.int64)
        fresh = ids >= n0
        np.minimum.at(first, ids[fresh] - n0, np.flatnonzero(fresh))
        order = np.argsort(first, kind="stable")          # new id j + n0 is the old id order[j] + n0
        relabel = np.empty(k, dtype=np.int64)
        relabel[order] = np.arange(k)
        self._rows[n0 : self._n] = self._rows[n0 : self._n][order]
        self._hashes[n0 : self._n] = self._hashes[n0 : self._n][order]
        ids[fresh] = relabel[ids[fresh] - n0] + n0
        # the slots of the new rows: found again through their hashes
        slots = self._slots
        taken = np.flatnonzero(slots >= n0)
        slots[taken] = relabel[slots[taken] - n0] + n0

    def _reserve(self, n: int) -> None:
        """Room for ``n`` rows, and at most half of the slots taken (rehashed when it grows)."""
        if n > self._rows.shape[0]:
            size = max(n, 2 * self._rows.shape[0])
            rows = np.zeros((size, self.width), dtype=np.uint64)
            rows[: self._n] = self._rows[: self._n]
            hashes = np.zeros(size, dtype=np.uint64)
            hashes[: self._n] = self._hashes[: self._n]
            self._rows, self._hashes = rows, hashes
        if 2 * n > self._slots.shape[0]:
            capacity = self._slots.shape[0]
            while 2 * n > capacity:
                capacity *= 2
            self._slots = np.full(capacity, -1, dtype=np.int64)
            self._place(np.arange(self._n, dtype=np.int64))

    def _place(self, ids: np.ndarray) -> None:
        """Put stored rows (all distinct) into the slots, round by round."""
        mask = np.int64(self._slots.shape[0] - 1)
        pos = (self._hashes[ids] & np.uint64(mask)).astype(np.int64)
        todo = np.arange(ids.shape[0])
        while todo.shape[0]:
            free = self._slots[pos[todo]] < 0
            cand = todo[free]
            self._slots[pos[cand]] = ids[cand]
            won = self._slots[pos[cand]] == ids[cand]
            todo = np.concatenate([todo[~free], cand[~won]])
            pos[todo] = (pos[todo] + 1) & mask

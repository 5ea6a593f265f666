"""The chasing obstacle's rule: its states as words, its legal moves, its simulator states (exact).

See :mod:`cases.chasers` for the kind.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cases.env_state import EnvState
from cases.kinds.base import CaseKind

__all__ = ["ChaserRule", "ChaserState", "CHASER_MOVES"]

#: The move sets, in cells.
CHASER_MOVES = ("king", "rook")
_POS_BITS = 32


@dataclass(frozen=True, eq=False)
class ChaserState(EnvState):
    """An environment state of a chaser: the block's box, whether it moved at the last change, glitches spent.

    Attributes
    ----------
    moved : bool
        It moved at the last change (a half-speed chaser must then stand still or spend a glitch).
    glitches : int
        Glitches spent so far.
    """

    moved: bool = False
    glitches: int = 0

    def to_json(self) -> dict:
        """The state as plain lists, with ``moved`` and ``glitches``.

        Returns
        -------
        dict
        """
        out = super().to_json()
        out.update(moved=bool(self.moved), glitches=int(self.glitches))
        return out


def _offsets(ndim: int, moves: str) -> np.ndarray:
    grid = np.stack(np.meshgrid(*([np.array([0, -1, 1])] * ndim), indexing="ij"), axis=-1).reshape(-1, ndim)
    if moves == "rook":
        grid = grid[np.abs(grid).sum(axis=1) <= 1]
    return grid  # the first offset is 0: stay


class ChaserRule:
    """The chaser's rule for :func:`abstraction.explore_game` (exact: the simulator's own).

    A state is one word: the block's position (its lowest cell's index in
    the lattice of positions), bit 32 "moved at the last change", bits 33+
    the glitches spent.

    Parameters
    ----------
    kind : ChaserKind
        The kind.
    model : CaseModel
        The world and case.
    """

    exact = True
    #: The block may always stand still: "no change" is one of its moves at every change.
    can_stand_still = True
    n_words = 1
    n_stages = 1
    memoryless = False
    covered_cells = None
    occupancy_blocks_robot = False

    def __init__(self, kind: CaseKind, model) -> None:
        self.kind, self.model = kind, model
        grid = model.grid
        mover = model.spec.movers[0]
        lo, stop = grid.box_index_range(mover.box)
        self.size = np.asarray(stop) - np.asarray(lo)
        rlo, rstop = grid.box_index_range(mover.region)
        self.region_lo, self.region_hi = np.asarray(rlo), np.asarray(rstop) - self.size  # inclusive corner range
        self.shape = tuple(int(s) for s in np.maximum(self.region_hi - self.region_lo + 1, 0))
        n_pos = int(np.prod(self.shape))
        corners = np.stack(np.unravel_index(np.arange(n_pos), self.shape), axis=1) + self.region_lo
        block = np.stack(np.meshgrid(*[np.arange(int(k)) for k in self.size], indexing="ij"), axis=-1).reshape(
            -1, grid.ndim)
        cells_idx = corners[:, None, :] + block[None, :, :]
        self.cells = (cells_idx * grid.strides).sum(axis=2).astype(np.int64)  # [n_pos, k]
        self.allowed = ~model.world.static_blocked[self.cells].any(axis=1)
        self.corners = corners
        self.offsets = _offsets(grid.ndim, kind.moves)
        target = corners[:, None, :] + self.offsets[None, :, :]
        inside = ((target >= self.region_lo) & (target <= self.region_hi)).all(axis=2)
        rel = np.clip(target - self.region_lo, 0, np.asarray(self.shape) - 1)
        target_id = np.ravel_multi_index(tuple(np.moveaxis(rel, -1, 0)), self.shape)
        ok = inside & self.allowed[target_id]
        self.succ = np.where(ok, target_id, -1)  # [n_pos, n_offsets]
        self.initial_position = self.position_of(mover.box)
        self.max_branching = int(self.offsets.shape[0])
        self.glitch_budget = int(model.spec.count) if kind.half_speed else 0

    def position_of(self, box: np.ndarray) -> int:
        """The position of a box (the lattice index of its lowest cell).

        Parameters
        ----------
        box : float[ndim, 2]
            A cell-aligned box of the block's size.

        Returns
        -------
        int
        """
        lo, _ = self.model.grid.box_index_range(box)
        rel = np.asarray(lo) - self.region_lo
        return int(np.ravel_multi_index(tuple(int(x) for x in rel), self.shape))

    def box_of(self, position: int) -> np.ndarray:
        """float[ndim, 2]: the block's box at a position.

        Parameters
        ----------
        position : int
            A lattice index.

        Returns
        -------
        float[ndim, 2]
        """
        grid = self.model.grid
        lo = grid.lo + self.corners[position] * grid.cell_width
        return np.stack([lo, lo + self.size * grid.cell_width], axis=1)

    @staticmethod
    def fields(words: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(position, moved, glitches)`` of states.

        Parameters
        ----------
        words : uint64[m, 1]
            States.

        Returns
        -------
        tuple of int64[m]
        """
        w = np.asarray(words, dtype=np.uint64).reshape(-1)
        pos = (w & np.uint64((1 << _POS_BITS) - 1)).astype(np.int64)
        moved = ((w >> np.uint64(_POS_BITS)) & np.uint64(1)).astype(np.int64)
        glitches = (w >> np.uint64(_POS_BITS + 1)).astype(np.int64)
        return pos, moved, glitches

    @staticmethod
    def words_of(pos, moved, glitches) -> np.ndarray:
        """uint64[m, 1]: the words of states (the inverse of :meth:`fields`).

        Parameters
        ----------
        pos, moved, glitches : int arrays
            The fields.

        Returns
        -------
        uint64[m, 1]
        """
        w = (np.asarray(pos, dtype=np.uint64) | (np.asarray(moved, dtype=np.uint64) << np.uint64(_POS_BITS))
             | (np.asarray(glitches, dtype=np.uint64) << np.uint64(_POS_BITS + 1)))
        return w.reshape(-1, 1)

    def initial_words(self) -> np.ndarray:
        """uint64[1]: the block at its box, as if it had just moved (half speed), no glitch spent.

        Returns
        -------
        uint64[1]
        """
        return self.words_of([self.initial_position], [1 if self.kind.half_speed else 0], [0])[0]

    def occupancy(self, words: np.ndarray) -> np.ndarray:
        """bool[m, n_cells]: the block's cells in each state.

        Parameters
        ----------
        words : uint64[m, 1]
            States.

        Returns
        -------
        bool[m, n_cells]
        """
        pos, _, _ = self.fields(words)
        occ = np.zeros((pos.shape[0], self.model.grid.n_cells), dtype=bool)
        occ[np.repeat(np.arange(pos.shape[0]), self.cells.shape[1]), self.cells[pos].reshape(-1)] = True
        return occ

    def changes_until_settled(self) -> None:
        """None: the block never settles (it may always move again).

        Returns
        -------
        None
        """
        return None

    def mover_occupancy(self, words: np.ndarray, i: int) -> np.ndarray:
        """bool[m, n_cells]: the block's cells (it is mover 0).

        Parameters
        ----------
        words : uint64[m, 1]
            States.
        i : int
            The mover (0: the only one).

        Returns
        -------
        bool[m, n_cells]
        """
        return self.occupancy(words)

    def settled(self, words: np.ndarray) -> np.ndarray:
        """bool[m]: never (the block can always stand still and move later).

        Parameters
        ----------
        words : uint64[m, 1]
            States.

        Returns
        -------
        bool[m]
        """
        return np.zeros(np.asarray(words).reshape(-1).shape[0], dtype=bool)

    def moves(self, words: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Every legal change of states: ``(parent, new words)``.

        Parameters
        ----------
        words : uint64[m, 1]
            States.

        Returns
        -------
        parent : int64[e]
        words : uint64[e, 1]
        """
        pos, moved, glitches = self.fields(words)
        target = self.succ[pos]  # [m, n_offsets]
        ok = target >= 0
        moving = np.zeros(ok.shape, dtype=bool)
        moving[:, 1:] = True
        spends = np.zeros(ok.shape, dtype=bool)
        if self.kind.half_speed:
            spends = moving & (moved[:, None] == 1)
            ok &= ~spends | (glitches[:, None] < self.glitch_budget)
        parent, k = np.nonzero(ok)
        new_moved = moving[parent, k] if self.kind.half_speed else np.zeros(parent.shape[0], dtype=bool)
        new_glitches = glitches[parent] + spends[parent, k]
        return parent, self.words_of(target[parent, k], new_moved, new_glitches)

    def env_moves(self, stage: int, cells: np.ndarray, words: np.ndarray, covered) -> tuple[np.ndarray, np.ndarray]:
        """The block's legal changes (the robot's cell does not restrict it).

        Parameters
        ----------
        stage : int
            0 (one stage).
        cells : int64[m]
            The robot's cells.
        words : uint64[m, 1]
            States.
        covered : None
            Not read.

        Returns
        -------
        parent : int64[e]
        words : uint64[e, 1]
        """
        return self.moves(words)

    def encode(self, state: EnvState) -> np.ndarray:
        """The words of a simulator state.

        Parameters
        ----------
        state : ChaserState
            The simulator's state.

        Returns
        -------
        uint64[1]
        """
        moved = int(getattr(state, "moved", 1 if self.kind.half_speed else 0))
        return self.words_of([self.position_of(state.movers[0])], [moved], [int(getattr(state, "glitches", 0))])[0]

    def state_of(self, words: np.ndarray, previous: EnvState, n_change: int) -> ChaserState:
        """The simulator state of one state's words.

        Parameters
        ----------
        words : uint64[1]
            One state.
        previous : EnvState
            The state before (unused: the words say everything).
        n_change : int
            Changes so far.

        Returns
        -------
        ChaserState
        """
        pos, moved, glitches = self.fields(np.asarray(words).reshape(1, 1))
        return ChaserState(np.zeros(0, dtype=np.int64), self.box_of(int(pos[0]))[None], int(n_change),
                           moved=bool(moved[0]), glitches=int(glitches[0]))

    def start_context(self) -> EnvState:
        """The simulator's initial state.

        Returns
        -------
        EnvState
        """
        return self.model.reset()

    def judge(self, old_words, new_words, history, context, n_change):
        """A change judged by the kind's rule (:meth:`ChaserKind.check_change`).

        Parameters
        ----------
        old_words, new_words : uint64[1]
            The states before and after.
        history : list of int
            Cells covered (not read).
        context : EnvState
            The state before.
        n_change : int
            1 for the first change.

        Returns
        -------
        violation : Violation or None
        state, context : EnvState
            The state after (twice).
        """
        old = self.state_of(old_words, context, n_change - 1)
        new = self.state_of(new_words, context, n_change)
        return self.kind.check_change(self.model, old, new, history, n_change), new, new

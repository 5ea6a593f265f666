"""Obstacles that chase the robot: one block moving cell by cell, allowed onto the robot (slugs' benchmarks).

The paper's movers never move onto the robot; the obstacles of the reactive
synthesis benchmarks do, and the robot must keep out of their way (a
mission's ``G !hit``).  :class:`ChaserKind` is such a kind, one class for a
family, configured per instance and registered under its own name with
:func:`cases.register_case_kind` (:func:`register_chaser`):

* the obstacle is ``[[case.movers]]``'s one box, aligned to the cells (its
  ``region``, default the whole box X, is where it may roam; it never
  covers a static obstacle's cell); a ``step`` key, if written, must be one
  cell per axis (the kind's moves are fixed);
* every change (``period = 1``: every step) it moves by one of the kind's
  offsets in cells: ``"king"``, -1, 0 or +1 on each axis, or ``"rook"``,
  at most one cell along at most one axis; it stays on the grid (a move
  out of its region is no move);
* ``half_speed``: after a change in which it moved it must stand still,
  unless it spends a glitch; ``case.count`` is the glitch budget ``c``
  (0 allowed), and it starts as if it had just moved (it must stand still
  at the first change unless it spends one) — R. Ehlers' moving-obstacle
  evasion family;
* it may move onto the robot, and the robot may step where it stands now
  (it leaves before the step is judged): only the mission judges a
  collision (``hit``), on the state after both have moved.

Its explicit rule (:class:`ChaserRule`) is the simulator's own (exact) and
its simulator draws uniformly among the same legal moves.
:meth:`ChaserKind.solve_mission` decides the evasion mission ``G !hit``
symbolically, on boolean arrays over every (robot cell, obstacle position)
pair (:func:`evasion_winning`), one layer per glitch count: the greatest
fixpoint "safe, and some robot move after which every obstacle move stays
winning", with the robot's moves a dilation and the obstacle's an erosion of
the arrays along their axes.  It applies to that mission on a world without
static obstacles under the constant schedule of period 1; every other
mission on these kinds goes through the explicit product.

>>> kind = register_chaser("evasion-doc", moves="king", half_speed=True)
>>> kind.title
'the chasing obstacle (evasion-doc)'
>>> unregister_case_kind("evasion-doc")
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

from abstraction import InputError, check_box
from cases.env_state import EnvState
from cases.kinds.base import CaseKind, box_inside
from cases.kinds.registry import register_case_kind, unregister_case_kind
from cases.spec import MoverSpec
from cases.violations import RuleBroken

__all__ = ["ChaserKind", "ChaserRule", "ChaserState", "register_chaser", "evasion_winning", "CHASER_MOVES",
           "unregister_case_kind"]

#: The move sets, in cells.
CHASER_MOVES = ("king", "rook")
#: Bytes per (robot cell, block position) pair at the evasion fixpoint's peak: W0, W1, the layer above's moves,
#: the new pair, the safe set and the shifted temporaries of one erosion, at one bit each (about a dozen arrays),
#: plus the unpacked boolean "inside" array built once (one byte).
_EVASION_BYTES_PER_PAIR = 2
#: Work: one (robot cell, block position) pair for one round of the fixpoint is a bit in about thirty word
#: operations; a budget of vertices allows this many pair-rounds per vertex (about 128 word-rounds).
_PAIR_ROUNDS_PER_VERTEX = 8192
#: The evasion fixpoint works on slabs of rows of about this many bytes (they stay in the cache), on two threads.
_BLOCK_BYTES = 1 << 20
_THREADS = 2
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
    n_words = 1
    n_stages = 1
    memoryless = False
    covered_cells = None
    occupancy_blocks_robot = False

    def __init__(self, kind: "ChaserKind", model) -> None:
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


class ChaserKind(CaseKind):
    """A block that chases the robot (module docstring).

    Parameters
    ----------
    name : str
        The registry name.
    moves : {"king", "rook"}
        Its offsets.
    half_speed : bool
        Stand still after every move, unless it spends one of ``case.count`` glitches.
    """

    waits_when_blocked = False
    face_exact = True
    methods = ("explicit",)

    def __init__(self, name: str, *, moves: str = "king", half_speed: bool = False) -> None:
        if moves not in CHASER_MOVES:
            raise InputError(f"moves must be one of {', '.join(CHASER_MOVES)}, got {moves!r}")
        self.name = name
        self.title = f"the chasing obstacle ({name})"
        self.moves = moves
        self.half_speed = bool(half_speed)
        self.parameters = frozenset({"movers", "count"} if half_speed else {"movers"})
        self.count_minimum = 0

    def check_parameters(self, world, *, region, movers, prefix):
        """One cell-aligned box, off the static obstacles; ``step`` (if given) one cell per axis.

        Parameters
        ----------
        world : World
            The world.
        region : None
            Not read (refused when given).
        movers : sequence of dict
            Exactly one.
        prefix : str
            For messages.

        Returns
        -------
        region : None
        movers : tuple of MoverSpec
        """
        if region is not None:
            raise InputError(f"{prefix}.region does not apply to {self.title}; its mover's region is where it roams")
        movers = list(movers or ())
        if len(movers) != 1:
            raise InputError(f"{prefix}.movers: {self.title} has exactly one obstacle, got {len(movers)}")
        mover = movers[0]
        if isinstance(mover, MoverSpec):
            mover = {"box": mover.box, "region": mover.region, "step": mover.step}
        if not isinstance(mover, dict) or set(mover) - {"box", "region", "step"} or "box" not in mover:
            raise InputError(f"{prefix}.movers[0] must be a table with box (and region, step)")
        ndim = world.ndim
        grid = world.grid
        box = check_box(mover["box"], ndim, f"{prefix}.movers[0].box")
        reg = grid.bounds.copy() if mover.get("region") is None else check_box(mover["region"], ndim,
                                                                                f"{prefix}.movers[0].region")
        w = grid.cell_width
        for name, b in (("box", box), ("region", reg)):
            rel = (b - grid.lo[:, None]) / w
            if not np.allclose(rel, np.round(rel), atol=1e-9):
                raise InputError(f"{prefix}.movers[0].{name} {b.tolist()} must be aligned to the cells "
                                 f"(multiples of {w:g} from the box X's corner)")
        if not box_inside(reg, grid.bounds) or not box_inside(box, reg):
            raise InputError(f"{prefix}.movers[0].box must lie in its region, and the region in X")
        step = np.full(ndim, w) if mover.get("step") is None else np.asarray(mover["step"], dtype=float)
        if step.shape != (ndim,) or not np.allclose(step, w):
            raise InputError(f"{prefix}.movers[0].step: {self.title} moves one cell per axis ({w:g}); "
                             f"got {np.asarray(mover.get('step')).tolist()}")
        if world.static_blocked[grid.blocked_by_boxes([box])].any():
            raise InputError(f"{prefix}.movers[0].box covers a static obstacle")
        return None, (MoverSpec(box, reg, step),)

    def explicit_rule(self, model) -> ChaserRule:
        """The kind's exact rule (:class:`ChaserRule`).

        Parameters
        ----------
        model : CaseModel
            The world and case.

        Returns
        -------
        ChaserRule
        """
        return model.cached(f"chaser-rule-{self.name}", lambda: ChaserRule(self, model))

    def game_face(self, model):
        """No component face: the explicit rule is the game.

        Parameters
        ----------
        model : CaseModel
            The world and case.

        Raises
        ------
        NotImplementedError
            Always.
        """
        raise NotImplementedError(f"{self.title} has no game face; its explicit rule is exact")

    def step(self, model, rng, state, history):
        """A uniformly random legal change (the rule's own moves).

        Parameters
        ----------
        model : CaseModel
            The world and case.
        rng : numpy Generator
            The random source.
        state : EnvState
            The state now.
        history : sequence of int
            Cells covered (not read).

        Returns
        -------
        ChaserState
        """
        rule = self.explicit_rule(model)
        _, words = rule.moves(rule.encode(state)[None, :])
        pick = words[int(rng.integers(0, words.shape[0]))]
        return rule.state_of(pick, state, state.changes + 1)

    def check_change(self, model, old, new, history, n_change):
        """The violation of a change (None when it is one of the rule's moves).

        Parameters
        ----------
        model : CaseModel
            The world and case.
        old, new : EnvState
            The states before and after.
        history : sequence of int
            Cells covered.
        n_change : int
            1 for the first change.

        Returns
        -------
        Violation or None
        """
        rule = self.explicit_rule(model)
        _, words = rule.moves(rule.encode(old)[None, :])
        if (words[:, 0] == rule.encode(new)[0]).any():
            return None
        return RuleBroken(n_change, f"{self.title} cannot go from {old.movers[0].tolist()} to "
                                    f"{new.movers[0].tolist()} here")

    def solve_mission(self, model, compiled, max_vertices: int, max_bytes: int | None):
        """The evasion mission ``G !hit`` by :func:`evasion_winning` where it applies, else None.

        Parameters
        ----------
        model : CaseModel
            The world and case.
        compiled : CompiledMission
            The mission.
        max_vertices : int
            Budget: (robot cell, position, layer) triples times fixpoint rounds.
        max_bytes : int or None
            Memory ceiling.

        Returns
        -------
        tuple or None
            ``(realizable, reason, work)`` (``realizable`` None: the budget
            or the memory ran out); None when the mission or the scenario is
            not the one it decides.
        """
        from cases.missions.ltl import Formula

        spec, world = model.spec, model.world
        only_hit = (compiled.guarantee_now == [Formula("!", (Formula("atom", name="hit"),))]
                    and not compiled.guarantee_init and not compiled.guarantee_next
                    and not compiled.guarantee_justice and not compiled.guarantee_persist
                    and not compiled.assumption_init and not compiled.assumption_now
                    and not compiled.assumption_next and not compiled.assumption_justice
                    and not compiled.inputs and not compiled.flags)
        if not only_hit or spec.schedule != "constant" or spec.period != 1 or world.static_blocked.any():
            return None
        rule = self.explicit_rule(model)
        if not rule.allowed.all():
            return None
        layers = rule.glitch_budget + 1 if self.half_speed else 1
        pairs = world.grid.n_cells * int(np.prod(rule.shape))
        need = pairs * _EVASION_BYTES_PER_PAIR
        if max_bytes is not None and need > max_bytes:
            return None, (f"the evasion arrays need {need / 2**20:,.0f} MiB, over the memory ceiling of "
                          f"{max_bytes / 2**20:,.0f} MiB"), 0
        won, rounds = evasion_winning(world.grid.shape, rule.shape, rule.region_lo, rule.size, self.moves,
                                      self.half_speed, rule.glitch_budget, world.start_cell,
                                      rule.initial_position, max_work=max_vertices * _PAIR_ROUNDS_PER_VERTEX, cells_per_round=pairs)
        if won is None:
            return None, (f"the evasion fixpoint passed its budget of {max_vertices * _PAIR_ROUNDS_PER_VERTEX:,} "
                          f"pair-rounds ({rounds} rounds)"), \
                rounds * pairs
        return bool(won), (f"evasion fixpoint on {pairs:,} (robot cell, block position) pairs, {layers} glitch "
                           f"layer{'s' if layers != 1 else ''}, {rounds} rounds"), rounds * pairs


def register_chaser(name: str, *, moves: str = "king", half_speed: bool = False) -> ChaserKind:
    """Register a :class:`ChaserKind` under ``name`` (replacing one of that name).

    Parameters
    ----------
    name : str
        The kind's name (``case.kind``).
    moves : {"king", "rook"}
        Its offsets.
    half_speed : bool
        Half speed with ``case.count`` glitches.

    Returns
    -------
    ChaserKind

    Examples
    --------
    >>> register_chaser("evasion-doc2", half_speed=True).parameters == frozenset({"movers", "count"})
    True
    >>> unregister_case_kind("evasion-doc2")
    """
    return register_case_kind(ChaserKind(name, moves=moves, half_speed=half_speed), replace=True)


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
    rounds = 0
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

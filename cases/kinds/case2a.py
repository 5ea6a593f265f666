"""Case 2a: each period the obstacles in R vanish and a fresh random set appears.

Simulator: at every change the old cells vanish and ``count`` fresh random
cells of R appear.  Game face: any placement of up to ``count`` cells of R,
afresh every period; memoryless (the draw ignores the old placement), so
one environment vertex per agent cell serves every state.

Exact solver (``method="auto"`` with T = 1 and the constant schedule):
the game then is "a fresh placement before every agent move", whose
minimax values :func:`abstraction.period_one_values` computes for every
cell at once, without the product game.  The robot's first move is made in
the empty world; its strategy is greedy on the values
(:class:`abstraction.GreedyOnValues`); when it loses, the environment's
counter-strategy at a cell is a placement around it that kills every move
into a winning cell.

With the paper's schedule (changes after T, 2T, 4T, 10T, 34T, ... moves)
the periods grow factorially, so after K changes a period is at least as
long as the longest finite distance on the grid (the free cells less
one): from then on the robot reaches the goal within the period or is cut
off, and the environment, which may place the same cells again, keeps it
cut off.  The game is then a finite sequence of K + 1 rounds, solved
exactly by :class:`abstraction.ScheduledPlacements` (strategy:
:class:`abstraction.FollowRounds`).  A constant T > 1 uses the product
game.
"""

from __future__ import annotations

import itertools
import time

import numpy as np

from abstraction import (
    DEFAULT_MAX_BYTES, CellArena, EnvModel, FollowRounds, GreedyOnValues, ProductSolution, ScheduledPlacements,
    SearchBudgetExceeded, period_one_values,
)
from abstraction.moves import legal_moves
from cases.kinds.placements import AppearingKind, PlacementScript, set_component
from cases.kinds.registry import register_case_kind
from cases.spec import next_period

__all__ = ["Case2a"]


class Case2a(AppearingKind):
    """Case 2a (see the module docstring).

    Examples
    --------
    >>> from cases import build_case, get_world, paper_case
    >>> model = build_case(get_world("paper-2d"), paper_case("2a", count=1))
    >>> env = model.rules.game_face(model)
    >>> env.n_states, env.components[0].memoryless      # {} and 40 single cells of R
    (41, True)
    """

    name = "2a"
    title = "case 2a"
    waits_when_blocked = True
    changes_for_ever = True
    face_exact = True

    def game_face(self, model) -> EnvModel:
        # Any placement of up to ``count`` cells of R, every period.
        _, sets = self.enumerate_sets(model, model.spec.count, "count")
        comp = set_component("placement", sets, model.grid.n_cells, None, True)
        return EnvModel((comp,), (0,), model.grid.n_cells)


    def solve_game(self, model, *, method="auto", max_bytes=DEFAULT_MAX_BYTES):
        """The period-one fixpoint (``auto``, T = 1, constant schedule), else the product game.

        Parameters
        ----------
        model : CaseModel
        method : {"auto", "explicit", "bitset"}
        max_bytes : int
            Memory ceiling of the product game.

        Returns
        -------
        ProductSolution
        """
        spec = model.spec
        if method != "auto":
            return self.solve_product(model, method=method, max_bytes=max_bytes)
        t0 = time.perf_counter()
        world = model.world
        arena = self.cell_arena(model)
        if spec.schedule == "paper":
            return self._solve_rounds(model, arena, t0)
        if spec.period != 1:
            return super().solve_game(model, method="auto", max_bytes=max_bytes)
        values = period_one_values(arena, spec.count)
        start = world.start_cell
        common = dict(method="period-one", start_rank=-1, vertices=0, edges=None, build_seconds=0.0)
        if start == world.goal_cell:
            return ProductSolution(winnable=True, steps=0, solve_seconds=time.perf_counter() - t0,
                                   strategy=GreedyOnValues(values), **common)
        legal = legal_moves(world.grid, world.static_blocked)[start]
        dest = start + arena.offsets
        first = values[np.where(legal, dest, start)]
        first = first[legal & (first >= 0)]
        seconds = time.perf_counter() - t0
        if first.shape[0]:
            return ProductSolution(winnable=True, steps=1 + int(first.min()), solve_seconds=seconds,
                                   strategy=GreedyOnValues(values), **common)
        return ProductSolution(winnable=False, solve_seconds=seconds, env_script=_trap_script(arena, values, spec.count),
                               reason="every first move leads to a cell the fresh placements keep from the goal",
                               **common)


    @staticmethod
    def round_lengths(model) -> list[int]:
        """The period lengths of the paper's schedule until one covers every finite distance.

        Parameters
        ----------
        model : CaseModel

        Returns
        -------
        list of int
            L_1 .. L_{K+1}; the last is at least the free cells less one.
        """
        longest = int((~model.world.static_blocked).sum()) - 1
        lengths, i = [int(model.spec.period)], 1
        while lengths[-1] < longest:
            lengths.append(next_period(lengths[-1], i, model.spec.schedule))
            i += 1
        return lengths

    def _solve_rounds(self, model, arena: CellArena, t0: float) -> ProductSolution:
        lengths = self.round_lengths(model)
        solver = ScheduledPlacements(arena, model.spec.count, lengths)
        common = dict(method="rounds", start_rank=-1, vertices=0, edges=None, build_seconds=0.0,
                      reason=f"{len(lengths) - 1} changes, then a period of {lengths[-1]} moves")
        try:
            value, _ = solver.value(model.world.start_cell)
        except SearchBudgetExceeded as exc:
            return ProductSolution(winnable=None, solve_seconds=time.perf_counter() - t0,
                                   **dict(common, reason=f"{exc} (count = {model.spec.count})"))
        if value < float("inf"):
            return ProductSolution(winnable=True, steps=int(value), solve_seconds=time.perf_counter() - t0,
                                   strategy=FollowRounds(solver), **common)
        held: dict[str, list[int]] = {"last": []}

        def choose(cell: int, changes: int) -> list[int]:
            if changes < solver.changes:
                held["last"] = sorted(solver.env_turn(changes + 1, cell)[1])
            return held["last"]  # after the last round: the same cells again

        return ProductSolution(winnable=False, solve_seconds=time.perf_counter() - t0,
                               env_script=PlacementScript(choose, holds_after=solver.changes), **common)


def _trap_script(arena: CellArena, values: np.ndarray, count: int) -> PlacementScript:
    """At a losing cell: a placement of at most ``count`` cuttable neighbours killing every move into a winning cell."""
    blocked = arena.static_blocked

    def choose(cell: int, changes: int) -> list[int]:
        ok = arena.moves_from(cell, blocked)
        dest = cell + arena.offsets
        winning = [m for m in np.flatnonzero(ok).tolist() if values[dest[m]] >= 0]
        slots = [int(c) for c in set(arena.killers_of_moves(cell, winning))]
        for size in range(0, count + 1):
            for cells in itertools.combinations(sorted(slots), size):
                trial = blocked.copy()
                trial[list(cells)] = True
                alive = arena.moves_from(cell, trial)
                if not any(alive[m] for m in winning):
                    return list(cells)
        return []  # a winning cell: the robot was not trapped (the replay then fails)

    return PlacementScript(choose)


register_case_kind(Case2a)

"""The game face shared by the accumulating cases (2b and 3).

Monotone growth: from a set of j cells, the environment may add up to
min(count, max_total - j) of the other candidate cells.  States and moves
are counted before anything is enumerated, and refused past
:data:`MAX_ENV_STATES` / :data:`MAX_ENV_MOVES`.
"""

from __future__ import annotations

import itertools

import numpy as np

from abstraction import EnvModel, GameTooLargeError
from cases.kinds.placements import MAX_ENV_MOVES, AppearingKind, count_growth_moves, set_component

__all__ = ["AccumulatingKind"]


def growth_successors(sets: list[tuple[int, ...]], cells: np.ndarray, per_change: int, cap: int) -> list[list[int]]:
    """For each set, the index of every set it can grow into at one change."""
    index = {s: i for i, s in enumerate(sets)}
    pool = cells.tolist()
    succ = []
    for s in sets:
        rest = [c for c in pool if c not in s]
        room = min(per_change, cap - len(s), len(rest))
        nxt = []
        for size in range(room + 1):
            for extra in itertools.combinations(rest, size):
                nxt.append(index[tuple(sorted(s + extra))])
        succ.append(nxt)
    return succ


class AccumulatingKind(AppearingKind):
    """Old obstacles stay and new ones keep appearing, up to ``max_total``."""

    parameters = frozenset({"region", "count", "max_total"})
    accumulates = True

    def game_face(self, model) -> EnvModel:
        # Monotone growth of the obstacle set (see the module docstring).
        spec = model.spec

        def moves_fit(cells: np.ndarray, hint: str) -> None:
            n_moves = count_growth_moves(cells.shape[0], spec.count, spec.max_total)
            if n_moves > MAX_ENV_MOVES:
                raise GameTooLargeError(
                    f"case {self.name} with count = {spec.count}, max_total = {spec.max_total} over "
                    f"{cells.shape[0]} cells gives {n_moves:,} environment moves (limit {MAX_ENV_MOVES:,}); {hint}")

        cells, sets = self.enumerate_sets(model, spec.max_total, "max_total", check=moves_fit)
        succ = growth_successors(sets, cells, spec.count, spec.max_total)
        comp = set_component("accumulated", sets, model.grid.n_cells, succ, False)
        return EnvModel((comp,), (0,), model.grid.n_cells)

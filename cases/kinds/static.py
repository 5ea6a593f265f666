"""The static world: nothing changes."""

from __future__ import annotations

import numpy as np

from abstraction import EnvComponent, EnvModel
from cases.env_state import EnvState
from cases.kinds.base import CaseKind
from cases.kinds.registry import register_case_kind

__all__ = ["StaticKind"]


class StaticKind(CaseKind):
    """Nothing changes; the game face has one state and no moves.

    Examples
    --------
    >>> from cases import build_case, get_world, paper_case
    >>> model = build_case(get_world("paper-2d"), paper_case("static"))
    >>> model.rules.game_face(model).n_states
    1
    """

    name = "static"
    title = "the static world"
    methods = ("explicit", "face-product", "on-the-fly")
    face_exact = True
    obstacles_persist = True

    def schedule_matters(self, model) -> bool:
        # Nothing ever changes.
        return False

    def markov_reason(self, model) -> str:
        # Nothing is random.
        return ""

    @property
    def slug(self) -> str:
        """The static world's file-name word: "static"."""
        return "static"

    def game_face(self, model) -> EnvModel:
        # One state, no environment moves.
        n_cells = model.grid.n_cells
        comp = EnvComponent("static", np.zeros((1, n_cells), bool), np.zeros((1, n_cells), bool),
                            np.array([0, 1], np.int64), np.array([0], np.int64), labels=[()])
        return EnvModel((comp,), (0,), n_cells)

    def abstract_state(self, model, env: EnvModel, state: EnvState) -> int:
        # Always state 0.
        return 0

    def explicit_rule(self, model):
        # Nothing ever changes: no placement cell, settled from the start.
        from cases.kinds.placement_rule import PlacementRule

        return PlacementRule(model.grid.n_cells, np.zeros(0, dtype=np.int64), 0, static=True).bind(self, model)


register_case_kind(StaticKind)

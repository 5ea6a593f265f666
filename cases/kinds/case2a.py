"""Case 2a: each period the obstacles in R vanish and a fresh random set appears.

Simulator: at every change the old cells vanish and ``count`` fresh random
cells of R appear.  Game face: any placement of up to ``count`` cells of R,
afresh every period; memoryless (the draw ignores the old placement), so
one environment vertex per agent cell serves every state.
"""

from __future__ import annotations

from abstraction import EnvModel
from cases.kinds.placements import AppearingKind, set_component
from cases.kinds.registry import register_case_kind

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

    def game_face(self, model) -> EnvModel:
        # Any placement of up to ``count`` cells of R, every period.
        _, sets = self.enumerate_sets(model, model.spec.count, "count")
        comp = set_component("placement", sets, model.grid.n_cells, None, True)
        return EnvModel((comp,), (0,), model.grid.n_cells)


register_case_kind(Case2a)

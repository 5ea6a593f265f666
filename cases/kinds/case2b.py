"""Case 2b: old obstacles persist and new ones keep appearing in R.

Simulator: at every change ``count`` new random cells of R appear, old ones
stay, up to ``max_total``.  Game face: monotone growth inside R (up to
``count`` new cells a period, at most ``max_total`` in all).
"""

from __future__ import annotations

from cases.kinds.accumulating import AccumulatingKind
from cases.kinds.registry import register_case_kind

__all__ = ["Case2b"]


class Case2b(AccumulatingKind):
    """Case 2b (see the module docstring).

    Examples
    --------
    >>> from cases import build_case, get_world, paper_case
    >>> model = build_case(get_world("paper-2d"), paper_case("2b", count=1, max_total=1))
    >>> model.rules.game_face(model).n_states          # {} and the 40 cells of R
    41
    """

    name = "2b"
    title = "case 2b"
    waits_when_blocked = True


register_case_kind(Case2b)

"""Case 3: the open world; obstacles appear anywhere off the path covered so far.

Simulator: like case 2b but anywhere in X off the covered path.  Game face:
the same growth anywhere in X but the start and goal cells (the agent's
own cell is excluded by the no-move-onto-the-agent rule; the real rule,
"off the covered path", is stronger, so the face is a superset and a
counterexample that needs the stronger rule replays as spurious).
"""

from __future__ import annotations

from cases.kinds.accumulating import AccumulatingKind
from cases.kinds.registry import register_case_kind

__all__ = ["Case3"]


class Case3(AccumulatingKind):
    """Case 3 (see the module docstring).

    Examples
    --------
    >>> from cases import build_case, build_case_spec, build_world
    >>> w = build_world([[0, 1.2], [0, 0.4]], 0.2, [0.2, 0.2], [1.0, 0.2])
    >>> model = build_case(w, build_case_spec(w, "3", count=1, max_total=1))
    >>> model.rules.game_face(model).n_states          # {} and the one cell between start and goal
    2
    """

    name = "3"
    title = "case 3"
    parameters = frozenset({"count", "max_total"})
    uses_region = False


register_case_kind(Case3)

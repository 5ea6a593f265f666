"""The registry of case kinds: one class per kind owns every rule of the kind.

>>> from cases.kinds import get_case_kind
>>> [get_case_kind(k).title for k in ("static", "1", "4")]
['the static world', 'case 1', 'case 4']

Built-in kinds: :class:`StaticKind`, :class:`Case1`, :class:`Case2a`,
:class:`Case2b`, :class:`Case3` (one module each), :class:`Case4` (a package); the
contract is :class:`CaseKind` (:mod:`cases.kinds.base`).
"""

from cases.kinds.base import SIZE_HINT, CaseKind, ReplayStep
from cases.kinds.registry import (
    case_kind_names, get_case_kind, mark_built_in, register_case_kind, unregister_case_kind,
)
from cases.kinds.placements import (
    MAX_ENV_MOVES, MAX_ENV_STATES, AppearingKind, count_growth_moves, count_subsets,
)
from cases.kinds.static import StaticKind
from cases.kinds.case1 import BEFORE_CHANGE, Case1
from cases.kinds.case2a import Case2a
from cases.kinds.accumulating import AccumulatingKind
from cases.kinds.case2b import Case2b
from cases.kinds.case3 import Case3
from cases.kinds.case4 import MOVER_RETRIES, Case4
from cases.methods.registry import mark_built_in as _mark_methods_built_in

#: The built-in case kinds' names (every registered one: :func:`case_kind_names`).
CASE_KINDS: tuple[str, ...] = mark_built_in()
#: The built-in solving methods' names (every registered one: :func:`cases.methods.method_names`).
BUILT_IN_METHODS: tuple[str, ...] = _mark_methods_built_in()

__all__ = [
    "CaseKind", "ReplayStep", "SIZE_HINT", "BUILT_IN_METHODS", "register_case_kind", "unregister_case_kind", "get_case_kind", "case_kind_names", "CASE_KINDS",
    "AppearingKind", "AccumulatingKind", "StaticKind", "Case1", "Case2a", "Case2b", "Case3", "Case4",
    "BEFORE_CHANGE", "MOVER_RETRIES", "MAX_ENV_STATES", "MAX_ENV_MOVES", "count_subsets", "count_growth_moves",
]

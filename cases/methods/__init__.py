"""Solving methods: one protocol, one registry, one driver (Oink's solver table, for case games).

* :mod:`cases.methods.protocol` — :class:`SolvingMethod` (name, description,
  what it proves, ``applies``, ``estimate_bytes``, ``solve``), the typed
  :class:`Refusal` tree, :class:`Budget` and :class:`MethodResult`;
* :mod:`cases.methods.registry` — :func:`register_method`,
  :func:`get_method`, :func:`method_names`;
* :mod:`cases.methods.driver` — :func:`solve_with_methods`, what every
  kind's :meth:`cases.CaseKind.solve_game` runs;
* the generic methods: ``explicit`` (:mod:`cases.methods.explicit`, the
  game under the kind's own rule, exact), ``face-product`` and ``bitset``
  (:mod:`cases.methods.face`, the product on the kind's face),
  ``on-the-fly`` (:mod:`cases.methods.onthefly`, the explicit game grown
  and solved together, the general fallback of every kind).  The
  structural methods live beside the kinds that use them (``most-vital``
  in :mod:`cases.kinds.case1`, ``period-one`` and ``rounds`` in
  :mod:`cases.kinds.case2a`, ``timed-cut`` and ``never-cut`` in
  :mod:`cases.kinds.accumulating`, the case-4 ones in
  :mod:`cases.kinds.case4.methods`).

>>> from cases.methods import get_method
>>> get_method("face-product").proves.describe()
'winnable or not winnable (steps: upper bound)'
"""

from cases.methods.protocol import (
    DEFAULT_MAX_WORK, Budget, MemoryRefused, MethodRefusedError, MethodResult, NoCertificate, NotApplicable, NotListed,
    ParameterRefused, Proves, Refusal, ScheduleRefused, ShapeRefused, SolvingMethod, SpuriousCounterexample, Status,
    TimeRefused, WorkRefused,
)
from cases.methods.registry import get_method, method_names, register_method, unregister_method
from cases.methods.driver import MethodsDisagreeError, solve_with_methods, static_lower_bound
from cases.methods import explicit as _explicit  # noqa: F401  (registers "explicit")
from cases.methods import face as _face  # noqa: F401  (registers "face-product", "bitset")
from cases.methods import onthefly as _onthefly  # noqa: F401  (registers "on-the-fly")

__all__ = [
    "DEFAULT_MAX_WORK", "Budget", "MemoryRefused", "MethodRefusedError", "MethodResult", "NoCertificate",
    "NotApplicable", "NotListed", "ParameterRefused", "Proves", "Refusal", "ScheduleRefused", "ShapeRefused", "SolvingMethod",
    "SpuriousCounterexample", "Status", "TimeRefused", "WorkRefused", "get_method", "method_names",
    "register_method", "unregister_method", "MethodsDisagreeError", "solve_with_methods", "static_lower_bound",
]

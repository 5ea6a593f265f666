"""The parameters of a dynamic-environment case (plain records).

:func:`cases.build_case_spec` (:mod:`cases.parameters`) validates them
against a world and the case kind's own rules.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["CaseSpec", "MoverSpec", "SCHEDULES"]

#: How the distortion period evolves: fixed, or T <- T * i (Algorithm 1 as printed).
SCHEDULES: tuple[str, ...] = ("constant", "paper")


@dataclass(frozen=True, eq=False)
class MoverSpec:
    """One moving obstacle of case 4.

    Attributes
    ----------
    box : float[n, 2]
        Initial box.
    region : float[n, 2]
        Where the box may roam (it stays inside).
    step : float[n]
        Largest |displacement| per axis per change.
    """

    box: np.ndarray
    region: np.ndarray
    step: np.ndarray


@dataclass(frozen=True, eq=False)
class CaseSpec:
    """A case: its kind and the parameters the paper gives it.

    ``region``, ``count`` and ``max_total`` follow DESIGN.md; ``movers``
    is used by case 4 only.  ``period`` is T, the number of agent steps
    between environment changes; ``schedule`` is ``"constant"`` (T fixed)
    or ``"paper"`` (T <- T * i, Algorithm 1 as printed).  Which of them a
    kind reads is its ``parameters`` (:class:`cases.CaseKind`).
    """

    kind: str
    period: int = 1
    schedule: str = "constant"
    region: np.ndarray | None = None
    count: int = 3
    max_total: int = 12
    movers: tuple[MoverSpec, ...] = field(default=())

"""The parameters of a dynamic-environment case (plain records).

:func:`cases.build_case_spec` (:mod:`cases.parameters`) validates them
against a world and the case kind's own rules.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["CaseSpec", "MoverSpec", "SCHEDULES", "next_period", "change_times"]

#: How the distortion period evolves: fixed, or T <- T * i (Algorithm 1 as printed).
SCHEDULES: tuple[str, ...] = ("constant", "paper")


def next_period(period: int, i: int, schedule: str) -> int:
    """The distortion period after iteration ``i``: fixed, or T * i (the paper).

    Parameters
    ----------
    period : int
        T now.
    i : int
        The iteration just finished (1 for the first).
    schedule : {"constant", "paper"}
        Constant T, or the paper's T <- T * i.

    Returns
    -------
    int

    Examples
    --------
    >>> [next_period(t, i, "paper") for t, i in ((1, 1), (1, 2), (2, 3), (6, 4))]
    [1, 2, 6, 24]
    """
    if schedule == "paper":
        return period * i
    return period


def change_times(period: int, schedule: str, n: int) -> list[int]:
    """The agent steps after which the first ``n`` environment changes happen.

    Parameters
    ----------
    period : int
        The first T.
    schedule : {"constant", "paper"}
        Constant T, or the paper's T <- T * i.
    n : int
        How many changes.

    Returns
    -------
    list of int

    Examples
    --------
    >>> change_times(1, "paper", 6)
    [1, 2, 4, 10, 34, 154]
    >>> change_times(2, "constant", 3)
    [2, 4, 6]
    """
    out, t, T = [], 0, period
    for i in range(1, n + 1):
        t += T
        out.append(t)
        T = next_period(T, i, schedule)
    return out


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

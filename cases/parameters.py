"""Validate a case's parameters against a world and its kind's rules."""

from __future__ import annotations

from typing import Any

from abstraction import InputError, check_whole_number
from cases.kinds import case_kind_names, get_case_kind
from cases.spec import SCHEDULES, CaseSpec
from cases.world import World

__all__ = ["build_case_spec"]


def build_case_spec(
    world: World,
    kind: Any,
    *,
    period: Any = 1,
    schedule: Any = "constant",
    region: Any = None,
    count: Any = 3,
    max_total: Any = 12,
    movers: Any = (),
    field_prefix: str = "case",
) -> CaseSpec:
    """Validate case parameters against ``world``.

    The generic ones (period, schedule, count, max_total) are checked here;
    the kind checks its own (region, movers) with
    :meth:`cases.CaseKind.check_parameters`.

    Parameters
    ----------
    world : World
        The world (grid, static obstacles, start, goal).
    kind : str
        A registered case kind (:func:`cases.case_kind_names`).
    period : int
        T, agent steps between changes.
    schedule : {"constant", "paper"}
        Constant T, or the paper's T <- T * i.
    region : array-like, optional
        Cases 1, 2a, 2b: where obstacles appear.
    count : int
        Cases 1-3: cells per change.
    max_total : int
        Cases 2b, 3: cap on accumulated cells.
    movers : sequence
        Case 4: the moving obstacles (dicts with box, region, step).
    field_prefix : str
        Prefix of field names in messages.

    Returns
    -------
    CaseSpec

    Raises
    ------
    InputError
        Naming the field (``case.kind``, ``case.region``, ``case.movers[0].box``...).

    Examples
    --------
    >>> from cases import get_world
    >>> spec = build_case_spec(get_world("paper-2d"), "2b", region=[[2.8, 4.8], [3.2, 6.4]])
    >>> spec.kind, spec.count, spec.max_total
    ('2b', 3, 12)
    """
    p = field_prefix
    if str(kind) not in case_kind_names():
        raise InputError(f"{p}.kind must be one of {', '.join(case_kind_names())}; got {kind!r}")
    rules = get_case_kind(str(kind))
    period = check_whole_number(period, f"{p}.period")
    if schedule not in SCHEDULES:
        raise InputError(f"{p}.schedule must be 'constant' or 'paper', got {schedule!r}")
    count = check_whole_number(count, f"{p}.count", minimum=rules.count_minimum)
    max_total = check_whole_number(max_total, f"{p}.max_total")
    region_arr, mover_specs = rules.check_parameters(world, region=region, movers=movers, prefix=p)
    return CaseSpec(kind=rules.name, period=period, schedule=str(schedule), region=region_arr, count=count,
                    max_total=max_total, movers=tuple(mover_specs))

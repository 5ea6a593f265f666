"""The parameters of a dynamic-environment case, validated against a world."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from abstraction import InputError, check_box
from cases.world import World

__all__ = ["CaseSpec", "MoverSpec", "CASE_KINDS", "SCHEDULES", "build_case_spec"]

CaseKind = Literal["static", "1", "2a", "2b", "3", "4"]
CASE_KINDS: tuple[str, ...] = ("static", "1", "2a", "2b", "3", "4")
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
    or ``"paper"`` (T <- T * i, Algorithm 1 as printed).
    """

    kind: str
    period: int = 1
    schedule: str = "constant"
    region: np.ndarray | None = None
    count: int = 3
    max_total: int = 12
    movers: tuple[MoverSpec, ...] = field(default=())


def _positive_int(value: Any, name: str) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise InputError(f"{name} must be a whole number, got {value!r}")
    if value < 1:
        raise InputError(f"{name} must be at least 1, got {value}")
    return int(value)


def _inside(box: np.ndarray, outer: np.ndarray) -> bool:
    return bool(np.all(box[:, 0] >= outer[:, 0] - 1e-9) and np.all(box[:, 1] <= outer[:, 1] + 1e-9))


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
    kind = str(kind)
    if kind not in CASE_KINDS:
        raise InputError(f"{p}.kind must be one of {', '.join(CASE_KINDS)}; got {kind!r}")
    period = _positive_int(period, f"{p}.period")
    if schedule not in SCHEDULES:
        raise InputError(f"{p}.schedule must be 'constant' or 'paper', got {schedule!r}")
    count = _positive_int(count, f"{p}.count")
    max_total = _positive_int(max_total, f"{p}.max_total")
    ndim = world.ndim
    region_arr = None
    if kind in ("1", "2a", "2b"):
        if region is None:
            raise InputError(f"{p}.region is required for case {kind} (where obstacles appear)")
        region_arr = check_box(region, ndim, f"{p}.region")
        if not _inside(region_arr, world.grid.bounds):
            raise InputError(f"{p}.region {region_arr.tolist()} is not inside X = {world.grid.bounds.tolist()}")
    elif region is not None:
        region_arr = check_box(region, ndim, f"{p}.region")
    mover_specs: list[MoverSpec] = []
    if kind == "4":
        if not movers:
            raise InputError(f"{p}.movers: case 4 needs at least one moving obstacle")
        h = world.grid.h
        default_step = np.array([2 * h, h]) if ndim == 2 else np.array([h, h, h])
        for i, mover in enumerate(movers):
            name = f"{p}.movers[{i}]"
            if isinstance(mover, MoverSpec):
                mover = {"box": mover.box, "region": mover.region, "step": mover.step}
            if not isinstance(mover, dict):
                raise InputError(f"{name} must be a table with box, region, step; got {mover!r}")
            unknown = set(mover) - {"box", "region", "step"}
            if unknown:
                raise InputError(f"{name} has unknown key(s) {sorted(unknown)}; expected box, region, step")
            if "box" not in mover:
                raise InputError(f"{name}.box is required")
            box = check_box(mover["box"], ndim, f"{name}.box")
            reg = world.grid.bounds.copy() if mover.get("region") is None else check_box(
                mover["region"], ndim, f"{name}.region")
            if not _inside(reg, world.grid.bounds):
                raise InputError(f"{name}.region {reg.tolist()} is not inside X")
            if not _inside(box, reg):
                raise InputError(f"{name}.box {box.tolist()} does not start inside its region {reg.tolist()}")
            step = default_step if mover.get("step") is None else np.asarray(mover["step"], dtype=float)
            if step.shape != (ndim,) or not np.isfinite(step).all() or (step < 0).any():
                raise InputError(f"{name}.step must be {ndim} non-negative numbers, got {mover.get('step')!r}")
            mover_specs.append(MoverSpec(box=box, region=reg, step=step))
    return CaseSpec(kind=kind, period=period, schedule=str(schedule), region=region_arr, count=count,
                    max_total=max_total, movers=tuple(mover_specs))

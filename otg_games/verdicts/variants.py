"""Variants of the paper's worlds that no method was tuned for: the verdict table beyond the 36 experiments.

Each variant changes one thing of a paper experiment (the walls moved, a
third mover, movers as fast as the robot, another count or cap, another
region); :func:`variant_verdicts` decides each under both schedules, each
in a fresh worker process (its seconds and peak memory its own), as
``benchmarks/bench_verdicts.py`` prints them.  The parameters are ours.
"""

from __future__ import annotations

import time
from concurrent.futures import ProcessPoolExecutor
from typing import Any, Callable

from cases import CaseSpec, World, build_case_spec, build_world, get_world, paper_case

__all__ = ["VARIANTS", "variant", "solve_variant", "variant_verdicts"]


def _moved_walls_2d() -> World:
    # paper-2d with every bar's gap on the other side
    return build_world(bounds=[[0, 10], [0, 8]], h=0.2, start=[0.6, 0.6], goal=[9.4, 7.4], name="2d-walls-moved",
                       obstacles=[[[2.0, 2.8], [2.4, 8.0]], [[4.8, 5.6], [0.0, 5.6]], [[7.2, 8.0], [2.4, 8.0]]])


def _wide_gaps_2d() -> World:
    # paper-2d with gaps two cells wider
    return build_world(bounds=[[0, 10], [0, 8]], h=0.2, start=[0.6, 0.6], goal=[9.4, 7.4], name="2d-wide-gaps",
                       obstacles=[[[2.0, 2.8], [0.0, 4.8]], [[4.8, 5.6], [3.2, 8.0]], [[7.2, 8.0], [0.0, 4.8]]])


_P2 = "paper-2d"
_MOVERS_2D = [
    {"box": [[4.0, 4.4], [1.2, 1.6]], "region": [[2.8, 7.2], [0.0, 2.4]], "step": [0.4, 0.2]},
    {"box": [[6.0, 6.4], [6.4, 6.8]], "region": [[5.6, 7.2], [5.6, 8.0]], "step": [0.4, 0.2]},
]
_THIRD_2D = {"box": [[3.6, 4.0], [4.4, 4.8]], "region": [[2.8, 4.8], [3.2, 6.4]], "step": [0.4, 0.2]}


def _movers(step=None, extra=()):
    out = [dict(m) for m in _MOVERS_2D] + [dict(m) for m in extra]
    if step is not None:
        for m in out:
            m["step"] = list(step)
    return out


#: name -> (world, kind, case options): one change to a paper experiment each.
VARIANTS: dict[str, tuple[Callable[[], World], str, dict[str, Any]]] = {
    "2d static, walls moved": (_moved_walls_2d, "static", {}),
    "2d case 1, walls moved": (_moved_walls_2d, "1", {"region": [[2.8, 4.8], [1.6, 4.8]]}),
    "2d case 1, count 5": (lambda: get_world(_P2), "1", {"count": 5}),
    "2d case 2a, count 1": (lambda: get_world(_P2), "2a", {"count": 1}),
    "2d case 2a, wide gaps, count 2": (_wide_gaps_2d, "2a", {"count": 2, "region": [[5.6, 7.2], [0.0, 4.0]]}),
    "2d case 2b, count 1, cap 4": (lambda: get_world(_P2), "2b", {"count": 1, "max_total": 4}),
    "2d case 2b, wide gaps, count 2, cap 6": (_wide_gaps_2d, "2b", {"count": 2, "max_total": 6,
                                                                     "region": [[2.8, 4.8], [0.0, 8.0]]}),
    "2d case 3, count 1, cap 3": (lambda: get_world(_P2), "3", {"count": 1, "max_total": 3}),
    "2d case 3, wide gaps, count 1, cap 6": (_wide_gaps_2d, "3", {"count": 1, "max_total": 6}),
    "2d case 4, a third mover": (lambda: get_world(_P2), "4", {"movers": _movers(extra=[_THIRD_2D])}),
    "2d case 4, movers as fast as the robot": (lambda: get_world(_P2), "4", {"movers": _movers(step=[0.4, 0.4])}),
    "2d case 4, movers step [0.2, 0.2]": (lambda: get_world(_P2), "4", {"movers": _movers(step=[0.2, 0.2])}),
    "2d case 4, walls moved": (_moved_walls_2d, "4", {"movers": [
        {"box": [[3.2, 3.6], [6.4, 6.8]], "region": [[2.8, 4.8], [5.6, 8.0]], "step": [0.4, 0.2]},
        {"box": [[6.4, 6.8], [1.2, 1.6]], "region": [[5.6, 7.2], [0.0, 2.4]], "step": [0.4, 0.2]}]}),
    "2d case 4, wide gaps": (_wide_gaps_2d, "4", {"movers": [
        {"box": [[4.8, 5.2], [1.2, 1.6]], "region": [[4.8, 5.6], [0.0, 3.2]], "step": [0.4, 0.2]}]}),
    "3d-a case 1, count 8": (lambda: get_world("paper-3d-a"), "1", {"count": 8}),
    "3d-a case 2a, count 1": (lambda: get_world("paper-3d-a"), "2a", {"count": 1}),
    "3d-a case 2b, count 1, cap 6": (lambda: get_world("paper-3d-a"), "2b", {"count": 1, "max_total": 6}),
    "3d-a case 3, count 2, cap 4": (lambda: get_world("paper-3d-a"), "3", {"count": 2, "max_total": 4}),
    "3d-a case 4, movers as fast as the robot": (lambda: get_world("paper-3d-a"), "4", {"movers": [
        {"box": [[2.8, 3.2], [7.0, 7.4], [4.0, 4.4]], "region": [[2.6, 3.4], [6.4, 10.0], [0.0, 10.0]],
         "step": [0.4, 0.4, 0.4]},
        {"box": [[5.8, 6.2], [2.0, 2.4], [4.0, 4.4]], "region": [[5.6, 6.4], [0.0, 3.6], [0.0, 10.0]],
         "step": [0.4, 0.4, 0.4]}]}),
    "3d-b case 1, count 6": (lambda: get_world("paper-3d-b"), "1", {"count": 6}),
    "3d-b case 2a, count 3": (lambda: get_world("paper-3d-b"), "2a", {"count": 3}),
    "3d-b case 2b, count 2, cap 8": (lambda: get_world("paper-3d-b"), "2b", {"count": 2, "max_total": 8}),
    "3d-b case 3, count 1, cap 4": (lambda: get_world("paper-3d-b"), "3", {"count": 1, "max_total": 4}),
    "3d-b case 4, a third mover": (lambda: get_world("paper-3d-b"), "4", {"movers": [
        {"box": [[4.8, 5.2], [4.0, 4.4], [4.0, 4.4]], "region": [[4.6, 5.4], [3.0, 7.0], [3.0, 7.0]]},
        {"box": [[6.0, 6.4], [6.0, 6.4], [6.0, 6.4]], "region": [[5.4, 7.0], [3.0, 8.0], [2.0, 8.0]]},
        {"box": [[2.2, 2.6], [1.0, 1.4], [8.0, 8.4]], "region": [[1.0, 4.0], [0.0, 3.0], [6.0, 10.0]]}]}),
}


def variant(name: str, schedule: str = "constant") -> tuple[World, CaseSpec]:
    """The world and case of a variant.

    Parameters
    ----------
    name : str
        A key of :data:`VARIANTS`.
    schedule : {"constant", "paper"}
        The schedule.

    Returns
    -------
    World, CaseSpec

    Examples
    --------
    >>> world, spec = variant("2d case 2a, count 1")
    >>> world.name, spec.kind, spec.count
    ('paper-2d', '2a', 1)
    """
    build, kind, options = VARIANTS[name]
    world = build()
    if world.name.startswith("paper-"):
        return world, paper_case(kind, world, schedule=schedule, **options)
    return world, build_case_spec(world, kind, schedule=schedule, **options)


def solve_variant(name: str, schedule: str) -> dict[str, Any]:
    """Decide one variant; one row of the table.

    Parameters
    ----------
    name : str
        A key of :data:`VARIANTS`.
    schedule : {"constant", "paper"}
        The schedule.

    Returns
    -------
    dict
        ``variant``, ``schedule``, :meth:`Verdict.summary`'s fields and ``seconds``.
    """
    from otg_games.verdicts.verdict import solve_case

    world, spec = variant(name, schedule)
    t0 = time.perf_counter()
    verdict = solve_case(world, spec)
    row = {"variant": name, "schedule": schedule}
    row.update(verdict.summary())
    row["seconds"] = round(time.perf_counter() - t0, 3)
    return row


def variant_verdicts(schedules=("constant", "paper"), names=None, *, isolate: bool = True) -> list[dict[str, Any]]:
    """Every variant under every schedule, each in a fresh process (``isolate``).

    Parameters
    ----------
    schedules : sequence of str
        The schedules.
    names : sequence of str, optional
        Which variants (default: all).
    isolate : bool
        One fresh worker process per row.

    Returns
    -------
    list of dict
    """
    jobs = [(n, s) for n in (names or list(VARIANTS)) for s in schedules]
    if not isolate:
        return [solve_variant(n, s) for n, s in jobs]
    rows = []
    for n, s in jobs:
        with ProcessPoolExecutor(max_workers=1) as pool:
            rows.append(pool.submit(solve_variant, n, s).result())
    return rows

"""The paper's experiments, each decided: the table behind ``otg verdicts``.

Eighteen experiments (paper-2d, paper-3d-a, paper-3d-b x static and cases
1, 2a, 2b, 3, 4 with the paper's parameters), under the constant schedule
and the paper's (T <- T * i): 36 verdicts.  Each runs in a fresh worker
process so that its time and peak memory are its own
(``getrusage`` in the worker; ``isolate=False`` runs them in this process,
where the peak is the process's so far).
"""

from __future__ import annotations

import time
from concurrent.futures import ProcessPoolExecutor
from typing import Any, Iterable

from cases import WORLDS, case_kind_names, get_world, paper_case

__all__ = ["PAPER_CASES", "solve_experiment", "paper_verdicts"]

#: The cases of the paper's experiments, in the paper's order.
PAPER_CASES: tuple[str, ...] = ("static", "1", "2a", "2b", "3", "4")


def solve_experiment(world: str, kind: str, schedule: str, method: str = "auto") -> dict[str, Any]:
    """Decide one experiment; one row of the table.

    Parameters
    ----------
    world : str
        A built-in world.
    kind : str
        A case kind.
    schedule : {"constant", "paper"}
        Constant T, or the paper's T <- T * i.
    method : str
        ``auto`` (the kind's own method) or ``explicit`` (the product game).

    Returns
    -------
    dict
        ``world``, ``case``, ``schedule`` and :meth:`Verdict.summary`'s
        fields, plus ``seconds``; a refusal (an explicit method that does
        not apply) gives ``verdict = "refused"`` and its message.

    Examples
    --------
    >>> solve_experiment("paper-2d", "static", "constant")["worst_case_steps"]
    43
    """
    from abstraction import InputError
    from otg_games.verdicts.verdict import peak_mib, solve_case

    w = get_world(world)
    t0 = time.perf_counter()
    try:
        verdict = solve_case(w, paper_case(kind, w, schedule=schedule), method=method)
    except InputError as exc:
        return {"world": world, "case": kind, "schedule": schedule, "verdict": "refused", "winnable": None,
                "exact": False, "worst_case_steps": None, "steps_exact": None, "method": method,
                "reason": str(exc), "seconds": round(time.perf_counter() - t0, 3), "peak_mib": round(peak_mib(), 1)}
    row = {"world": world, "case": kind, "schedule": schedule}
    row.update(verdict.summary())
    row["seconds"] = round(time.perf_counter() - t0, 3)
    row["peak_mib"] = round(peak_mib(), 1)
    return row


def paper_verdicts(schedules: Iterable[str] = ("constant", "paper"), worlds: Iterable[str] | None = None,
                   kinds: Iterable[str] = PAPER_CASES, *, method: str = "auto", isolate: bool = True,
                   progress=None) -> list[dict[str, Any]]:
    """Every experiment's verdict (see the module docstring).

    Parameters
    ----------
    schedules : iterable of {"constant", "paper"}
        The schedules.
    worlds : iterable of str, optional
        Default: every built-in world.
    kinds : iterable of str
        Default: :data:`PAPER_CASES`.
    method : str
        ``auto`` or ``explicit``.
    isolate : bool
        One fresh worker process per experiment (its own peak memory).
    progress : callable, optional
        Called with each row as it is done.

    Returns
    -------
    list of dict
        One row per experiment (:func:`solve_experiment`).
    """
    known = set(case_kind_names())
    jobs = [(w, k, s) for w in (worlds or list(WORLDS)) for k in kinds if k in known for s in schedules]
    rows = []
    if not isolate:
        for job in jobs:
            rows.append(solve_experiment(*job, method=method))
            if progress:
                progress(rows[-1])
        return rows
    with ProcessPoolExecutor(max_workers=1, max_tasks_per_child=1) as pool:
        for row in pool.map(solve_experiment, *zip(*jobs), [method] * len(jobs)):
            rows.append(row)
            if progress:
                progress(row)
    return rows

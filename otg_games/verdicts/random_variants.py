"""Fresh random variants of the paper's experiments: held-out worlds drawn by seed, for no method to be tuned to.

:mod:`otg_games.verdicts.variants` lists 24 hand-made variants.  Held-out
checks use worlds nobody has seen, so this module draws them: from a seed,
one of the paper's three worlds, a case kind, a schedule and the paper's
parameters of that experiment, perturbed --

* the region R: every side moved by up to two cells (clipped to X);
* ``count`` by -1..+1 (at least 1) and ``max_total`` anywhere in
  ``[count, 12]``;
* case 4: each mover's box moved by up to a cell, its region's sides by up
  to two cells, its step per axis one of h and 2h; sometimes a mover
  dropped, sometimes a third one added (a copy of one, moved);
* ``period`` 1 (the paper's) three times in four, else 2.

A draw the world rejects (a box on the start, a region past X) is drawn
again from the same stream, so a seed always names one experiment.

Examples
--------
>>> label, world, spec = random_variant(3)
>>> label.split(",")[0] in ("paper-2d", "paper-3d-a", "paper-3d-b")
True
"""

from __future__ import annotations

import time
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np

from abstraction import InputError
from cases import CaseSpec, World, get_case_kind, get_world, paper_case

__all__ = ["random_variant", "solve_random_variant", "random_variant_verdicts"]

_WORLDS = ("paper-2d", "paper-2d", "paper-3d-a", "paper-3d-b")
_KINDS = ("1", "2a", "2b", "3", "4")


def _moved_box(rng: np.random.Generator, box, bounds: np.ndarray, cell: float, reach: int) -> list[list[float]]:
    """``box`` with each side moved by up to ``reach`` cells, kept inside ``bounds`` and non-empty."""
    out = []
    for (lo, hi), (blo, bhi) in zip(np.asarray(box, float), bounds):
        lo2 = min(max(blo, lo + cell * int(rng.integers(-reach, reach + 1))), bhi - cell)
        hi2 = max(min(bhi, hi + cell * int(rng.integers(-reach, reach + 1))), lo2 + cell)
        out.append([round(float(lo2), 9), round(float(hi2), 9)])
    return out


def _shifted(rng: np.random.Generator, box, bounds: np.ndarray, cell: float) -> list[list[float]]:
    """``box`` translated by up to a cell per axis, inside ``bounds``."""
    out = []
    for (lo, hi), (blo, bhi) in zip(np.asarray(box, float), bounds):
        d = cell * int(rng.integers(-1, 2))
        d = min(max(d, blo - lo), bhi - hi)
        out.append([round(float(lo + d), 9), round(float(hi + d), 9)])
    return out


def _draw(rng: np.random.Generator) -> tuple[str, World, CaseSpec]:
    name = str(rng.choice(_WORLDS))
    world = get_world(name)
    kind = str(rng.choice(_KINDS))
    schedule = str(rng.choice(["constant", "paper"]))
    bounds = np.asarray(world.grid.bounds, float)
    cell = 2 * world.grid.h
    paper_region = paper_case("1", world).region.tolist()
    paper_movers = paper_case("4", world).movers
    options: dict[str, Any] = {"schedule": schedule, "period": 1 if rng.random() < 0.75 else 2}
    parts = [name, f"case {kind}", schedule, f"T = {options['period']}"]
    used = get_case_kind(kind).parameters
    if "region" in used:
        options["region"] = _moved_box(rng, paper_region, bounds, cell, 2)
        parts.append(f"R = {options['region']}")
    if "count" in used:
        options["count"] = max(1, 3 + int(rng.integers(-1, 2)))
        parts.append(f"count {options['count']}")
    if "max_total" in used:
        options["max_total"] = int(rng.integers(options["count"], 13))
        parts.append(f"cap {options['max_total']}")
    if "movers" in used:
        movers = []
        for m in paper_movers:
            movers.append({"box": _shifted(rng, m.box.tolist(), bounds, cell),
                           "region": _moved_box(rng, m.region.tolist(), bounds, cell, 2),
                           "step": [float(rng.choice([world.grid.h, cell])) for _ in range(world.ndim)]})
        pick = float(rng.random())
        if pick < 0.2:
            movers.pop(int(rng.integers(0, len(movers))))
        elif pick < 0.4:
            extra = dict(movers[int(rng.integers(0, len(movers)))])
            extra["box"] = _shifted(rng, _shifted(rng, extra["box"], bounds, cell), bounds, cell)
            movers.append(extra)
        options["movers"] = movers
        parts.append(f"{len(movers)} movers, steps {[m['step'] for m in movers]}")
    spec = paper_case(kind, world, **options)
    return ", ".join(parts), world, spec


def random_variant(seed: int) -> tuple[str, World, CaseSpec]:
    """The random variant of ``seed``: a label, the world and the case (module docstring).

    Parameters
    ----------
    seed : int
        Any non-negative whole number.

    Returns
    -------
    (str, World, CaseSpec)
    """
    if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool) or seed < 0:
        raise InputError(f"seed must be a non-negative whole number, got {seed!r}")
    rng = np.random.default_rng([int(seed), 24])
    for _ in range(100):
        try:
            return _draw(rng)
        except InputError:
            continue  # a box on the start or goal, a region without room: draw again
    raise InputError(f"seed {seed}: no valid variant in 100 draws")  # pragma: no cover - not seen


def solve_random_variant(seed: int) -> dict[str, Any]:
    """Decide the variant of ``seed``; one row of the table.

    Parameters
    ----------
    seed : int
        Which variant (:func:`random_variant`).

    Returns
    -------
    dict
        ``seed``, ``variant``, :meth:`Verdict.summary`'s fields and ``seconds``.
    """
    from otg_games.verdicts.verdict import solve_case

    label, world, spec = random_variant(seed)
    t0 = time.perf_counter()
    verdict = solve_case(world, spec)
    row = {"seed": int(seed), "variant": label, "schedule": spec.schedule}
    row.update(verdict.summary())
    row["seconds"] = round(time.perf_counter() - t0, 3)
    return row


def random_variant_verdicts(seeds, *, isolate: bool = True) -> list[dict[str, Any]]:
    """Every seed's variant decided, each in a fresh worker process (``isolate``: its own seconds and memory).

    Parameters
    ----------
    seeds : iterable of int
        Which variants (:func:`random_variant`).
    isolate : bool
        One fresh worker process per row (else all in this process).

    Returns
    -------
    list of dict
    """
    rows = []
    for seed in seeds:
        if not isolate:
            rows.append(solve_random_variant(seed))
            continue
        with ProcessPoolExecutor(max_workers=1) as pool:
            rows.append(pool.submit(solve_random_variant, seed).result())
    return rows

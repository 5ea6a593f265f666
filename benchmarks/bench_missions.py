"""slugs' GR(1) benchmarks side by side: the moving-obstacle evasion family and the delivery example.

    python benchmarks/bench_missions.py [--json] [--evasion N:C,N:C,...] [--no-delivery] [--play STEPS]
                                        [--max-work N]

Both are built through the research API (:mod:`otg_games.slugs_examples`):
the obstacles are case kinds registered with ``register_case_kind``, the
objectives missions.  Every configuration runs in a fresh worker process
(its peak resident memory is the worker's): realizability, wall seconds,
peak MiB.  Without ``--evasion`` the published configurations run
(../shared/BENCHMARKS.md, section 6: 8 x 8 to 128 x 128), each checked
against its known answer where one is published ("ok" / "WRONG").  The
delivery row also plays the strategy for ``--play`` steps (default 10,000)
against the random and the adversarial obstacle and reports the visits and
violations.  ``--json`` prints one JSON object per line::

    {"benchmark": "evasion", "n": 16, "c": 3, "realizable": true, "seconds": 0.01, "peak_mib": 95}

One run per configuration: the solvers are deterministic and their work is
counted, so only the times vary with the machine's load.
"""

from __future__ import annotations

import argparse
import json
import resource
import time
from concurrent.futures import ProcessPoolExecutor
from typing import Any

from otg_games.slugs_examples import EVASION_PUBLISHED

#: slugs' times on a machine like ours (median of 3), and the benchmark table's, in seconds (BENCHMARKS.md §6).
SLUGS_SECONDS = {(8, 0): 0.12, (8, 1): 0.16, (16, 3): 0.57, (16, 4): 1.53, (24, 7): 8.6, (24, 8): 15.4,
                 (32, 11): 25.7, (32, 12): 32.4}
SLUGS_TABLE_SECONDS = {(48, 19): 359, (48, 20): 294, (64, 27): 36 * 60, (64, 28): 55 * 60, (96, 43): 63 * 60,
                       (96, 44): 96 * 60, (128, 59): None, (128, 60): None}
SLUGS_DELIVERY_SECONDS = 521
#: Work budget (vertices; the evasion fixpoint counts 8,192 pair-rounds per vertex): enough for 128 x 128.
DEFAULT_MAX_WORK = 1_000_000_000


def _peak_mib() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def run_evasion(n: int, c: int, max_work: int) -> dict[str, Any]:
    """One evasion configuration, solved (in a worker).

    Parameters
    ----------
    n, c : int
        Grid side and glitch budget.
    max_work : int
        Budget.

    Returns
    -------
    dict
    """
    from cases import build_case
    from cases.missions import solve_mission
    from otg_games.slugs_examples import evasion_scenario

    t0 = time.perf_counter()
    world, spec, mission = evasion_scenario(n, c)
    result = solve_mission(build_case(world, spec), mission, max_vertices=max_work, max_bytes=4 * 2**30)
    return {"benchmark": "evasion", "n": n, "c": c, "realizable": result.realizable,
            "seconds": round(time.perf_counter() - t0, 3), "peak_mib": round(_peak_mib(), 1),
            "method": result.route, "reason": result.reason}


def run_delivery(play: int, max_work: int) -> dict[str, Any]:
    """The delivery example, solved and played (in a worker).

    Parameters
    ----------
    play : int
        Steps to play against each environment (0: none).
    max_work : int
        Budget.

    Returns
    -------
    dict
    """
    from cases import build_case
    from cases.missions import solve_mission
    from otg_games.missions import run_mission
    from otg_games.slugs_examples import delivery_scenario

    t0 = time.perf_counter()
    world, spec, mission = delivery_scenario()
    result = solve_mission(build_case(world, spec), mission, max_vertices=max_work, max_bytes=4 * 2**30)
    seconds = time.perf_counter() - t0
    row: dict[str, Any] = {"benchmark": "delivery", "n": 24, "c": None, "realizable": result.realizable,
                           "seconds": round(seconds, 3), "peak_mib": round(_peak_mib(), 1), "method": result.route,
                           "product_vertices": result.product_vertices}
    if play and result.realizable:
        for env in ("random", "adversary"):
            t1 = time.perf_counter()
            trace = run_mission(world, spec, result=result, max_steps=play, environment=env, seed=1)
            report = trace.mission
            row[f"play_{env}"] = {"steps": report["steps"], "visits": report["visit_counts"],
                                  "violations": len(report["violations"]),
                                  "seconds": round(time.perf_counter() - t1, 2)}
        row["peak_mib"] = round(_peak_mib(), 1)
    return row


def _in_worker(fn, *args) -> dict[str, Any]:
    with ProcessPoolExecutor(max_workers=1, max_tasks_per_child=1) as pool:
        return pool.submit(fn, *args).result()


def _configs(text: str | None) -> list[tuple[int, int, bool | None]]:
    if text is None:
        return list(EVASION_PUBLISHED)
    known = {(n, c): r for n, c, r in EVASION_PUBLISHED}
    out = []
    for part in text.split(","):
        try:
            n, c = (int(x) for x in part.split(":"))
        except ValueError:
            raise SystemExit(f"--evasion: {part!r} is not N:C (two whole numbers)") from None
        if n < 3 or c < 0:
            raise SystemExit(f"--evasion: {part!r} needs N >= 3 and C >= 0")
        out.append((n, c, known.get((n, c))))
    return out


def _slugs(n: int, c: int) -> str:
    if (n, c) in SLUGS_SECONDS:
        return f"{SLUGS_SECONDS[(n, c)]:g} s"
    table = SLUGS_TABLE_SECONDS.get((n, c), "")
    if table is None:
        return "over 4 h (table)"
    return f"{table / 60:.0f} min (table)" if table else ""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="one JSON object per line instead of the table")
    parser.add_argument("--evasion", default=None, metavar="N:C,...", help="these configurations instead of the "
                                                                           "published ones")
    parser.add_argument("--no-delivery", action="store_true", help="leave the delivery example out")
    parser.add_argument("--play", type=int, default=10_000, metavar="STEPS",
                        help="steps to play the delivery strategy against each environment (default 10,000)")
    parser.add_argument("--max-work", type=int, default=DEFAULT_MAX_WORK, metavar="N",
                        help=f"work budget in vertices (default {DEFAULT_MAX_WORK:,})")
    args = parser.parse_args()
    if args.play < 0 or args.max_work < 1:
        raise SystemExit("--play must be >= 0 and --max-work >= 1")
    rows = []
    if not args.json:
        print("| benchmark | N | c | realizable | known | seconds | peak MiB | slugs |")
        print("|---|---|---|---|---|---|---|---|")
    for n, c, known in _configs(args.evasion):
        row = _in_worker(run_evasion, n, c, args.max_work)
        rows.append(row)
        if args.json:
            print(json.dumps({k: row[k] for k in ("benchmark", "n", "c", "realizable", "seconds", "peak_mib")}),
                  flush=True)
        else:
            check = "" if known is None else ("ok" if row["realizable"] == known else "WRONG")
            print(f"| evasion | {n} | {c} | {row['realizable']} | {check or 'unknown'} | {row['seconds']:.2f} | "
                  f"{row['peak_mib']:.0f} | {_slugs(n, c)} |", flush=True)
    if not args.no_delivery:
        row = _in_worker(run_delivery, args.play, args.max_work)
        if args.json:
            print(json.dumps({k: row[k] for k in ("benchmark", "n", "c", "realizable", "seconds", "peak_mib")}),
                  flush=True)
        else:
            print(f"| delivery | 24 x 8 | | {row['realizable']} | ok | {row['seconds']:.2f} | {row['peak_mib']:.0f} | "
                  f"{SLUGS_DELIVERY_SECONDS} s |")
            for env in ("random", "adversary"):
                p = row.get(f"play_{env}")
                if p:
                    print(f"\ndelivery strategy vs the {env} obstacle: {p['steps']} steps, visits {p['visits']}, "
                          f"violations {p['violations']} ({p['seconds']} s)")


if __name__ == "__main__":
    main()

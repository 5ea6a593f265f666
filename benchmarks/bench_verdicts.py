"""The paper's 36 experiments and 24 held-out variants, each decided; the explicit game beside.  Prints tables.

    python benchmarks/bench_verdicts.py [--table paper|variants|random|both] [--schedule both|constant|paper]
                                        [--no-explicit] [--seeds A:B] [--json]

Every experiment (3 worlds x static and cases 1-4 with the paper's
parameters, under the constant schedule and the paper's) runs in a fresh
worker process (``otg_games.verdicts.experiments``): its verdict, worst-case steps
(the minimax number of robot moves under the simulator's rule: one number
when exact, else the proved bounds "lower..upper"), the method
that decided it, wall seconds and the worker's peak resident memory.  The
explicit columns run the same experiment through the product game and its
attractor (``method="explicit"``): "refused" where it does not fit in
4 GiB or cannot represent the schedule.  One run per experiment (the
structural methods are deterministic; the times are single wall-clock
measurements on a shared machine).

The variants table (``otg_games.verdicts.variants``: a third mover, the walls
moved, movers as fast as the robot, other counts and caps) is the check
that the engine was not fitted to the 36: its steps are the bounds of the
real minimax each method proves ("43..89": at least 43, at most 89).

The random table (``--table random --seeds 0:40``,
``otg_games.verdicts.random_variants``) draws held-out variants nobody
tuned for: per seed, one paper world, kind and schedule with the paper's
parameters perturbed (regions, counts, caps, movers' boxes, regions and
steps, a mover dropped or added, the period).
"""

from __future__ import annotations

import argparse
import json

from otg_games.verdicts.experiments import paper_verdicts
from otg_games.verdicts.variants import variant_verdicts


def _steps(row: dict) -> str:
    """The steps cell: the exact minimax, or its proved bounds."""
    lo, hi = row.get("steps_lower"), row.get("steps_upper")
    if row["verdict"] != "winnable":
        return ""
    if lo is not None and lo == hi:
        return str(hi)
    return f"{'' if lo is None else lo}..{'' if hi is None else hi}"


def print_variants(schedules: tuple[str, ...], as_json: bool) -> None:
    """The held-out variants' table (one fresh worker process per row)."""
    rows = variant_verdicts(schedules)
    print("| variant | schedule | verdict | steps | method | s | peak MiB |")
    print("|---|---|---|---|---|---|---|")
    for row in rows:
        print(f"| {row['variant']} | {row['schedule']} | {row['verdict']} | {_steps(row)} | {row['method']} | "
              f"{row['seconds']:.2f} | {row['peak_mib']:.0f} |")
    definite = sum(r["verdict"] in ("winnable", "not winnable") for r in rows)
    print(f"\n{definite} of {len(rows)} variants definite")
    if as_json:
        print(json.dumps({"variants": rows}))


def print_random(seeds: range, as_json: bool) -> None:
    """Fresh random variants by seed (``otg_games.verdicts.random_variants``), one fresh worker process per row."""
    from otg_games.verdicts.random_variants import random_variant_verdicts

    rows = random_variant_verdicts(seeds)
    print("| seed | variant | verdict | steps | method | s | peak MiB |")
    print("|---|---|---|---|---|---|---|")
    for row in rows:
        print(f"| {row['seed']} | {row['variant']} | {row['verdict']} | {_steps(row)} | {row['method']} | "
              f"{row['seconds']:.2f} | {row['peak_mib']:.0f} |")
    definite = sum(r["verdict"] in ("winnable", "not winnable") for r in rows)
    slow = sum(r["seconds"] > 60 or r["peak_mib"] > 4096 for r in rows)
    print(f"\n{definite} of {len(rows)} random variants definite; {slow} over 60 s or 4 GiB")
    if as_json:
        print(json.dumps({"random_variants": rows}))


def _seeds(text: str) -> range:
    """``A:B`` -> range(A, B)."""
    try:
        a, b = (int(x) for x in text.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"--seeds takes A:B (whole numbers), got {text!r}") from None
    if not 0 <= a < b:
        raise argparse.ArgumentTypeError(f"--seeds A:B needs 0 <= A < B, got {text!r}")
    return range(a, b)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--table", choices=("paper", "variants", "random", "both"), default="paper")
    parser.add_argument("--seeds", type=_seeds, default=range(0, 40),
                        help="--table random: the seeds A:B of the fresh variants (default 0:40)")
    parser.add_argument("--schedule", choices=("both", "constant", "paper"), default="both")
    parser.add_argument("--no-explicit", action="store_true", help="skip the explicit product route")
    parser.add_argument("--json", action="store_true", help="print the rows as JSON as well")
    args = parser.parse_args()
    schedules = ("constant", "paper") if args.schedule == "both" else (args.schedule,)
    if args.table in ("paper", "both"):
        print_paper(schedules, args.no_explicit, args.json)
    if args.table in ("variants", "both"):
        print_variants(schedules, args.json)
    if args.table == "random":
        print_random(args.seeds, args.json)


def print_paper(schedules: tuple[str, ...], no_explicit: bool, as_json: bool) -> None:
    """The paper's 36 experiments' table (one fresh worker process per row)."""
    auto = paper_verdicts(schedules)
    explicit = None if no_explicit else paper_verdicts(schedules, method="explicit")
    print("| world | case | schedule | verdict | steps | method | s | peak MiB | explicit verdict | explicit s | "
          "explicit MiB |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for i, row in enumerate(auto):
        cells = [row["world"], row["case"], row["schedule"], row["verdict"], _steps(row), row["method"],
                 f"{row['seconds']:.2f}", f"{row['peak_mib']:.0f}"]
        if explicit is not None:
            e = explicit[i]
            refused = e["verdict"] == "refused"
            cells += [e["verdict"], "" if refused else f"{e['seconds']:.2f}", "" if refused else f"{e['peak_mib']:.0f}"]
        else:
            cells += ["", "", ""]
        print("| " + " | ".join(cells) + " |")
    definite = sum(r["exact"] for r in auto)
    print(f"\n{definite} of {len(auto)} definite")
    if as_json:
        print(json.dumps({"auto": auto, "explicit": explicit}))


if __name__ == "__main__":
    main()

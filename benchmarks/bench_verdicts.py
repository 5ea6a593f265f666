"""The paper's 36 experiments, each decided; the explicit product beside wherever it fits.  Prints a table.

    python benchmarks/bench_verdicts.py [--schedule both|constant|paper] [--no-explicit] [--json]

Every experiment (3 worlds x static and cases 1-4 with the paper's
parameters, under the constant schedule and the paper's) runs in a fresh
worker process (``otg_games.experiments``): its verdict, worst-case steps
(the minimax number of agent moves; "<=" marks an upper bound), the method
that decided it, wall seconds and the worker's peak resident memory.  The
explicit columns run the same experiment through the product game and its
attractor (``method="explicit"``): "refused" where it does not fit in
4 GiB or cannot represent the schedule.  One run per experiment (the
structural methods are deterministic; the times are single wall-clock
measurements on a shared machine).
"""

from __future__ import annotations

import argparse
import json

from otg_games.experiments import paper_verdicts


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--schedule", choices=("both", "constant", "paper"), default="both")
    parser.add_argument("--no-explicit", action="store_true", help="skip the explicit product route")
    parser.add_argument("--json", action="store_true", help="print the rows as JSON as well")
    args = parser.parse_args()
    schedules = ("constant", "paper") if args.schedule == "both" else (args.schedule,)
    auto = paper_verdicts(schedules)
    explicit = None if args.no_explicit else paper_verdicts(schedules, method="explicit")
    print("| world | case | schedule | verdict | steps | method | s | peak MiB | explicit verdict | explicit s | "
          "explicit MiB |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for i, row in enumerate(auto):
        steps = "" if row["worst_case_steps"] is None else str(row["worst_case_steps"])
        if steps and not row.get("steps_exact", True):
            steps = "<= " + steps
        cells = [row["world"], row["case"], row["schedule"], row["verdict"], steps, row["method"],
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
    if args.json:
        print(json.dumps({"auto": auto, "explicit": explicit}))


if __name__ == "__main__":
    main()

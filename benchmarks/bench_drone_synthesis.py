"""The drone's synthesized flight on the 3D paper worlds: abstraction, synthesis, the guarantee and the real flight.

    python benchmarks/bench_drone_synthesis.py [--json]

Per world: the manoeuvre abstraction (otg_games.drone_lattice, the default
lattice: 27 modes, manoeuvres of 1.8 s) over the world's cells, its size and
build time, the reach synthesis into the goal region (the free cells within
one cell of the goal), whether the start (at rest) is in the winning domain
and with what bound, and the real drone flown by the controller (RK4 per
control interval, the abstraction monitored as it goes).  One run each
(the build dominates; it is cached per grid within a process, not across).
"""

from __future__ import annotations

import argparse
import json
import resource
import time

import numpy as np

from cases import get_world
from otg_games.drone_lattice import GUARANTEED_LATTICE, drone_abstraction, fly_lattice_controller, synthesize_flight


def row(name: str) -> dict:
    world = get_world(name)
    t0 = time.perf_counter()
    abstraction = drone_abstraction(world.grid, GUARANTEED_LATTICE)
    t1 = time.perf_counter()
    synthesis = synthesize_flight(world, GUARANTEED_LATTICE)
    t2 = time.perf_counter()
    out = {"world": name, "states": abstraction.n_states, "pairs": abstraction.n_pairs,
           "transitions": abstraction.n_transitions, "abstraction_seconds": round(t1 - t0, 2),
           "synthesis_seconds": round(t2 - t1, 2), "domain_cells": synthesis.domain_cells,
           "free_cells": int((~world.static_blocked).sum()), "start_value": synthesis.start_value,
           "bound_seconds": round(synthesis.start_value * GUARANTEED_LATTICE.seconds, 1)
           if synthesis.start_value >= 0 else None}
    flight = fly_lattice_controller(synthesis.abstraction, synthesis.controller, GUARANTEED_LATTICE,
                                    np.array([*world.start, 0.0, 0.0, 0.0]))
    out.update(reached=flight.reached, manoeuvres=flight.manoeuvres,
               flight_seconds=round(len(flight.inputs) * GUARANTEED_LATTICE.params.tau, 1),
               metres_from_goal=round(float(np.linalg.norm(flight.states[-1, :3] - np.asarray(world.goal))), 2),
               monitor=flight.monitor or "clean", message=flight.message,
               fly_seconds=round(time.perf_counter() - t2, 2),
               peak_mib=round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print the rows as JSON")
    args = parser.parse_args()
    rows = [row(name) for name in ("paper-3d-b", "paper-3d-a")]
    if args.json:
        print(json.dumps(rows))
        return
    print("| world | transitions | abstraction s | synthesis s | domain cells / free | start value (bound s) | "
          "flight | flight s | m from goal | monitor | peak MiB |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        bound = f"{r['start_value']} ({r['bound_seconds']} s)" if r["start_value"] >= 0 else "not winning"
        print(f"| {r['world']} | {r['transitions']:,} | {r['abstraction_seconds']} | {r['synthesis_seconds']} | "
              f"{r['domain_cells']:,} / {r['free_cells']:,} | {bound} | {r['message']} ({r['manoeuvres']} manoeuvres) | "
              f"{r['flight_seconds']} | {r['metres_from_goal']} | {r['monitor']} | {r['peak_mib']} |")


if __name__ == "__main__":
    main()

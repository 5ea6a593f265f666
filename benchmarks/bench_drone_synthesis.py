"""The drone's synthesized flight on the 3D paper worlds: abstraction, synthesis, the guarantee and the real flight.

    python benchmarks/bench_drone_synthesis.py [--json] [--no-runs]

Per world: the manoeuvre abstraction (otg_games.drone.lattice, the default
lattice: 27 modes, manoeuvres of 0.9 s, cells of half a world cell, over a
corridor of 3 world cells around the tracker's route), its size and build
time, the reach synthesis into the goal region (the free cells within one
cell of the goal), whether the start (at rest) is in the winning domain
and with what bound, and the real drone flown by the controller (RK4 per
control interval, the abstraction monitored as it goes).  One run each
(the build dominates; it is cached per grid within a process, not across).

Then the on-the-go loop with :class:`otg_games.SynthesizedDroneAgent` and with
the tracker (:class:`otg_games.DroneAgent`), static and cases 1-4, seed 0: the
outcome, control intervals, how the guarantee ended, and compute per run
(the abstraction is built before the first run and not counted).
"""

from __future__ import annotations

import argparse
import json
import resource
import time

import numpy as np

from cases import get_world, paper_case
from otg_games import DroneAgent, SynthesizedDroneAgent, run_on_the_go
from otg_games.drone.lattice import GUARANTEED_LATTICE, flight_abstraction, fly_lattice_controller, synthesize_flight

CASES = ("static", "1", "2a", "2b", "3", "4")


def row(name: str) -> dict:
    world = get_world(name)
    t0 = time.perf_counter()
    flight = flight_abstraction(world)
    t1 = time.perf_counter()
    synthesis = synthesize_flight(world)  # the relation is cached: this is the synthesis
    t2 = time.perf_counter()
    a = flight.abstraction
    out = {"world": name, "states": a.n_states, "pairs": a.n_pairs, "transitions": a.n_transitions,
           "corridor_cells": int(flight.corridor.sum()), "free_cells": int((~world.static_blocked).sum()),
           "abstraction_seconds": round(t1 - t0, 2), "synthesis_seconds": round(t2 - t1, 2),
           "domain_cells": synthesis.domain_cells, "start_value": synthesis.start_value,
           "bound_seconds": round(synthesis.start_value * GUARANTEED_LATTICE.seconds, 1)
           if synthesis.start_value >= 0 else None}
    fly = fly_lattice_controller(a, synthesis.controller, GUARANTEED_LATTICE, np.array([*world.start, 0.0, 0.0, 0.0]))
    out.update(reached=fly.reached, manoeuvres=fly.manoeuvres,
               flight_seconds=round(len(fly.inputs) * GUARANTEED_LATTICE.params.tau, 1),
               metres_from_goal=round(float(np.linalg.norm(fly.states[-1, :3] - np.asarray(world.goal))), 2),
               monitor=fly.monitor or "clean", message=fly.message,
               fly_seconds=round(time.perf_counter() - t2, 2),
               peak_mib=round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024))
    return out


def loop_rows(name: str) -> list[dict]:
    """The loop's runs on one world, synthesized controller and tracker."""
    world = get_world(name)
    flight_abstraction(world)  # the relation is built once, outside the timings
    out = []
    for kind in CASES:
        for agent in (SynthesizedDroneAgent(), DroneAgent()):
            t0 = time.perf_counter()
            trace = run_on_the_go(world, paper_case(kind, world), agent, seed=0)
            f = trace.flight
            out.append({"world": name, "case": kind, "agent": agent.name, "outcome": trace.outcome.value,
                        "intervals": trace.steps, "flight_seconds": round(trace.steps * f.tau, 1),
                        "guaranteed_intervals": f.guaranteed_intervals, "guarantee_bound": f.guarantee_bound,
                        "guarantee": f.guarantee, "seconds": round(time.perf_counter() - t0, 2)})
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print the rows as JSON")
    parser.add_argument("--no-runs", action="store_true", help="only the synthesis table, not the loop's runs")
    args = parser.parse_args()
    rows = [row(name) for name in ("paper-3d-b", "paper-3d-a")]
    runs = [] if args.no_runs else [r for name in ("paper-3d-b", "paper-3d-a") for r in loop_rows(name)]
    if args.json:
        print(json.dumps({"synthesis": rows, "runs": runs}))
        return
    print("| world | corridor cells / free | transitions | abstraction s | synthesis s | domain (fine cells) | "
          "start value (bound s) | flight | flight s | m from goal | monitor | peak MiB |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        bound = f"{r['start_value']} ({r['bound_seconds']} s)" if r["start_value"] >= 0 else "not winning"
        print(f"| {r['world']} | {r['corridor_cells']:,} / {r['free_cells']:,} | {r['transitions']:,} | "
              f"{r['abstraction_seconds']} | {r['synthesis_seconds']} | "
              f"{r['domain_cells']:,} | {bound} | {r['message']} ({r['manoeuvres']} manoeuvres) | "
              f"{r['flight_seconds']} | {r['metres_from_goal']} | {r['monitor']} | {r['peak_mib']} |")
    if runs:
        print()
        print("| world | case | agent | outcome | intervals | flight s | guaranteed intervals (bound) | guarantee | "
              "compute s |")
        print("|---|---|---|---|---|---|---|---|---|")
        for r in runs:
            bound = "" if r["agent"] != "synthesis+drone" else \
                f"{r['guaranteed_intervals']} ({r['guarantee_bound'] if r['guarantee_bound'] is not None else '–'})"
            print(f"| {r['world']} | {r['case']} | {r['agent']} | {r['outcome']} | {r['intervals']} | "
                  f"{r['flight_seconds']} | {bound} | {r['guarantee'] or '–'} | {r['seconds']} |")


if __name__ == "__main__":
    main()

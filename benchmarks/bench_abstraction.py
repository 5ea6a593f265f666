"""Abstraction-based controller synthesis: SCOTS's vehicle, timed beside SCOTS v0.2.

    python benchmarks/bench_abstraction.py [--repeat 3] [--json]

Builds the vehicle's abstraction (91,035 cells x 49 inputs, RK4 + growth
bound: 35,772,302 transitions), synthesizes the reach controller (winning
domain 48,018 cells; start (0.6, 0.6, 0) value 462) and flies it on the ODE.
Times are medians of --repeat runs in this process; peak memory is the
process's (``resource.getrusage``).  SCOTS v0.2 on this kind of machine:
abstraction 3.06-3.27 s, synthesis 0.18-0.40 s, 266 MB (shared/BENCHMARKS.md).

Synthesis is timed two ways: ``synthesis_seconds`` is everything after the
transition relation exists (the fixed point and the controller),
``attractor_seconds`` the fixed point alone (``BipartiteRelation.reach``).
Like SCOTS, the abstraction step builds the predecessor relation (``pre``)
beside the successors, so the split of the work is SCOTS's.  Peak memory
is the process's high-water mark (VmHWM) after abstraction and synthesis.
"""

from __future__ import annotations

import argparse
import json
import resource
import statistics
import time

import numpy as np

from abstraction.synthesis import synthesize
from otg_games.drone.vehicle import simulate_closed_loop, vehicle_dynamics, vehicle_problem



def peak_mib() -> float:
    """The process's peak resident memory (VmHWM; getrusage's maximum is inherited across exec)."""
    try:
        for line in open("/proc/self/status"):
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args(argv)
    problem = vehicle_problem()
    build, synth, fixpoint = [], [], []
    abstraction = controller = None
    for _ in range(args.repeat):
        abstraction = controller = None  # the previous repeat's arrays must not add to the peak
        t0 = time.perf_counter()
        abstraction = problem.build()
        t1 = time.perf_counter()
        controller = synthesize(abstraction, reach=problem.target)
        t2 = time.perf_counter()
        peak = peak_mib()
        abstraction.relation.reach(np.asarray(problem.target, dtype=bool))
        t3 = time.perf_counter()
        build.append(t1 - t0)
        synth.append(t2 - t1)
        fixpoint.append(t3 - t2)
    start = controller.cell_of([0.6, 0.6, 0.0])
    t5 = time.perf_counter()
    run = simulate_closed_loop(vehicle_dynamics, controller, [0.6, 0.6, 0.0])
    t6 = time.perf_counter()
    out = {
        "cells": problem.states.n_cells, "inputs": problem.inputs.n_cells, "transitions": abstraction.n_transitions,
        "pairs": abstraction.n_pairs, "winning_domain": controller.domain_size,
        "start_value": int(controller.value[start]), "largest_value": int(controller.value.max()),
        "abstraction_seconds": round(statistics.median(build), 3),
        "synthesis_seconds": round(statistics.median(synth), 3),
        "attractor_seconds": round(statistics.median(fixpoint), 3),
        "closed_loop_steps": int(run.inputs.shape[0]), "closed_loop_seconds": round(t6 - t5, 3),
        "peak_mib": round(peak, 1),
    }
    if args.json:
        print(json.dumps(out))
        return 0
    print("| | cells | inputs | transitions | winning domain | start value | abstraction s | synthesis s | "
          "attractor s | peak MiB |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    print(f"| otg-games | {out['cells']:,} | {out['inputs']} | {out['transitions']:,} | {out['winning_domain']:,} | "
          f"{out['start_value']} | {out['abstraction_seconds']:.2f} | {out['synthesis_seconds']:.2f} | "
          f"{out['attractor_seconds']:.2f} | {out['peak_mib']:.0f} |")
    print("| SCOTS v0.2 (BENCHMARKS.md) | 91,035 | 49 | 35,772,302 | 48,018 | 462 | 3.06-3.27 | 0.18-0.40 | - | 266 |")
    print(f"\nclosed loop on the ODE (solve_ivp): {out['closed_loop_steps']} steps in {out['closed_loop_seconds']:.2f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

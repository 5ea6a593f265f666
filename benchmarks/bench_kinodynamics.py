"""Drone kinodynamics: integration throughput, control decisions, whole runs.

    python benchmarks/bench_kinodynamics.py [--repeat 5]

1. Candidate (state, input) pairs integrated over one 0.3 s interval per
   second: vectorised RK4 (6 sub-steps) at several batch sizes against a
   Python loop over scipy ``solve_ivp`` (RK45, rtol 1e-10), and their
   largest disagreement.
2. Time per control decision: ``track_path`` (what the drone flies with:
   245 first inputs, a 12-wide beam of 27 continuations) and the older
   cell-by-cell ``satisfy_dynamic_constraint`` (245, 24-wide beam of 245).
3. Whole kinodynamic runs on the 3D worlds, static and cases 1-4 (seed 0):
   control intervals, flight seconds beside the sound lower bound
   (``flight_time_lower_bound``), metres flown, repairs, input reversals
   between bounds, and compute seconds per run (median of --repeat).
   ``BEFORE`` holds the same runs measured on commit c1d6fff (the
   cell-by-cell tracker over the breadth-first wavefront).
"""

from __future__ import annotations

import argparse

import numpy as np

from _timing import median_time
from cases import get_world, paper_case
from otg_games.drone.model import DroneParams, integrate_reference, integrate_rk4
from otg_games import DroneAgent, run_on_the_go
from otg_games.drone.controller import satisfy_dynamic_constraint, track_path
from otg_games.drone.route import flight_time_lower_bound

#: (world, case) -> (control intervals, metres flown, compute seconds) on commit c1d6fff, seed 0, this machine
#: (median of 3; measured beside a running test suite, so the seconds are on the high side).
BEFORE: dict[tuple[str, str], tuple[int, float, float]] = {
    ("paper-3d-a", "static"): (240, 26.8, 4.89), ("paper-3d-a", "1"): (240, 26.8, 4.93),
    ("paper-3d-a", "2a"): (240, 26.8, 4.93), ("paper-3d-a", "2b"): (240, 26.8, 4.98),
    ("paper-3d-a", "3"): (240, 26.8, 4.99), ("paper-3d-a", "4"): (240, 26.8, 5.25),
    ("paper-3d-b", "static"): (88, 11.31, 1.90), ("paper-3d-b", "1"): (88, 11.31, 1.84),
    ("paper-3d-b", "2a"): (88, 11.31, 1.82), ("paper-3d-b", "2b"): (88, 11.31, 1.85),
    ("paper-3d-b", "3"): (88, 11.31, 1.84), ("paper-3d-b", "4"): (88, 11.31, 1.96),
}


def median(fn, repeat):
    return median_time(fn, repeat)[0]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args(argv)
    p = DroneParams()
    rng = np.random.default_rng(0)

    def batch(n):
        x = np.column_stack([rng.uniform(0, 10, (n, 3)), rng.uniform(-p.psi_max, p.psi_max, n),
                             rng.uniform(-p.theta_max, p.theta_max, n), rng.uniform(-p.v_max, p.v_max, n)])
        u = rng.uniform([-p.omega_max, -p.alpha_max, -p.a_max], [p.omega_max, p.alpha_max, p.a_max], (n, 3))
        return x, u

    x_ref, u_ref = batch(50)
    t_ref = median(lambda: [integrate_reference(x_ref[i], u_ref[i]) for i in range(50)], 1)
    err = max(np.abs(integrate_rk4(x_ref[i], u_ref[i]) - integrate_reference(x_ref[i], u_ref[i])).max()
              for i in range(50))
    print("| integrator | batch | seconds | candidates / s | speed-up vs solve_ivp loop |")
    print("|---|---|---|---|---|")
    ref_rate = 50 / t_ref
    print(f"| solve_ivp loop (RK45) | 50 | {t_ref:.4f} | {ref_rate:,.0f} | 1x |")
    for n in (245, 5145, 50_000):
        x, u = batch(n)
        t = median(lambda: integrate_rk4(x, u), args.repeat)
        print(f"| vectorised RK4 | {n:,} | {t:.4f} | {n / t:,.0f} | {n / t / ref_rate:,.0f}x |")
    print(f"\nlargest RK4 / solve_ivp disagreement over 50 random admissible intervals: {err:.2e} m\n")

    world = get_world("paper-3d-a")
    blocked = world.static_blocked
    state = np.array([*world.start, 0.0, 0.0, 0.2])
    target = int(world.grid.point_to_flat(world.start + np.array([0.8, 0.0, 0.0])))
    t_dec = median(lambda: satisfy_dynamic_constraint(state, target, world.grid, blocked, p), args.repeat * 4)
    line = world.grid.flat_centre(np.array([world.start_cell, target]))
    t_track = median(lambda: track_path(state, line, world.goal_cell, world.grid, blocked, p), args.repeat * 4)
    print(f"control decision: track_path {1e3 * t_track:.2f} ms, satisfy_dynamic_constraint {1e3 * t_dec:.2f} ms "
          "(medians)\n")

    print("| world | case | outcome | control intervals | flight s | lower bound s | flown m | repairs | "
          "bang-bang input flips | rate sign changes | compute s | before: intervals / flown m / compute s |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    bounds = np.array([p.omega_max, p.alpha_max, p.a_max])
    for name in ("paper-3d-a", "paper-3d-b"):
        w = get_world(name)
        bound = flight_time_lower_bound(w.grid, w.static_blocked, w.start_cell, w.goal_cell, p)
        for kind in ("static", "1", "2a", "2b", "3", "4"):
            seconds, tr = median_time(lambda: run_on_the_go(w, paper_case(kind, w), DroneAgent(), seed=0),
                                      args.repeat)
            n = len(tr.flight.inputs)
            u = np.asarray(tr.flight.inputs).reshape(-1, 3)
            at_bound = np.abs(np.abs(u) - bounds) < 1e-9
            flips = int(((np.sign(u[1:]) * np.sign(u[:-1]) < 0) & at_bound[1:] & at_bound[:-1]).sum())
            turns = int((np.sign(u[1:, :2]) * np.sign(u[:-1, :2]) < 0).sum())  # yaw / pitch rate reversals
            before = BEFORE.get((name, kind))
            then = f"{before[0]} / {before[1]:.1f} / {before[2]:.2f}" if before else "-"
            print(f"| {name} | {kind} | {tr.outcome.value} | {n} | {n * p.tau:.1f} | {bound:.1f} | "
                  f"{tr.path_length:.1f} | {tr.flight.repairs} | {flips} | {turns} | {seconds:.2f} | {then} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

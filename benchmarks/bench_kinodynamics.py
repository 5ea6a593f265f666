"""Drone kinodynamics: integration throughput, control decisions, whole runs.

    python benchmarks/bench_kinodynamics.py [--repeat 5]

1. Candidate (state, input) pairs integrated over one 0.3 s interval per
   second: vectorised RK4 (6 sub-steps) at several batch sizes against a
   Python loop over scipy ``solve_ivp`` (RK45, rtol 1e-10), and their
   largest disagreement.
2. Time per control decision (``satisfy_dynamic_constraint``: 245
   candidates, 24-wide beam, two intervals ahead).
3. Whole kinodynamic runs on the 3D worlds, cases static, 1 and 4.
"""

from __future__ import annotations

import argparse

import numpy as np

from _timing import median_time
from cases import get_world, paper_case
from otg_games.drone import DroneParams, input_grid, integrate_reference, integrate_rk4
from otg_games import DroneAgent, run_on_the_go
from otg_games.drone_controller import satisfy_dynamic_constraint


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
    n_cand = input_grid(p).shape[0] * (1 + 24)
    print(f"control decision: {1e3 * t_dec:.2f} ms median ({n_cand:,} trajectories integrated and checked)\n")

    print("| world | case | outcome | control intervals | flight s | repairs | run s |")
    print("|---|---|---|---|---|---|---|")
    for name in ("paper-3d-a", "paper-3d-b"):
        w = get_world(name)
        for kind in ("static", "1", "4"):
            tr = run_on_the_go(w, paper_case(kind, w), DroneAgent(), seed=0)
            n = len(tr.flight.inputs)
            print(f"| {name} | {kind} | {tr.outcome.value} | {n} | {n * p.tau:.1f} | "
                  f"{tr.flight.repairs} | {tr.seconds:.2f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

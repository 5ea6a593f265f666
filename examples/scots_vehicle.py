"""SCOTS's vehicle example, rebuilt: abstraction, synthesis, closed loop, picture.

    python examples/scots_vehicle.py [OUT_DIR] [--eta 0.2]

1. Grid the vehicle's state space (91,035 cells at eta = 0.2) and its
   inputs (49), and compute the transitions by RK4 and the growth bound
   (35,772,302 at SCOTS's grid).
2. Synthesize the controller that reaches [9, 9.5] x [0, 0.5] (winning
   domain 48,018 cells; the start (0.6, 0.6, 0) has value 462).
3. Fly it on the real ODE (scipy solve_ivp) from the start and draw the
   maze, the winning domain and the path into OUT_DIR/vehicle.png (a
   temporary folder by default).

``--eta 0.4`` runs a coarser version in a second or two.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from otg_games import plotting
from otg_games.drone.vehicle import OBSTACLES, TARGET, simulate_closed_loop, solve_vehicle, vehicle_dynamics, vehicle_problem

START = (0.6, 0.6, 0.0)


def run(out: Path, eta: float) -> int:
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    problem = vehicle_problem(eta=eta)
    abstraction, controller = solve_vehicle(problem)
    t1 = time.perf_counter()
    print(f"{problem.states.n_cells:,} cells, {problem.inputs.n_cells} inputs, {abstraction.n_transitions:,} "
          f"transitions; winning domain {controller.domain_size:,} cells ({t1 - t0:.1f} s)")
    start_cell = controller.cell_of(START)
    if not controller.winning[start_cell]:
        print(f"the start {START} is outside the winning domain at eta = {eta}")
        return 1
    print(f"start {START}: value {controller.value[start_cell]} (guaranteed steps to the target)")
    loop = simulate_closed_loop(vehicle_dynamics, controller, START)
    print(f"closed loop on the ODE: {loop.reason} after {len(loop.inputs)} steps")
    fig = plotting.new_figure(6, 6)
    plotting.plot_closed_loop(controller, loop, OBSTACLES, TARGET, ax=fig.add_subplot(1, 1, 1))
    path = plotting.save_figure(fig, out / "vehicle.png")
    print(f"picture: {path}")
    return 0 if loop.reached else 1


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", nargs="?", type=Path, default=None, help="output folder (default: a temporary one)")
    parser.add_argument("--eta", type=float, default=0.2, help="state cell width (default 0.2, SCOTS's)")
    args = parser.parse_args(argv)
    if args.out is not None:
        return run(args.out, args.eta)
    with tempfile.TemporaryDirectory() as tmp:
        return run(Path(tmp), args.eta)


if __name__ == "__main__":
    raise SystemExit(main())

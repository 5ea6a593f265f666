"""The paper's six cases under their random model: success rates with intervals, three planners; print a table.

    python benchmarks/bench_study.py [--runs 1000] [--runs-3d N] [--astar-runs-3d N] [--worlds paper-2d paper-3d-a]
                                     [--cases static 1 2a 2b 3 4] [--planners wavefront astar game]
                                     [--workers 2] [--no-exact]

For every world, case (the paper's parameters, constant period) and
planner: ``--runs`` seeded runs of the on-the-go loop (:func:`otg_games.probability.sweep.sweep`
on one local Dask cluster for the whole study), the success rate with its
exact Clopper-Pearson 95% interval, the mean and 95th percentile of the
steps of the runs that arrived, the mean planning time per replan, and
for the game planner the share of periods planned by the wavefront
fallback (outside the winning region).  A combination whose game has no
strategy to play (too large, or no exact method) is reported as such.

Beside cases 1 and 2a: the exact probability of reaching the goal
(:func:`otg_games.probability.exact.case_probability`), for the optimal planner
and for the wavefront, with its method ("sure-win": the game's verdict
says the robot always wins; "mdp": the Markov model), or why it is not
computed (the model too large).
"""

from __future__ import annotations

import argparse
import sys
import time

from otg_games.probability.sweep import sweep

CASES = ("static", "1", "2a", "2b", "3", "4")
EXACT_CASES = ("1", "2a")


def _exact(world: str, case: str, planner: str) -> str:
    from abstraction import GameTooLargeError, UnsupportedParameterError
    from cases import get_world, paper_case
    from otg_games.probability.exact import case_probability

    w = get_world(world)
    try:
        r = case_probability(w, paper_case(case, w), planner=planner, eps=1e-6)
    except (GameTooLargeError, UnsupportedParameterError) as exc:
        return f"not computed ({str(exc).split(';')[0][:60]})"
    width = "" if r.upper - r.lower < 1e-9 else f" in [{r.lower:.6f}, {r.upper:.6f}]"
    return f"{r.probability:.6f}{width} ({r.method}, {r.seconds:.1f} s)"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=1000, help="runs per 2D combination (default 1000)")
    parser.add_argument("--runs-3d", type=int, default=None, help="runs per 3D combination (default: --runs)")
    parser.add_argument("--astar-runs-3d", type=int, default=None,
                        help="runs of A* per 3D combination (default: --runs-3d; the README's table: 200, A* being "
                             "the slow sequential reference there)")
    parser.add_argument("--worlds", nargs="+", default=["paper-2d", "paper-3d-a"])
    parser.add_argument("--cases", nargs="+", default=list(CASES))
    parser.add_argument("--planners", nargs="+", default=["wavefront", "astar", "game"])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--no-exact", action="store_true", help="skip the exact probabilities")
    args = parser.parse_args(argv)
    from distributed import Client, LocalCluster

    import dask

    from otg_games.probability.sweep import _QUIET_WORKERS

    with dask.config.set(_QUIET_WORKERS):
        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                               dashboard_address=None, silence_logs=40)
    client = Client(cluster)
    print("| world | case | planner | runs | success | 95% interval | steps mean | steps p95 | ms / replan | "
          "fallback periods | exact P (optimal) | exact P (wavefront) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    try:
        for world in args.worlds:
            runs = args.runs_3d if (args.runs_3d and world != "paper-2d") else args.runs
            for case in args.cases:
                exact = {}
                if not args.no_exact and case in EXACT_CASES:
                    exact = {p: _exact(world, case, p) for p in ("optimal", "wavefront")}
                for planner in args.planners:
                    t0 = time.perf_counter()
                    n_runs = args.astar_runs_3d if (planner == "astar" and world != "paper-2d"
                                                    and args.astar_runs_3d) else runs
                    res = sweep(world, case, runs=n_runs, planner=planner, scheduler=cluster.scheduler_address)
                    s = res.summary[0]
                    rows = [r for r in res.rows if r["outcome"] != "error"]
                    errors = [r for r in res.rows if r["outcome"] == "error"]
                    if not rows:
                        reason = errors[0]["message"].split(";")[0][:70] if errors else "no runs"
                        print(f"| {world} | {case} | {planner} | {n_runs} | no strategy to play: {reason} "
                              f"| | | | | | | |")
                        continue
                    arrived = [float(r["steps"]) for r in rows if r["outcome"] == "reached"]
                    mean = sum(arrived) / len(arrived) if arrived else float("nan")
                    p95 = sorted(arrived)[int(0.95 * (len(arrived) - 1))] if arrived else float("nan")
                    replans = sum(float(r["replans"]) for r in rows)
                    ms = 1000 * sum(float(r["planning_seconds"]) for r in rows) / max(replans, 1)
                    fb = ""
                    if planner == "game":
                        fallbacks = sum(float(r["fallbacks"] or 0) for r in rows)
                        fb = f"{fallbacks / max(replans, 1):.0%}"
                    print(f"| {world} | {case} | {planner} | {s['runs']} | {s['success_rate']:.3f} | "
                          f"[{s['ci_low']:.3f}, {s['ci_high']:.3f}] | {mean:.1f} | {p95:.0f} | {ms:.2f} | {fb} | "
                          f"{exact.get('optimal', '')} | {exact.get('wavefront', '') if planner == 'wavefront' else ''} |",
                          flush=True)
                    print(f"  {world} {case} {planner}: {time.perf_counter() - t0:.0f} s", file=sys.stderr, flush=True)
    finally:
        client.close()
        cluster.close()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

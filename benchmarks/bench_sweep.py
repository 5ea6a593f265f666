"""Sweep throughput on Dask distributed: one worker, two workers, and a plain multiprocessing.Pool; print a table.

    python benchmarks/bench_sweep.py [--runs 1000] [--world paper-2d] [--case 4] [--chunk 25] [--repeat 1]

The same runs (seeds ``SeedSequence([0, i])``, the sweep's own) three
ways: :func:`otg_games.probability.sweep.sweep` on a ``LocalCluster`` of one worker
process, the same on two, and ``multiprocessing.Pool(2).imap_unordered``
over the same chunks of :func:`otg_games.probability.sweep.run_chunk`.  Wall seconds
from the call to the last row, cluster or pool start included (each run
of the table starts its own).  Targets (issue 11): two workers at least
1.7x one worker, and within 10% of the pool.  The rows are checked equal
across the three (determinism).
"""

from __future__ import annotations

import argparse
import multiprocessing
import os

from _timing import median_time
from otg_games.probability.sweep import run_chunk, sweep


def _pool_chunk(job):
    world, case, chunk_runs = job
    return run_chunk(world, case, "wavefront", 0, {}, chunk_runs, 0, 2000)


def pool_sweep(world: str, case: str, runs: int, chunk: int, processes: int) -> list[dict]:
    """The same chunks on a ``multiprocessing.Pool``."""
    jobs = [(world, case, list(range(lo, min(runs, lo + chunk)))) for lo in range(0, runs, chunk)]
    rows: list[dict] = []
    with multiprocessing.get_context("spawn").Pool(processes) as pool:
        for batch in pool.imap_unordered(_pool_chunk, jobs):
            rows.extend(batch)
    return sorted(rows, key=lambda r: r["run"])


def _key(rows):
    return [(r["run"], r["seed"], r["outcome"], r["steps"]) for r in rows]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=1000)
    parser.add_argument("--world", default="paper-2d")
    parser.add_argument("--case", default="4")
    parser.add_argument("--chunk", type=int, default=25)
    parser.add_argument("--repeat", type=int, default=1)
    args = parser.parse_args(argv)
    print(f"{args.runs} runs of {args.world} case {args.case} (wavefront), chunks of {args.chunk}, "
          f"{os.cpu_count()} cores")
    t1, one = median_time(lambda: sweep(args.world, args.case, runs=args.runs, workers=1, chunk=args.chunk), args.repeat)
    t2, two = median_time(lambda: sweep(args.world, args.case, runs=args.runs, workers=2, chunk=args.chunk), args.repeat)
    tp, pool = median_time(lambda: pool_sweep(args.world, args.case, args.runs, args.chunk, 2), args.repeat)
    same = _key(one.rows) == _key(two.rows) == _key(pool)
    print()
    print("| how | wall s | runs / s | speed-up over one worker | vs the pool |")
    print("|---|---|---|---|---|")
    for name, t in (("Dask, 1 worker", t1), ("Dask, 2 workers", t2), ("multiprocessing.Pool(2)", tp)):
        print(f"| {name} | {t:.1f} | {args.runs / t:.1f} | {t1 / t:.2f}x | {t / tp:.2f}x |")
    summary = two.summary[0]
    print()
    print(f"success {summary['success_rate']:.3f} in [{summary['ci_low']:.3f}, {summary['ci_high']:.3f}]; "
          f"rows identical across the three: {same}")
    return 0 if same else 1


if __name__ == "__main__":
    raise SystemExit(main())

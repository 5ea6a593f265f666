"""Wavefront labelling, replanning and whole runs; prints markdown tables.

    python benchmarks/bench_wavefront.py [--repeat 5] [--quick]

1. A full wavefront recompute (legal-move table + BFS labels, what the
   loop does after every environment change) on random grids with 20 %
   obstacles, against a plain-Python BFS (deque, same moves, same
   no-corner-cutting rule) on the same grid.
2. The replanning scenario of shared/BENCHMARKS.md section 2: 50 x 40
   cells, two walls, obstacle batches revealed at steps 3, 12 and 25:
   initial plan and the three replans, wavefront and A*.
3. One whole ``otg simulate`` run per case on paper-2d (wavefront).

Medians of --repeat runs (the machine is shared and noisy).
"""

from __future__ import annotations

import argparse
import itertools
import statistics
from collections import deque

import numpy as np

from _timing import median_time
from abstraction import Grid
from cases import CASE_KINDS, get_world, paper_case
from otg_games.loop import run_on_the_go
from otg_games.planners import AStarPlanner, WavefrontPlanner, wavefront_labels


def median_ms(fn, repeat):
    return 1e3 * median_time(fn, repeat)[0]


def python_bfs(shape, blocked_nd, goal):
    """Plain-Python BFS over the grid with the project's move rule."""
    ndim = len(shape)
    offsets = [o for o in itertools.product((-1, 0, 1), repeat=ndim) if any(o)]
    dist = {goal: 0}
    queue = deque([goal])
    while queue:
        cell = queue.popleft()
        for off in offsets:
            nxt = tuple(c + o for c, o in zip(cell, off))
            if nxt in dist or not all(0 <= v < s for v, s in zip(nxt, shape)) or blocked_nd[nxt]:
                continue
            ok = True
            nz = [a for a in range(ndim) if off[a]]
            if len(nz) > 1:
                for keep in itertools.product((0, 1), repeat=len(nz)):
                    sub = list(cell)
                    for a, k in zip(nz, keep):
                        sub[a] += off[a] * k
                    if blocked_nd[tuple(sub)]:
                        ok = False
                        break
            if ok:
                dist[nxt] = dist[cell] + 1
                queue.append(nxt)
    return dist


def labelling_table(repeat, quick):
    sizes = [(25, 20), (50, 40), (250, 200), (1000, 800), (25, 25, 25), (100, 100, 100)]
    if quick:
        sizes = sizes[:3] + sizes[4:5]
    rng = np.random.default_rng(0)
    print("| grid | cells | BFS layers | full recompute ms (auto) | bitset BFS ms | frontier BFS ms (mask + BFS) "
          "| plain-Python BFS ms | speed-up (auto) |")
    print("|---|---|---|---|---|---|---|---|")
    worlds = []
    for shape in sizes:
        grid = Grid([[0, s * 0.4] for s in shape], 0.2)
        blocked = rng.random(grid.n_cells) < 0.2
        # keep the two far corners and their neighbours free, so the wave crosses the grid
        corner = np.zeros(shape, dtype=bool)
        corner[tuple(slice(0, 2) for _ in shape)] = True
        corner[tuple(slice(s - 2, s) for s in shape)] = True
        blocked &= ~corner.reshape(-1)
        worlds.append((" x ".join(map(str, shape)) + " random 20 %", grid, blocked, grid.n_cells - 1))
    two_walls = Grid([[0, 20], [0, 16]], 0.2)
    worlds.insert(2, ("50 x 40 two walls (BENCHMARKS 2)", two_walls,
                      two_walls.blocked_by_boxes([[[5.6, 6.0], [0.0, 12.0]], [[12.8, 13.2], [4.0, 16.0]]]),
                      int(two_walls.point_to_flat([19.4, 15.4]))))
    for name, grid, blocked, goal in worlds:
        shape = grid.shape
        reps = repeat * 20 if grid.n_cells <= 10**4 else (repeat if grid.n_cells <= 10**5 else max(1, repeat // 2))
        full = median_ms(lambda: wavefront_labels(grid, blocked, goal), reps)
        bits = (median_ms(lambda: wavefront_labels(grid, blocked, goal, method="bitset"), reps)
                if grid.n_cells <= 10**5 else float("nan"))
        front = median_ms(lambda: wavefront_labels(grid, blocked, goal, method="frontier"), reps)
        blocked_nd = blocked.reshape(shape)
        goal_nd = tuple(int(v) for v in grid.unravel(goal))
        naive = median_ms(lambda: python_bfs(shape, blocked_nd, goal_nd), 1 if grid.n_cells > 10**5 else 3)
        labels = wavefront_labels(grid, blocked, goal)
        dist = python_bfs(shape, blocked_nd, goal_nd)
        assert len(dist) == int((labels >= 2).sum()) and max(dist.values()) == labels.max() - 2
        bits_s = f"{bits:.3f}" if bits == bits else "-"
        print(f"| {name} | {grid.n_cells:,} | {labels.max() - 2} | {full:.3f} | {bits_s} | {front:.3f} | "
              f"{naive:.1f} | {naive / full:.0f}x |")


def replanning_table(repeat):
    """BENCHMARKS.md section 2: 50 x 40, two walls, batches at steps 3, 12, 25."""
    grid = Grid([[0, 20], [0, 16]], 0.2)  # 50 x 40 cells
    walls = [[[5.6, 6.0], [0.0, 12.0]], [[12.8, 13.2], [4.0, 16.0]]]
    static = grid.blocked_by_boxes(walls)
    start = int(grid.point_to_flat([0.6, 0.6]))
    goal = int(grid.point_to_flat([19.4, 15.4]))
    rng = np.random.default_rng(3)
    free = np.flatnonzero(~static)
    batches = [rng.choice(free, 40, replace=False) for _ in range(3)]
    print("| planner | initial plan ms | replan @3 ms | replan @12 ms | replan @25 ms |")
    print("|---|---|---|---|---|")
    for planner in (WavefrontPlanner(), AStarPlanner()):
        blocked = static.copy()
        path = planner.plan(grid, blocked, start, goal)
        row = [median_ms(lambda: planner.plan(grid, blocked, start, goal), repeat)]
        position = 0
        for step, batch in zip((3, 12, 25), batches):
            position = min(step, len(path) - 1)
            here = int(path[position])
            blocked = blocked.copy()
            blocked[batch] = True
            blocked[[here, goal]] = False
            row.append(median_ms(lambda: planner.plan(grid, blocked, here, goal), repeat))
            path = np.concatenate([path[:position], planner.plan(grid, blocked, here, goal)])
        print(f"| {planner.name} | " + " | ".join(f"{v:.3f}" for v in row) + " |")


def runs_table(repeat):
    world = get_world("paper-2d")
    print("| paper-2d case | outcome | steps | replans | path m | run s (median) | planning ms / replan |")
    print("|---|---|---|---|---|---|---|")
    for kind in CASE_KINDS:
        spec = paper_case(kind, world)
        traces = [run_on_the_go(world, spec, seed=0) for _ in range(repeat)]
        t = traces[0]
        secs = statistics.median(tr.seconds for tr in traces)
        per = 1e3 * statistics.median(tr.planning_seconds / max(1, tr.replans) for tr in traces)
        print(f"| {kind} | {t.outcome.value} | {t.steps} | {t.replans} | {t.path_length:.2f} | {secs:.3f} | {per:.3f} |")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args(argv)
    labelling_table(args.repeat, args.quick)
    print()
    replanning_table(args.repeat)
    print()
    runs_table(args.repeat)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

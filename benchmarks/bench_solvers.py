"""Time game construction, the attractor and Zielonka; print a table.

    python benchmarks/bench_solvers.py [--repeat 3] [--quick]

Random games (out-degree uniform in 1..6) and grid-shaped games (a 2D
torus whose cells alternate owners, 5 moves per cell) at 10^5, 10^6 and
10^7 edges: build (GameGraph.from_edges + reverse CSR), attractor time,
edges per second, bytes per edge, and the ratio against a plain
Python/networkx worklist attractor (skipped above 10^6 edges).  Then
Zielonka on random parity games.  Then reading PGSolver files the size of
the ones Oink was timed on (../shared/BENCHMARKS.md): a random game of 10^6
vertices, 3.5 M edges and 1,001 priorities (38 MB), and a grid-shaped
reach-avoid game of 1.6 M vertices and 7.6 M edges (75 MB; then 90 MB with
a label on every line); the vectorised reader against the line-by-line
reader (--quick skips the latter).  Medians of --repeat runs.
"""

from __future__ import annotations

import argparse
import tempfile
from collections import deque
from pathlib import Path

import numpy as np

from _timing import median_time
from solvers import GameGraph, attractor, read_pgsolver, solve_parity
from solvers.pgsolver import _assemble, _scan_lines

#: Oink's parse times for the same sizes (BENCHMARKS.md), seconds.
OINK_PARSE = {"random": (0.44, 0.57), "reach-avoid": (0.6, 0.8)}


def random_game(n_edges: int, rng: np.random.Generator):
    n = max(2, n_edges // 3)
    degree = rng.integers(1, 6, size=n)
    src = np.repeat(np.arange(n), degree)[:n_edges]
    dst = rng.integers(0, n, size=src.shape[0])
    owner = rng.integers(0, 2, size=n)
    return owner, src, dst


def grid_game(n_edges: int, rng: np.random.Generator):
    """A torus of cells; planner cells may stay or step (5 moves), environment
    cells (a random quarter) must step (4 moves), so the attractor floods."""
    side = int(np.sqrt(n_edges / 4.75))
    n = side * side
    r, c = np.divmod(np.arange(n), side)
    owner = (rng.random(n) < 0.25).astype(np.int8)
    offsets = np.array([(0, 0), (1, 0), (-1, 0), (0, 1), (0, -1)])
    rr = (r[:, None] + offsets[:, 0]) % side
    cc = (c[:, None] + offsets[:, 1]) % side
    dst = rr * side + cc
    keep = np.ones(dst.shape, dtype=bool)
    keep[:, 0] = owner == 0
    src = np.repeat(np.arange(n), 5).reshape(n, 5)
    return owner, src[keep], dst[keep]


def naive_attractor(game: GameGraph, target: np.ndarray, player: int) -> np.ndarray:
    """Worklist attractor over a networkx DiGraph, the textbook way."""
    graph = game.to_networkx()
    count = {v: graph.out_degree(v) for v in graph.nodes}
    region = set(np.flatnonzero(target).tolist())
    # an opponent who cannot move loses: its dead ends are attracted too
    region |= {v for v in graph.nodes if count[v] == 0 and graph.nodes[v]["player"] != player}
    queue = deque(region)
    while queue:
        v = queue.popleft()
        for u in graph.predecessors(v):
            if u in region:
                continue
            if graph.nodes[u]["player"] == player:
                region.add(u)
                queue.append(u)
            else:
                count[u] -= 1
                if count[u] == 0:
                    region.add(u)
                    queue.append(u)
    mask = np.zeros(game.n_vertices, dtype=bool)
    mask[list(region)] = True
    return mask


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--quick", action="store_true", help="only the two smaller sizes")
    args = parser.parse_args(argv)
    rng = np.random.default_rng(0)
    sizes = [10**5, 10**6] if args.quick else [10**5, 10**6, 10**7]
    print("| game | edges | vertices | build s | attractor s | Medges/s | bytes/edge | naive s | speed-up |")
    print("|---|---|---|---|---|---|---|---|---|")
    for kind, maker in (("random", random_game), ("grid", grid_game)):
        for size in sizes:
            owner, src, dst = maker(size, rng)

            def build():
                game = GameGraph.from_edges(owner, src, dst)
                game.reverse  # noqa: B018 - part of the build
                return game

            t_build, game = median_time(build, args.repeat)
            target = np.zeros(game.n_vertices, dtype=bool)
            target[rng.integers(0, game.n_vertices, size=max(1, game.n_vertices // 1000))] = True
            t_attr, attr = median_time(lambda: attractor(game, target, 0), args.repeat)
            bytes_per_edge = game.nbytes / game.n_edges
            if game.n_edges <= 10**6:
                t_naive, region = median_time(lambda: naive_attractor(game, target, 0), 1)
                assert (region == attr.region).all(), "naive and vectorised attractors disagree"
                naive, ratio = f"{t_naive:.2f}", f"{t_naive / t_attr:.0f}x"
            else:
                naive, ratio = "skipped (> 10^6 edges)", "-"
            print(f"| {kind} | {game.n_edges:,} | {game.n_vertices:,} | {t_build:.3f} | {t_attr:.4f} | "
                  f"{game.n_edges / t_attr / 1e6:.1f} | {bytes_per_edge:.1f} | {naive} | {ratio} |")
    print()
    print("| parity game | vertices | edges | priorities | Zielonka s |")
    print("|---|---|---|---|---|")
    for n in (10**4, 10**5):
        # no dead ends here, so Zielonka works on the whole game
        degree = rng.integers(1, 6, size=n)
        src = np.repeat(np.arange(n), degree)
        game = GameGraph.from_edges(rng.integers(0, 2, size=n), src, rng.integers(0, n, size=src.shape[0]))
        for n_prio in (10, n // 10):
            prio = rng.integers(0, n_prio, size=game.n_vertices)
            t, _ = median_time(lambda: solve_parity(game, prio), args.repeat)
            print(f"| random | {game.n_vertices:,} | {game.n_edges:,} | {n_prio:,} | {t:.3f} |")
    print()
    pgsolver_table(rng, args.repeat, line_reader=not args.quick)
    return 0


def write_pgsolver_file(path: Path, owner, src, dst, priority, labels: bool) -> None:
    """Write a PGSolver file fast (numpy formatting by rows), for the read benchmark."""
    game = GameGraph.from_edges(owner, src, dst)
    lines = ["parity %d;" % (game.n_vertices - 1)]
    succ = np.split(game.indices, game.indptr[1:-1])
    for v, row in enumerate(succ):
        text = ",".join(map(str, row.tolist()))
        label = f' "{v}"' if labels else ""
        lines.append(f"{v} {priority[v]} {game.owner[v]} {text}{label};")
    path.write_text("\n".join(lines) + "\n")


def pgsolver_table(rng: np.random.Generator, repeat: int, line_reader: bool) -> None:
    print("| PGSolver file | vertices | edges | MB | vectorised read s | line reader s | speed-up | Oink parse s | ratio to Oink |")
    print("|---|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as folder:
        n = 10**6  # out-degree uniform in 1..6: no dead ends (the format needs a successor per line)
        src = np.repeat(np.arange(n), rng.integers(1, 7, size=n))
        owner, dst = rng.integers(0, 2, size=n), rng.integers(0, n, size=src.shape[0])
        cases = [("random", owner, src, dst, rng.integers(0, 1001, size=n), False)]
        owner, src, dst = grid_game(int(7.6e6), rng)
        prio = rng.integers(0, 2, size=owner.shape[0])
        cases.append(("reach-avoid", owner, src, dst, prio, False))  # about the size of Oink's 77 MB file
        cases.append(("reach-avoid, every line labelled", owner, src, dst, prio, True))
        for name, owner, src, dst, prio, labels in cases:
            path = Path(folder) / f"{name}.pg"
            write_pgsolver_file(path, owner, src, dst, prio, labels)
            t_fast, (game, _) = median_time(lambda: read_pgsolver(path), repeat)
            if line_reader:
                text = path.read_text()
                t_line, _ = median_time(lambda: _assemble(_scan_lines(text, str(path), False), str(path)), 1)
                line, ratio = f"{t_line:.2f}", f"{t_line / t_fast:.0f}x"
            else:
                line, ratio = "skipped (--quick)", "-"
            lo, hi = OINK_PARSE[name.split(",")[0]]
            print(f"| {name} | {game.n_vertices:,} | {game.n_edges:,} | {path.stat().st_size / 1e6:.0f} | "
                  f"{t_fast:.2f} | {line} | {ratio} | {lo}-{hi} | {t_fast / hi:.1f}-{t_fast / lo:.1f}x |")


if __name__ == "__main__":
    raise SystemExit(main())

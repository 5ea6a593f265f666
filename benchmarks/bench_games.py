"""Game construction and solving; wavefront vs game strategy.  Prints tables.

    python benchmarks/bench_games.py [--repeat 3] [--quick] [--seeds 100]

1. The pursuit game of shared/BENCHMARKS.md section 1 (``pursuit.py``
   beside this script), 4-connected, both methods of
   ``abstraction.solve_product_game``: ``bitset`` (bitsets and shifts, no
   edges stored; its time is the whole call) and ``explicit`` (the product
   builder's CSR game + ``solvers.solve_reachability``): vertices, edges, build and
   solve seconds and the verdict, 10x10 up to 100x80, layouts 1door and
   2door (and free at 50 x 40).
2. paper-2d scenarios: one 1-cell mover roaming all free space, the two
   movers of case 4, case 1 and 2a with count 2, case 2b with a small
   budget.
3. Case 4 on paper-2d and on a doorway world: success rate, mean steps and
   mean planning time per replan over --seeds seeds, wavefront replanner
   vs the game strategy (which falls back to the wavefront outside its
   winning region).
"""

from __future__ import annotations

import argparse
import statistics


from abstraction import GameTooLargeError
from cases import build_case_spec, build_world, get_world, paper_case
from pursuit import solve_pursuit
from otg_games import run_on_the_go
from otg_games.verdicts.game_planner import GamePlanner
from otg_games.verdicts.verdict import solve_case


def pursuit_table(repeat: int, quick: bool) -> None:
    sizes = [(10, 10), (20, 20), (30, 30), (50, 40)] + ([] if quick else [(100, 80)])
    print("| pursuit | layout | method | vertices | edges | build s | solve s | total s (median) | winnable |")
    print("|---|---|---|---|---|---|---|---|---|")
    runs = [(n, m, lay, "axis") for n, m in sizes for lay in ("1door", "2door")] + [
        (50, 40, "free", "axis"), (50, 40, "clutter", "axis"), (50, 40, "1door", "full"), (50, 40, "2door", "full")]
    for n, m, layout, conn in runs:
        for method in ("bitset", "explicit"):
            reps = repeat if n * m <= 2000 else 1
            try:
                results = [solve_pursuit(n, m, layout, method, conn) for _ in range(reps)]
            except GameTooLargeError as exc:
                print(f"| {n} x {m} | {layout} | {method} | - | - | - | - | - | refused: {exc} |")
                continue
            r = results[0]
            b = statistics.median(x.build_seconds for x in results)
            s_ = statistics.median(x.solve_seconds for x in results)
            tot = statistics.median(x.seconds for x in results)
            edges = f"{r.edges:,}" if r.edges is not None else "not stored"
            name = layout if conn == "axis" else f"{layout}, 8-connected"
            print(f"| {n} x {m} | {name} | {method} | {r.vertices:,} | {edges} | {b:.3f} | {s_:.3f} | {tot:.3f} | "
                  f"{r.winnable} |")


def scenario_table() -> None:
    w = get_world("paper-2d")
    one_cell = [{"box": [[4.0, 4.4], [1.2, 1.6]], "region": [[0, 10], [0, 8]]}]
    rows = [
        ("one 1-cell mover roaming X", build_case_spec(w, "4", movers=one_cell)),
        ("case 4: the paper's two movers", paper_case("4", w)),
        ("case 1, count 2", paper_case("1", w, count=2)),
        ("case 2a, count 2", paper_case("2a", w, count=2)),
        ("case 2b, count 1, max_total 2", paper_case("2b", w, count=1, max_total=2)),
        ("case 1, count 3 (the paper's)", paper_case("1", w)),
    ]
    print("| paper-2d scenario | env states | vertices | edges | build s | solve s | winnable | worst-case steps |")
    print("|---|---|---|---|---|---|---|---|")
    for name, spec in rows:
        v = solve_case(w, spec)
        print(f"| {name} | {v.encoding.env.n_states:,} | {v.vertices:,} | {v.edges:,} | {v.build_seconds:.3f} | "
              f"{v.solve_seconds:.3f} | {v.winnable} | {v.worst_case_steps if v.winnable else '-'} |")


def doorway_world():
    return build_world([[0, 4], [0, 2.4]], 0.2, [0.2, 0.2], [3.8, 0.2],
                       [[[1.6, 2.0], [0.0, 0.8]], [[1.6, 2.0], [2.0, 2.4]]], name="doorway-3")


def comparison_table(n_seeds: int) -> None:
    w2 = get_world("paper-2d")
    door = doorway_world()
    door_spec = build_case_spec(door, "4", period=3, movers=[
        {"box": [[2.0, 2.4], [1.2, 1.6]], "region": [[1.2, 2.8], [0.0, 2.4]], "step": [0.4, 0.4]}])
    print(f"| world, case 4 | planner | winnable from start | success / {n_seeds} | mean steps | "
          "mean planning ms / replan | strategy periods / fallbacks |")
    print("|---|---|---|---|---|---|---|")
    for world, spec in ((w2, paper_case("4", w2)), (door, door_spec)):
        game = GamePlanner.for_case(world, spec)
        for name in ("wavefront", "game"):
            planner = game if name == "game" else "wavefront"
            traces = [run_on_the_go(world, spec, planner, seed=s) for s in range(n_seeds)]
            ok = [t for t in traces if t.outcome.value == "reached"]
            steps = statistics.mean(t.steps for t in ok) if ok else float("nan")
            ms = 1e3 * statistics.mean(t.planning_seconds / max(1, t.replans) for t in traces)
            extra = f"{game.strategy_periods} / {game.fallbacks}" if name == "game" else "-"
            print(f"| {world.name} | {name} | {game.verdict.winnable} | {len(ok)} | {steps:.1f} | {ms:.3f} | {extra} |")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--seeds", type=int, default=100)
    args = parser.parse_args(argv)
    pursuit_table(args.repeat, args.quick)
    print()
    scenario_table()
    print()
    comparison_table(args.seeds)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

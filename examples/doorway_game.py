"""End to end: is a doorway world winnable, and what happens when it is not?

    python examples/doorway_game.py [OUT_DIR]      (default: a temporary folder)

1. Load a TOML scenario (a two-cell doorway where case 2a draws obstacles
   every 2 agent steps), solve its game with count = 1 and count = 2.
2. Winnable: run the on-the-go loop with the winning strategy over 20 seeds
   and check it always arrives within the proven worst case.
3. Not winnable: find the counterexample blockage, replay it under the real
   case rules, and save it as a trace and a GIF.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

from cases import resolve_scenario
from otg_games import GamePlanner, find_counterexample, run_on_the_go, solve_case

HERE = Path(__file__).resolve().parent
SCENARIO = HERE.parent / "tests" / "data" / "doorway-2a.toml"


def main(out: Path) -> int:
    out.mkdir(parents=True, exist_ok=True)
    for count in (1, 2):
        world, spec = resolve_scenario(str(SCENARIO), None, count=count)
        verdict = solve_case(world, spec, verify=True)
        print(f"count = {count}: {'winnable' if verdict.winnable else 'not winnable'} "
              f"({verdict.vertices:,} vertices, {verdict.edges:,} edges, "
              f"{verdict.build_seconds + verdict.solve_seconds:.3f} s)")
        if verdict.winnable:
            planner = GamePlanner(verdict=verdict)
            steps = [run_on_the_go(world, spec, planner, seed=s).steps for s in range(20)]
            assert max(steps) <= verdict.worst_case_steps
            print(f"  the strategy arrived in {min(steps)}-{max(steps)} moves over 20 seeds "
                  f"(proven worst case {verdict.worst_case_steps})")
        else:
            cx = find_counterexample(world, spec)
            print("  " + cx.describe())
            cx.trace.to_json(out / "blockage.json")
            from otg_games import plotting

            plotting.save_gif(cx.trace, world, out / "blockage.gif")
            print(f"  wrote {out / 'blockage.json'} and {out / 'blockage.gif'}")
    return 0


if __name__ == "__main__":
    if len(sys.argv) > 1:
        raise SystemExit(main(Path(sys.argv[1])))
    with tempfile.TemporaryDirectory() as tmp:  # never into the current folder
        raise SystemExit(main(Path(tmp)))

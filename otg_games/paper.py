"""``otg paper``: regenerate every figure of the paper's experiments from seeded runs.

Figures (all PNG unless said), listed with captions in ``index.html`` and
``README.md`` inside the output folder:

* the setup: paper-2d, paper-3d-a, paper-3d-b;
* 2D runs (strips of evenly spaced frames): static, cases 1, 2a, 2b, 3, 4,
  and a GIF of case 4 (one frame per step);
* the case-1 comparison: one big static obstacle filling R versus random
  small obstacles appearing in R;
* 3D runs: cases 1 and 4 on both 3D worlds, without kinodynamics, and with
  the drone model when it is available (motion + control inputs);
* the game view: worst-case steps (attractor rank) over paper-2d for case 1,
  and the counterexample blockage of case 2a (count 1) as a GIF.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Callable


from cases import build_world, get_case_kind, get_world, paper_case
from otg_games import plotting
from otg_games.drone.agent import DroneAgent
from otg_games.drone.route import flight_time_lower_bound
from otg_games.progress import start_progress
from otg_games.loop import run_on_the_go
from otg_games.outputs import atomic_text
from otg_games.trace import Trace

__all__ = ["make_paper_figures", "PAPER_CASES"]

#: The paper's experiments, in its order.
PAPER_CASES: tuple[str, ...] = ("static", "1", "2a", "2b", "3", "4")

#: Settings of the figures whose runs, with the paper's own settings and seeds
#: 0-4, show no repair at all (the obstacles never touch the path): the first
#: seed, in order, whose run repairs (and, for paper-3d-a's case 1, where 3 of
#: its 1,250 region cells never met the path, 30 cells per change).  Each
#: caption states the settings it ran with; tests check every one repairs.
#: ``otg paper --seed`` / ``--count`` replace them for every figure.
VISIBLE_SETTINGS: dict[tuple[str, str], dict[str, int]] = {
    ("paper-2d", "1"): {"seed": 8},      # the case-1 comparison's on-the-go panel
    ("paper-3d-a", "1"): {"seed": 3, "count": 30},
    ("paper-3d-a", "4"): {"seed": 39},
    ("paper-3d-b", "1"): {"seed": 1},
    ("paper-3d-b", "4"): {"seed": 6},
}

#: The case-1 comparison's static obstacle: R as one box, less a one-cell
#: passage along its right side (all of R closes paper-2d's corridor, so
#: there would be no path to compare).
COMPARISON_OBSTACLE = [[2.8, 4.4], [3.2, 6.4]]


def _write_index(out: Path, entries: list[tuple[str, str]]) -> None:
    rows = "\n".join(
        f'<figure><img src="{name}" style="max-width: 100%"><figcaption>{caption}</figcaption></figure>'
        for name, caption in entries)
    atomic_text(out / "index.html",
        "<!doctype html><meta charset='utf-8'><title>otg-games: the paper's figures</title>\n"
        "<h1>otg-games: the paper's figures</h1>\n" + rows + "\n")
    md = ["# otg-games: the paper's figures", ""]
    for name, caption in entries:
        md += [f"## {name}", "", caption, "", f"![{name}]({name})", ""]
    atomic_text(out / "README.md", "\n".join(md))


def _setup_trace(world) -> Trace:
    return run_on_the_go(world, paper_case("static", world), max_steps=1)


def make_paper_figures(out: str | Path, *, seed: int | None = None, progress: Callable[[str], None] | None = None,
                       kinodynamic: bool = True, period: int | None = None, schedule: str | None = None,
                       count: int | None = None) -> list[Path]:
    """Write every figure into ``out`` and return their paths.

    Parameters
    ----------
    out : path-like
        The folder (made when missing).
    seed : int, optional
        Seed of every run.  Default: 0, except the runs of
        :data:`VISIBLE_SETTINGS` (chosen so that their repair shows).
    progress : callable, optional
        Gets one line per figure (the CLI prints them).
    kinodynamic : bool
        Also fly the drone in the 3D figures.
    period, schedule, count : optional
        Passed to every simulated case (None: the paper's values); the
        game figures keep their own small counts, which their captions say.

    Returns
    -------
    list of Path
    """
    overrides = {"period": period, "schedule": schedule, "count": count}

    def case(kind: str, world):
        settings = {} if count is not None else {k: v for k, v in VISIBLE_SETTINGS.get((world.name, kind), {}).items()
                                                  if k != "seed"}
        settings.update({k: v for k, v in overrides.items() if v is not None})
        if "count" not in get_case_kind(kind).parameters:
            settings.pop("count", None)
        return paper_case(kind, world, **settings)

    def seed_of(world, kind: str) -> int:
        if seed is not None:
            return seed
        return VISIBLE_SETTINGS.get((world.name, kind), {}).get("seed", 0)

    def settings_text(world, kind: str) -> str:
        spec = case(kind, world)
        count_text = f", {spec.count} cells per change" if "count" in get_case_kind(kind).parameters else ""
        return f"seed {seed_of(world, kind)}{count_text}"

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    say = progress or (lambda line: None)
    entries: list[tuple[str, str]] = []
    written: list[Path] = []
    started = time.perf_counter()

    # 3 setups, 6 2D strips, a GIF, the comparison, 4 3D strips (+ 4 drone figures), a heat map, a GIF
    bar = start_progress(21 if kinodynamic else 17, "paper figures")

    def emit(name: str, caption: str, make: Callable[[Path], object]) -> None:
        t0 = time.perf_counter()
        path = out / name
        make(path)
        entries.append((name, caption))
        written.append(path)
        _write_index(out, entries)  # an interrupted run keeps an index of every finished figure
        bar.update(1)
        say(f"[{len(written):2d}] {name:<34} {time.perf_counter() - t0:5.1f} s  {caption}")

    w2 = get_world("paper-2d")
    for name in ("paper-2d", "paper-3d-a", "paper-3d-b"):
        world = get_world(name)
        emit(f"setup-{name}.png", f"The setup of {name}: static obstacles (red), start (purple), goal (green).",
             lambda p, world=world: plotting.save_frame(_setup_trace(world), world, p, step=0, show_plan=False))
    traces = {}
    for kind in PAPER_CASES:
        trace = run_on_the_go(w2, case(kind, w2), seed=seed or 0)
        traces[kind] = trace
        rules = get_case_kind(kind).title
        emit(f"2d-{get_case_kind(kind).slug}.png",
             f"paper-2d, {rules}, wavefront replanned every period (seed {seed or 0}): {trace.outcome.value} "
             f"after {trace.steps} steps, {trace.replans} replans, {trace.path_length:.2f} m.",
             lambda p, trace=trace, region=case(kind, w2).region: plotting.save_strip(trace, w2, p, n_frames=4,
                                                                                      region=region))
    emit("2d-case-4.gif", "paper-2d, case 4 (two adversarially moving obstacles), one frame per step.",
         lambda p: plotting.save_gif(traces["4"], w2, p, every=1, fps=8))

    # case-1 comparison, in the order of the paper's caption: on the go (small obstacles appear in R; the
    # robot repairs its path) on the left, the obstacle known in advance (a static box over R) on the right
    big = build_world(w2.grid.bounds, w2.grid.h, w2.start, w2.goal, list(w2.obstacles) + [COMPARISON_OBSTACLE],
                      name="paper-2d + R as a static obstacle", **w2.rules)
    static_run = run_on_the_go(big, case("static", big), seed=0)
    on_the_go = run_on_the_go(w2, case("1", w2), seed=seed_of(w2, "1"))

    def comparison(p: Path) -> None:
        fig = plotting.new_figure(12, 4.8)
        plotting.plot_frame(on_the_go, w2, ax=fig.add_subplot(1, 2, 1))
        plotting.plot_frame(static_run, big, ax=fig.add_subplot(1, 2, 2))
        plotting.save_figure(fig, p)

    emit("2d-case-1-comparison.png",
         f"Case 1 comparison. Left: on the go, {case('1', w2).count} cells of R appear after the first period and "
         f"the robot repairs its path ({settings_text(w2, '1')}): {on_the_go.outcome.value} after "
         f"{on_the_go.steps} steps, {on_the_go.path_length:.2f} m. Right: R as one static obstacle known in advance "
         f"(less a one-cell passage on its right, since all of R closes the corridor): the path goes around it, "
         f"{static_run.steps} steps, {static_run.path_length:.2f} m.", comparison)

    for name in ("paper-3d-a", "paper-3d-b"):
        world = get_world(name)
        for kind in ("1", "4"):
            spec, run_seed = case(kind, world), seed_of(world, kind)
            trace = run_on_the_go(world, spec, seed=run_seed)
            emit(f"3d-{name[-1]}-case-{kind}.png",
                 f"{name}, case {kind}, no kinodynamics ({settings_text(world, kind)}): {trace.outcome.value} after "
                 f"{trace.steps} steps, {trace.replans} replans, {trace.path_length:.2f} m; dashed grey: the first "
                 "plan (where the path leaves it, the robot repaired its path around the obstacles that appeared).",
                 lambda p, trace=trace, world=world: plotting.save_strip(trace, world, p, n_frames=3))
            if kinodynamic:
                kt = run_on_the_go(world, spec, DroneAgent(mode="paper"), seed=run_seed)  # Algorithm 1 as printed
                bound = flight_time_lower_bound(world.grid, world.static_blocked, world.start_cell, world.goal_cell)
                emit(f"3d-{name[-1]}-case-{kind}-kinodynamic.png",
                     f"{name}, case {kind}, with the drone's kinodynamics, planned as the paper's Algorithm 1 (the "
                     f"wavefront over the drone-feasible moves anew every period; {settings_text(world, kind)}): "
                     f"{kt.outcome.value} after {len(kt.flight.inputs)} control intervals "
                     f"({len(kt.flight.inputs) * kt.flight.tau:.1f} s of flight; no flight can beat "
                     f"{bound:.1f} s, the sound lower bound of otg_games.drone.route.flight_time_lower_bound); "
                     "the progression in three frames (top, the path drawn in depth order behind the walls) and "
                     "the inputs (below).",
                     lambda p, kt=kt, world=world: plotting.save_figure(plotting.plot_kinodynamic(kt, world)["fig"], p))

    from otg_games.verdicts.counterexample import find_counterexample
    from otg_games.verdicts.verdict import solve_case

    verdict = solve_case(w2, paper_case("1", w2, count=2), method="face-product")  # the heat map needs every cell

    def heat(p: Path) -> None:
        fig = plotting.new_figure(7, 4.8)
        plotting.plot_heatmap(verdict, ax=fig.add_subplot(1, 1, 1))
        plotting.save_figure(fig, p)

    emit("game-case-1-heatmap.png", f"The game of case 1 (count 2): worst-case agent moves to the goal from each "
         f"cell before the change (the minimax number of moves); winnable from the start in {verdict.worst_case_steps} moves.",
         heat)
    # under the run's own schedule and period where there is a counterexample; else the constant period's, said so
    asked = {k: v for k, v in (("period", period), ("schedule", schedule)) if v is not None}
    cx = find_counterexample(w2, paper_case("2a", w2, count=1, **asked), seed=seed or 0)
    note = ""
    if cx is None:
        cx = find_counterexample(w2, paper_case("2a", w2, count=1), seed=seed or 0)
        note = (f" (drawn under the constant period T = 1: under the settings of this run, "
                f"{', '.join(f'{k} = {v}' for k, v in asked.items())}, the robot always wins, so there is no "
                "counterexample to draw)")
    emit("game-case-2a-counterexample.gif",
         f"Counterexample blockage, case 2a with one obstacle per period{note}: " + cx.describe(),
         lambda p: plotting.save_gif(cx.trace, w2, p, every=1, fps=4))
    bar.close()
    _write_index(out, entries)
    say(f"wrote {len(written)} figures and index.html / README.md to {out}/ in "
        f"{time.perf_counter() - started:.1f} s")
    return written

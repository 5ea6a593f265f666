"""The ``otg`` command line: subcommands that parse arguments and delegate.

Exit codes: 0 success, 1 the task failed (not reached, not winnable,
blocked), 2 usage or input error (one line on stderr, no traceback).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import warnings
import tempfile
from pathlib import Path
from typing import Sequence

from abstraction import InputError
from otg_games.outputs import OutputError, atomic_text
from solvers import SolverError

__all__ = ["main"]

EXIT_OK, EXIT_FAILED, EXIT_USAGE = 0, 1, 2


EPILOG = "exit codes: 0 success, 1 the task failed (not reached, not winnable, blocked), 2 usage or input error"


class _UsageError(InputError):
    """A command-line usage error; the message carries the subcommand's name."""


class _Parser(argparse.ArgumentParser):
    """argparse that reports usage errors as one line and exit code 2."""

    def __init__(self, *args, **kwargs) -> None:
        kwargs.setdefault("formatter_class", argparse.RawDescriptionHelpFormatter)
        kwargs.setdefault("epilog", EPILOG)
        super().__init__(*args, **kwargs)

    def error(self, message: str) -> None:  # type: ignore[override]
        raise _UsageError(f"{self.prog}: {message}")


def _gib(text: str) -> float:
    """An argparse type: a positive, finite number of GiB."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--max-gib must be a number, got {text!r}") from None
    if not math.isfinite(value) or value <= 0:
        raise argparse.ArgumentTypeError(f"--max-gib must be positive and finite, got {text!r}")
    return value


def _count(n: int, noun: str) -> str:
    """"1 move", "2 moves"."""
    return f"{n:,} {noun}" + ("" if n == 1 else "s")


def _check_output(path: Path | None, what: str, suffixes: tuple[str, ...] | None = None, folder: bool = False,
                  force: bool = False, names: Sequence[str] = ()) -> None:
    """Refuse an output path before any work: a wrong format, a folder where a file goes, an unwritable place,
    an existing file (or, for a folder, an existing one of ``names``) without ``--force``."""
    if path is None:
        return
    if suffixes is not None and path.suffix.lower() not in suffixes:
        raise InputError(f"{what} {path}: unsupported format {path.suffix or '(none)'}; use one of "
                         f"{', '.join(suffixes)}")
    if not force:
        if not folder and path.is_file():
            raise OutputError(f"{what} {path} exists; pass --force to replace it")
        clash = [n for n in names if (path / n).exists()] if folder else []
        if clash:
            raise OutputError(f"{what} {path} already holds {clash[0]}" + (f" and {len(clash) - 1} more of its outputs"
                              if len(clash) > 1 else "") + "; pass --force to replace them, or choose another folder")
    if folder:
        if path.exists() and not path.is_dir():
            raise InputError(f"{what} {path} exists and is not a folder")
        target = path
    else:
        if path.is_dir():
            raise InputError(f"{what} {path} is a folder; give a file name")
        target = path.parent
    existing = target
    while not existing.exists():
        existing = existing.parent
    try:  # a probe file, removed at once (root passes os.access everywhere, even in /proc)
        if not existing.is_dir():
            raise NotADirectoryError(existing)
        with tempfile.TemporaryFile(dir=existing):
            pass
    except OSError:
        raise InputError(f"{what} {path}: cannot write into {existing}") from None


def _image_suffixes() -> tuple[str, ...]:
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    return tuple("." + k for k in FigureCanvasAgg.get_supported_filetypes())


def _seconds(text: str) -> float:
    """A positive, finite number of seconds."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of seconds, got {text!r}") from None
    if not (0 < value < float("inf")):
        raise argparse.ArgumentTypeError(f"expected a positive, finite number of seconds, got {text!r}")
    return value


def _whole(minimum: int, what: str):
    """An argparse type: a whole number of at least ``minimum``."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{what} must be a whole number, got {text!r}") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"{what} must be at least {minimum}, got {value}")
        return value

    return parse


_seed = _whole(0, "--seed")
_positive = _whole(1, "expected a positive whole number; the value")


def _add_scenario_args(p: argparse.ArgumentParser, *, uses_seed: bool = True) -> None:
    from cases import case_kind_names

    p.add_argument("world", metavar="WORLD_OR_TOML", help="a built-in world (otg worlds) or a TOML scenario file")
    p.add_argument("--case", choices=case_kind_names(), default=None,
                   help="the case kind (default: the file's, or static)")
    p.add_argument("--seed", type=_seed, default=0,
                   help="seed of the environment's randomness (default: 0)" if uses_seed else
                   "accepted and echoed only: the verdict holds against every environment play (default: 0)")
    p.add_argument("--period", type=_positive, default=None,
                   help="T, agent steps between changes (default: the file's, or 1)")
    p.add_argument("--schedule", choices=("constant", "paper"), default=None,
                   help="constant: T fixed; paper: T <- T * i, Algorithm 1 as printed (default: the file's, or "
                        "constant)")
    p.add_argument("--count", type=_positive, default=None,
                   help="cases 1-3: cells per change (default: the file's, or 3, our choice: the paper gives none)")
    p.add_argument("--max-total", type=_positive, default=None,
                   help="cases 2b, 3: cap on accumulated cells (default: the file's, or 12, our choice)")
    p.add_argument("--corner-cutting", action="store_true", default=None,
                   help="the paper-literal move rule: a diagonal needs only its destination free (default: the "
                        "file's corner_cutting, or off: every cell a diagonal sweeps must be free)")
    p.add_argument("--obstacle-rule", choices=("overlap", "touch"), default=None,
                   help="when an obstacle blocks a cell: overlap (positive length on every axis) or touch (the "
                        "paper's IsObstacle: touching blocks) (default: the file's obstacle_rule, or overlap)")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of a summary line")


def _add_mission_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--mission", type=Path, default=None, metavar="TOML",
                   help="a file with a [mission] table: solve or play that mission instead of the scenario's own "
                        "[mission] (docs/scenarios.md) (default: the scenario's, or reach the goal)")


def _refuse_mission_table(world_or_toml: str, command: str) -> None:
    """A [mission] where the command only reaches the goal would be ignored silently: refuse it."""
    scenario = _scenario_file(world_or_toml)
    if scenario is not None and scenario.mission_table is not None:
        raise InputError(f"{world_or_toml}: the [mission] table is read by otg solve, simulate and counterexample; "
                         f"otg {command} measures reaching the goal (remove the table, or use a copy of the file)")


def _mission(args: argparse.Namespace, world, spec):
    """The mission of this run: --mission FILE, else the scenario's [mission], else None (reach the goal)."""
    from cases.scenario import load_mission, scenario_mission

    if getattr(args, "mission", None) is not None:
        return load_mission(args.mission, world, spec)
    return scenario_mission(args.world, world, spec)


def _mission_line(result, world_name: str, kind: str) -> str:
    out = result.summary()
    head = {True: "realizable", False: "NOT realizable", None: f"UNKNOWN ({out['reason']})"}[out["realizable"]]
    if not out["product_vertices"]:  # decided without a product: the registry's methods, or the kind's own
        how = f"{out['route'] or 'not solved'}, {out['seconds']:.3f} s"
    else:
        how = (f"{out['product_vertices']:,} product vertices over {out['explored_vertices']:,} game vertices, "
               f"{out['monitor_states']:,} monitor states; {out['route']}, {out['seconds']:.3f} s")
    return f"{world_name} case {kind}, mission {out.get('mission', '')}: {head} ({how})"


def _scenario_file(world_or_toml: str):
    """The scenario file as read (:class:`cases.Scenario`), or None for a built-in world or no such file."""
    from cases import WORLDS, load_scenario

    if world_or_toml in WORLDS or not Path(world_or_toml).is_file():
        return None
    return load_scenario(world_or_toml)


def _drone_table(world_or_toml: str) -> dict | None:
    """The scenario file's ``[drone]`` table, or None (built-in worlds have none)."""
    scenario = _scenario_file(world_or_toml)
    return None if scenario is None else scenario.drone


def _refuse_drone_table(world_or_toml: str, command: str) -> None:
    """A [drone] table where no drone flies would be ignored silently: refuse it."""
    if _drone_table(world_or_toml) is not None:
        raise InputError(f"{world_or_toml}: the [drone] table is read only by otg simulate --kinodynamic; "
                         f"otg {command} does not fly the drone (remove the table, or use a copy of the file)")


def _scenario(args: argparse.Namespace):
    from cases import resolve_scenario

    if not getattr(args, "kinodynamic", False):
        _refuse_drone_table(args.world, args.command)
    if args.command not in ("solve", "simulate", "counterexample"):
        _refuse_mission_table(args.world, args.command)
    return resolve_scenario(args.world, args.case, period=args.period, schedule=args.schedule,
                            count=args.count, max_total=args.max_total, corner_cutting=args.corner_cutting,
                            obstacle_rule=args.obstacle_rule)


def _build_parser() -> argparse.ArgumentParser:
    from otg_games import __version__

    parser = _Parser(prog="otg", description="On-the-go path planning and repair, built on two-player games.")
    parser.add_argument("--version", action="version", version=f"otg-games {__version__}")
    sub = parser.add_subparsers(dest="command", parser_class=_Parser, metavar="COMMAND")
    sub.required = True

    p = sub.add_parser("simulate", help="run the on-the-go loop (Algorithm 1) once")
    _add_scenario_args(p)
    p.add_argument("--planner", choices=("wavefront", "astar", "game"), default=None,
                   help="the paper's wavefront, A* (octile), or the game's winning strategy (default: wavefront); "
                        "a run with a mission is played by the game's strategy, its only planner")
    p.add_argument("--max-steps", type=_positive, default=2000,
                   help="step budget; an infinite mission runs for exactly this many steps (default: 2000)")
    _add_mission_args(p)
    p.add_argument("--environment", choices=("random", "adversary"), default=None,
                   help="with a mission: the kind's random simulator and random inputs, or an adversary that takes, "
                        "at every change and input, the legal move worst for the robot's next guarantee (a fifth of "
                        "its moves at random, so liveness assumptions hold) (default: random)")
    p.add_argument("--trace", type=Path, default=None, metavar="FILE", help="write the trace as JSON")
    p.add_argument("--plot", type=Path, default=None, metavar="PNG", help="draw the final frame")
    p.add_argument("--gif", type=Path, default=None, metavar="GIF", help="animate the run")
    p.add_argument("--gif-every", type=_whole(1, "--gif-every"), default=1, metavar="N",
                   help="one GIF frame per N steps, and the last (default: 1)")
    p.add_argument("--force", action="store_true", help="replace outputs that exist (each is still written beside and renamed into place when complete)")
    p.add_argument("--kinodynamic", action="store_true", help="fly the paper's drone model (3D worlds)")
    p.add_argument("--drone-mode", choices=("fast", "paper"), default=None,
                   help="with --kinodynamic: fast (a fastest route over the drone's moves, kept while it holds; "
                        "default) or paper (Algorithm 1 as printed: the wavefront over the drone-feasible moves run "
                        "anew every period)")
    p.add_argument("--drone-controller", choices=("tracking", "synthesized"), default=None,
                   help="with --kinodynamic: the path tracker (default), or a controller synthesized on the drone's "
                        "manoeuvre abstraction, guaranteed to the goal region where the start is in its winning "
                        "domain (the tracker flies the rest)")
    p.add_argument("--max-gib", type=_gib, default=None,
                   help="memory ceiling in GiB of one replan and, with --planner game, of the game (with "
                        "--drone-controller synthesized, of the drone's abstraction); checked before the run "
                        "(default: 4)")

    p = sub.add_parser("demo", help="static and cases 1-4 on paper-2d and paper-3d-a, as a table")
    p.add_argument("--seed", type=_seed, default=0, help="seed of every run (default: 0)")
    p.add_argument("--out", type=Path, default=None, metavar="DIR",
                   help="also write a picture of every run into DIR (default: no pictures)")
    p.add_argument("--force", action="store_true", help="replace outputs that exist (each is still written beside and renamed into place when complete)")
    p.add_argument("--json", action="store_true", help="print the table as one JSON list")

    p = sub.add_parser("worlds", help="list the built-in worlds")
    p.add_argument("--json", action="store_true", help="print one JSON list")

    p = sub.add_parser("solve", help="can the robot always reach the goal? (the case's game, decided)",
                       description="Decide the case with the case kind's solving methods, tried in order (otg "
                                   "methods lists them). --json prints winnable (true, false, or null for "
                                   "unknown), verdict ('winnable', 'not winnable', 'unknown'), exact (proven either "
                                   "way), steps_lower and steps_upper (bounds of the minimax number of agent moves "
                                   "under the simulator's rule), worst_case_steps (steps_upper: what the game "
                                   "planner's strategy guarantees), steps_exact (the bounds meet), method, reason, "
                                   "tried (what the methods before it said), the game's size, times, peak_mib, and "
                                   "winning_start_cells (face products: free cells the robot would win from).")
    _add_scenario_args(p, uses_seed=False)
    _add_mission_args(p)
    p.add_argument("--max-gib", type=_gib, default=None, help="memory ceiling for the game in GiB (default: 4)")
    p.add_argument("--method", default="auto", metavar="NAME",
                   help="auto (the case kind's methods in order), or one method the kind lists (otg methods); "
                        "a method that cannot decide this case is refused (default: auto)")
    p.add_argument("--max-work", type=_whole(1, "--max-work"), default=None, metavar="N",
                   help="work budget of each method: vertices, placements, ... (counted, so the same verdict on "
                        "every machine; default: 20,000,000)")
    p.add_argument("--time-limit", type=_seconds, default=None, metavar="S",
                   help="seconds each method may take, only if asked (the verdict may then depend on the machine's "
                        "load, and says so; default: none)")
    p.add_argument("--export", type=Path, default=None, metavar="PG",
                   help="write the product game as a PGSolver parity game (reachability: target priority 2, "
                        "the rest 1) and both strategies to PG.sol; needs --method face-product")
    p.add_argument("--force", action="store_true", help="replace outputs that exist (each is still written beside and renamed into place when complete)")

    p = sub.add_parser("methods", help="the solving methods of every case kind, in the order each kind tries them",
                       description="Every registered solving method: its name, what it proves (verdicts; steps "
                                   "exact, or bounds), a line on how, and the case kinds that list it, in order.")
    p.add_argument("--json", action="store_true", help="print one JSON object")

    p = sub.add_parser("counterexample", help="when not winnable: the environment's blocking strategy, played")
    _add_scenario_args(p)
    _add_mission_args(p)
    p.add_argument("--out", type=Path, default=None, metavar="FILE", help="write the play as a trace (JSON)")
    p.add_argument("--gif", type=Path, default=None, metavar="GIF", help="animate the blockage")
    p.add_argument("--gif-every", type=_whole(1, "--gif-every"), default=1, metavar="N",
                   help="one GIF frame per N steps, and the last (default: 1)")
    p.add_argument("--force", action="store_true", help="replace outputs that exist (each is still written beside and renamed into place when complete)")
    p.add_argument("--max-gib", type=_gib, default=None, help="memory ceiling for the game in GiB (default: 4)")

    p = sub.add_parser("plot", help="re-draw a saved trace (otg simulate --trace, otg counterexample --out)")
    p.add_argument("trace", type=Path, metavar="TRACE_JSON", help="a trace written by --trace or --out")
    p.add_argument("--world", default=None, metavar="WORLD_OR_TOML",
                   help="the world it ran in (default: the trace's world name, when it is a built-in world)")
    p.add_argument("--png", type=Path, default=None, metavar="FILE", help="the final frame (any image format)")
    p.add_argument("--gif", type=Path, default=None, metavar="GIF", help="the run, one frame per step")
    p.add_argument("--gif-every", type=_whole(1, "--gif-every"), default=1, metavar="N",
                   help="one GIF frame per N steps, and the last (default: 1)")
    p.add_argument("--step", type=int, default=None, help="draw this step instead of the last (with --png)")
    p.add_argument("--force", action="store_true", help="replace outputs that exist (each is still written beside and renamed into place when complete)")

    p = sub.add_parser("sweep", help="many seeded runs over a parameter grid, on Dask: success rates with intervals",
                       description="Run the on-the-go loop --runs times for every combination of the --param "
                                   "values, on a local Dask cluster (one worker per core) or --scheduler ADDRESS. "
                                   "Run i of every combination uses a seed derived from --seed and i (the same for "
                                   "any number of workers). Prints, per combination, the outcome counts, the success "
                                   "rate with its exact (Clopper-Pearson) 95% interval, and steps, path length, "
                                   "replans and planning time (mean / median / p95).")
    p.add_argument("world", metavar="WORLD_OR_TOML", help="a built-in world or a TOML scenario")
    from cases import case_kind_names

    p.add_argument("--case", choices=case_kind_names(), default=None,
                   help="the case kind (default: the file's, or static)")
    p.add_argument("--runs", type=_positive, default=100, help="runs per combination (default: 100)")
    p.add_argument("--param", action="append", default=[], metavar="NAME=V1,V2",
                   help="a swept parameter (period, count, max_total, schedule); repeatable")
    p.add_argument("--planner", choices=("wavefront", "astar", "game"), default="wavefront",
                   help="the planner of every run; game: the solved game's winning strategy, each worker solving "
                        "each combination once (default: wavefront)")
    p.add_argument("--seed", type=_seed, default=0, help="the base seed (default: 0)")
    p.add_argument("--max-steps", type=_positive, default=2000, help="step budget of each run (default: 2000)")
    p.add_argument("--out", type=Path, default=None, metavar="FILE",
                   help="one row per run: .csv (synced as runs finish) or .parquet; renamed into place when the "
                        "sweep ends or is interrupted (an existing FILE needs --resume FILE or --force)")
    p.add_argument("--resume", type=Path, default=None, metavar="TABLE",
                   help="continue an interrupted run of this same sweep from its .csv or .parquet table (its runs "
                        "are kept, the missing ones run; the whole table goes to --out, default TABLE itself)")
    p.add_argument("--force", action="store_true", help="replace an existing --out (and --plot) that is not --resume")
    p.add_argument("--plot", type=Path, default=None, metavar="PNG",
                   help="success rate with its interval per combination, and the steps histogram")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="an existing Dask scheduler (e.g. tcp://127.0.0.1:8786; default: a local cluster)")
    p.add_argument("--workers", type=_positive, default=None, help="local worker processes (default: the cores)")
    p.add_argument("--chunk", type=_positive, default=25, help="runs per task (default: 25)")
    p.add_argument("--json", action="store_true", help="print the summary as one JSON list")

    p = sub.add_parser("probability", help="the exact probability of reaching the goal (the random model as an MDP)",
                       description="The case's random model (the simulator's own draws) on its product game, as a "
                                   "Markov decision process: the maximal probability of reaching the goal "
                                   "(--planner optimal) or the wavefront's (a Markov chain, any constant T), eventually or "
                                   "within --horizon moves, with sound lower and upper bounds (interval iteration). "
                                   "The MDP: cases 1, 2a, 2b (under the paper's schedule by rounds, a period per step); 3 and 4 "
                                   "are refused. Without "
                                   "an MDP (--method auto, any schedule and size): probability 1 where the robot "
                                   "always wins (sure-win, --planner optimal) or where no placement can ever cut it "
                                   "off the goal (never-blocked, both planners, eventually).")
    _add_scenario_args(p)
    p.add_argument("--planner", choices=("optimal", "wavefront"), default="optimal",
                   help="the best planner, or the paper's wavefront (default: optimal)")
    p.add_argument("--horizon", type=_positive, default=None, metavar="N",
                   help="within N agent moves (exact); default: eventually")
    p.add_argument("--eps", type=float, default=1e-9, help="width of the bounds (default: 1e-9)")
    p.add_argument("--max-gib", type=_gib, default=None,
                   help="memory ceiling for the game and its MDP in GiB, checked before either is built (default: 4)")
    p.add_argument("--method", choices=("auto", "mdp"), default="auto",
                   help="auto: probability 1 without an MDP when the game's verdict says the robot always wins "
                        "(in time; --planner optimal) or no placement can ever cut it off (eventually); mdp: "
                        "always the MDP (default: auto)")

    p = sub.add_parser("verdicts", help="the verdict of every experiment of the paper, as a table",
                       description="Decide the paper's 18 experiments (3 worlds x static and cases 1-4, with our "
                                   "parameters where the paper gives none: layouts, T = 1, count 3, cap 12, movers) under the constant schedule and/or the paper's, each in a "
                                   "fresh process: world, case, schedule, verdict, worst-case steps, method, "
                                   "seconds, peak MiB.")
    p.add_argument("--schedule", choices=("constant", "paper", "both"), default="both",
                   help="which schedule(s) (default: both, 36 rows)")
    p.add_argument("--world", action="append", default=None, metavar="WORLD",
                   help="only this built-in world (repeatable; default: all three)")
    p.add_argument("--case", action="append", default=None, metavar="KIND",
                   help="only this case (repeatable; default: static, 1, 2a, 2b, 3, 4)")
    p.add_argument("--method", default="auto", metavar="NAME",
                   help="auto (the case kinds' own methods), or one method everywhere, e.g. face-product (a kind that "
                        "does not list it is 'refused') (default: auto)")
    p.add_argument("--json", action="store_true", help="print the rows as one JSON list")

    p = sub.add_parser("paper", help="regenerate every figure of the paper's experiments")
    p.add_argument("--out", type=Path, required=True, metavar="DIR",
                   help="folder for the figures, index.html and README.md (required)")
    p.add_argument("--seed", type=_seed, default=None,
                   help="seed of every run (default: 0, except the 3D runs and the case-1 comparison, which use the "
                        "first seed whose run shows a repair; each caption says which)")
    p.add_argument("--period", type=_positive, default=None, help="T for every run (default: 1, our choice: the paper gives none)")
    p.add_argument("--schedule", choices=("constant", "paper"), default=None,
                   help="the schedule of every run (default: constant)")
    p.add_argument("--count", type=_positive, default=None,
                   help="cells per change in cases 1-3 (default: 3, our choice: the paper gives none)")
    p.add_argument("--force", action="store_true", help="replace the figures of an earlier run in --out")
    return parser


# ------------------------------------------------------------------ commands
def _cmd_worlds(args: argparse.Namespace) -> int:
    from cases import get_world, list_worlds

    rows = []
    for name, desc in list_worlds():
        world = get_world(name)
        rows.append({"name": name, "dim": world.ndim, "cells": list(world.grid.shape), "description": desc})
    if args.json:
        print(json.dumps(rows))
    else:
        for r in rows:
            print(f"{r['name']:<12} {r['dim']}D  {' x '.join(map(str, r['cells'])):<14} {r['description']}")
    return EXIT_OK


def _run_simulation(args: argparse.Namespace, world, spec):
    from otg_games.loop import run_on_the_go

    if args.drone_controller is not None and not args.kinodynamic:
        raise InputError("--drone-controller chooses how the drone flies; it needs --kinodynamic")
    if args.drone_mode is not None and not args.kinodynamic:
        raise InputError("--drone-mode chooses how the drone plans; it needs --kinodynamic")
    if args.drone_mode == "paper" and args.drone_controller == "synthesized":
        raise InputError("--drone-mode paper flies the paper's tracker; the synthesized controller plans its own way")
    if args.kinodynamic:
        from otg_games.drone.agent import DroneAgent

        if args.planner != "wavefront":
            raise InputError("--kinodynamic plans with the wavefront over the drone's feasible moves; "
                             f"--planner {args.planner} cannot be combined with it")
        if world.ndim != 3:
            raise InputError(f"--kinodynamic needs a 3D world (the drone model is 3D); {world.name} is {world.ndim}D")
        from otg_games.drone.model import DroneParams

        params = DroneParams.from_table(_drone_table(args.world), source=args.world)
        if args.drone_controller == "synthesized":
            from otg_games.drone.synthesized import SynthesizedDroneAgent

            agent = SynthesizedDroneAgent(params, max_gib=4.0 if args.max_gib is None else args.max_gib)
        else:
            agent = DroneAgent(params, mode=args.drone_mode or "fast")
        return run_on_the_go(world, spec, agent, seed=args.seed, max_steps=args.max_steps, max_gib=args.max_gib)
    planner = args.planner
    if planner == "game":
        from otg_games.verdicts.game_planner import GamePlanner

        planner = GamePlanner.for_case(world, spec, max_gib=args.max_gib)
    return run_on_the_go(world, spec, planner, seed=args.seed, max_steps=args.max_steps, max_gib=args.max_gib)


def _cmd_simulate(args: argparse.Namespace) -> int:
    _check_output(args.trace, "--trace", (".json",), force=args.force)
    _check_output(args.plot, "--plot", _image_suffixes() if args.plot else None, force=args.force)
    _check_output(args.gif, "--gif", (".gif",), force=args.force)
    if args.gif:
        from otg_games.plotting import check_gif_frames

        check_gif_frames(args.max_steps, args.gif_every)  # before the run: its frames are bounded by its steps
    world, spec = _scenario(args)
    mission = _mission(args, world, spec)
    if mission is not None:
        return _simulate_mission(args, world, spec, mission)
    if args.environment is not None:
        raise InputError("--environment chooses who plays against a mission's strategy; this run has no mission "
                         "(give --mission FILE, or a scenario with a [mission] table)")
    if args.planner is None:
        args.planner = "wavefront"
    trace = _run_simulation(args, world, spec)
    if args.trace:
        _write(args.trace, trace.to_json())
    if args.plot or args.gif:
        from otg_games import plotting

        if args.plot:
            plotting.save_frame(trace, world, args.plot)
        if args.gif:
            plotting.save_gif(trace, world, args.gif, every=args.gif_every)
    s = trace.summary()
    if args.json:
        print(json.dumps(s))
    else:
        game = (f", {_count(s['strategy_periods'], 'period')} by the winning strategy and "
                f"{_count(s['fallbacks'], 'wavefront fallback')}" if "fallbacks" in s else "")
        print(f"{s['world']} case {s['case']} ({s['planner']}, seed {s['seed']}): {s['outcome']} "
              f"after {_count(s['steps'], 'step')}, {_count(s['replans'], 'replan')}, {s['path_length']:.2f} m, "
              f"{s['seconds']:.3f} s{game}" + (f" — {s['message']}" if s["message"] else ""))
    return EXIT_OK if trace.outcome.value == "reached" else EXIT_FAILED


def _simulate_mission(args: argparse.Namespace, world, spec, mission) -> int:
    from otg_games.missions import run_mission, solve_scenario_mission

    if args.planner not in (None, "game"):
        raise InputError(f"a mission is played by its winning strategy (--planner game); --planner {args.planner} "
                         "only reaches the goal")
    if args.kinodynamic or args.drone_mode is not None or args.drone_controller is not None:
        flag = "--kinodynamic" if args.kinodynamic else ("--drone-mode" if args.drone_mode else "--drone-controller")
        raise InputError(f"{flag} flies the drone to the goal; a mission is played on the grid")
    result = solve_scenario_mission(world, spec, mission, max_gib=args.max_gib, playable=True)
    if result.realizable is not True:
        raise InputError(f"the mission has no strategy to play: {_mission_line(result, world.name, spec.kind)}")
    trace = run_mission(world, spec, result=result, seed=args.seed, max_steps=args.max_steps,
                        environment=args.environment or "random")
    if args.trace:
        _write(args.trace, trace.to_json())
    if args.plot or args.gif:
        from otg_games import plotting

        if args.plot:
            plotting.save_frame(trace, world, args.plot, mission=mission)
        if args.gif:
            plotting.save_gif(trace, world, args.gif, every=args.gif_every, mission=mission)
    s = trace.summary()
    report = trace.mission
    if args.json:
        print(json.dumps(s))
    else:
        visits = ", ".join(f"{k} {v}" for k, v in report["visit_counts"].items()) or "no regions"
        violations = "none" if not report["violations"] else f"{len(report['violations'])}"
        print(f"{s['world']} case {s['case']}, mission {report['mission']} (game, {report['environment']} "
              f"environment, seed {s['seed']}): {s['outcome']} after {_count(s['steps'], 'step')} — {s['message']}; "
              f"visits: {visits}; violations: {violations}")
    return EXIT_OK if not report["violations"] else EXIT_FAILED


def _write(path: Path, text: str) -> None:
    """Write a text output atomically (complete, or the old file untouched); OutputError on a refusal."""
    atomic_text(path, text, str(path))


DEMO_RUNS = [("paper-2d", k) for k in ("static", "1", "2a", "2b", "3", "4")] + [
    ("paper-3d-a", k) for k in ("static", "1", "4")]


def _cmd_demo(args: argparse.Namespace) -> int:
    from cases import get_world, paper_case
    from otg_games.loop import run_on_the_go

    _check_output(args.out, "--out", folder=True, force=args.force,
                  names=[f"{name}-case-{kind}.png" for name, kind in DEMO_RUNS])
    rows = []
    failed = False
    for name, kind in DEMO_RUNS:
        world = get_world(name)
        trace = run_on_the_go(world, paper_case(kind, world), "wavefront", seed=args.seed)
        rows.append(trace.summary())
        failed |= trace.outcome.value != "reached"
        if args.out:
            from otg_games import plotting

            args.out.mkdir(parents=True, exist_ok=True)
            plotting.save_frame(trace, world, args.out / f"{name}-case-{kind}.png")
    if args.json:
        print(json.dumps(rows))
    else:
        print(f"{'world':<11} {'case':<6} {'outcome':<10} {'steps':>5} {'replans':>7} {'length m':>9} {'time s':>7}")
        for r in rows:
            print(f"{r['world']:<11} {r['case']:<6} {r['outcome']:<10} {r['steps']:>5} {r['replans']:>7} "
                  f"{r['path_length']:>9.2f} {r['seconds']:>7.3f}")
        if args.out:
            print(f"pictures written to {args.out}/")
    return EXIT_FAILED if failed else EXIT_OK


def _cmd_solve(args: argparse.Namespace) -> int:
    from otg_games.verdicts.verdict import solve_case

    if args.export is not None:
        if args.method != "face-product":
            raise InputError("--export writes the product game on the face: add --method face-product")
        _check_output(args.export, "--export", (".pg",), force=args.force)
        _check_output(Path(str(args.export) + ".sol"), "--export", force=args.force)
    world, spec = _scenario(args)
    mission = _mission(args, world, spec)
    if mission is not None:
        return _solve_mission(args, world, spec, mission)
    verdict = solve_case(world, spec, method=args.method, max_gib=args.max_gib, max_work=args.max_work,
                         time_limit=args.time_limit)
    out = verdict.summary()
    out["seed"] = args.seed
    if args.export is not None:
        from otg_games.verdicts.verdict import export_pgsolver

        out["export"] = list(export_pgsolver(verdict, args.export))
    if args.json:
        print(json.dumps(out))
    else:
        print(describe_verdict(verdict, world.name, spec.kind))
    return EXIT_OK if verdict.winnable else EXIT_FAILED


def _solve_mission(args: argparse.Namespace, world, spec, mission) -> int:
    from otg_games.missions import solve_scenario_mission

    if args.method != "auto":
        raise InputError("--method chooses how to decide reaching the goal; a mission is solved on its explicit "
                         "product (GR(1), co-Büchi or parity, by its shape)")
    if args.time_limit is not None:
        raise InputError("--time-limit is not honoured for missions: their budget counts vertices (--max-work)")
    if args.export is not None:
        raise InputError("--export writes the reachability game; a mission's product is not exported")
    result = solve_scenario_mission(world, spec, mission, max_gib=args.max_gib, max_work=args.max_work)
    out = result.summary()
    out["seed"] = args.seed
    out["verdict"] = {True: "realizable", False: "not realizable", None: "unknown"}[result.realizable]
    if args.json:
        print(json.dumps(out))
    else:
        print(_mission_line(result, world.name, spec.kind))
    return EXIT_OK if result.realizable else EXIT_FAILED


def describe_verdict(verdict, world_name: str, kind: str) -> str:
    """One human line: the verdict, its steps, its method and cost."""
    out = verdict.summary()
    if out["winnable"]:
        bound = "" if out["steps_exact"] else (
            f" (an upper bound; the optimum is at least {out['steps_lower']})" if out["steps_lower"] is not None
            else " (an upper bound, not the exact optimum)")
        head = (f"winnable, exactly {_count(out['worst_case_steps'], 'move')} at worst" if out["steps_exact"] else
                f"winnable, at most {_count(out['worst_case_steps'], 'move')}{bound}")
    elif out["winnable"] is None:
        head = f"UNKNOWN ({out['reason']})"
    else:
        head = "NOT winnable"
    size = "no game built" if not out["vertices"] else (
        f"{out['vertices']:,} vertices, " + ("no edges stored" if out["edges"] is None else f"{out['edges']:,} edges"))
    return (f"{world_name} case {kind}: {head} ({size}; {out['method']}, build {out['build_seconds']:.3f} s, "
            f"solve {out['solve_seconds']:.3f} s)")


def _cmd_methods(args: argparse.Namespace) -> int:
    from cases import case_kind_names, get_case_kind
    from cases.methods import get_method, method_names

    kinds = {k: list(get_case_kind(k).methods) for k in case_kind_names()}
    rows = []
    for name in method_names():
        method = get_method(name)
        rows.append({"name": name, "description": method.description, "proves": sorted(method.proves.verdicts),
                     "steps": method.proves.steps, "work_unit": method.work_unit,
                     "kinds": [k for k, listed in kinds.items() if name in listed]})
    if args.json:
        print(json.dumps({"methods": rows, "kinds": kinds}))
        return EXIT_OK
    width = max(len(r["name"]) for r in rows)
    for r in rows:
        proves = " or ".join(v for v in ("winnable", "not winnable") if v in r["proves"])
        print(f"{r['name']:<{width}}  {proves} (steps: {r['steps']}); kinds: {', '.join(r['kinds']) or 'none'}")
        print(f"{'':<{width}}  {r['description']}")
    print()
    for kind, listed in kinds.items():
        print(f"case {kind}: {' -> '.join(listed)}")
    return EXIT_OK


def _cmd_counterexample(args: argparse.Namespace) -> int:
    from otg_games.verdicts.counterexample import find_counterexample

    _check_output(args.out, "--out", (".json",), force=args.force)
    _check_output(args.gif, "--gif", (".gif",), force=args.force)
    world, spec = _scenario(args)
    mission = _mission(args, world, spec)
    if mission is not None:
        return _mission_counterexample(args, world, spec, mission)
    result = find_counterexample(world, spec, seed=args.seed, max_gib=args.max_gib)
    if result is None:
        message = {"winnable": True, "counterexample": None, "seed": args.seed}
        print(json.dumps(message) if args.json else
              f"{world.name} case {spec.kind} is winnable: there is no counterexample")
        return EXIT_FAILED
    if args.out:
        _write(args.out, result.trace.to_json())
    if args.gif:
        from otg_games import plotting

        plotting.save_gif(result.trace, world, args.gif, every=args.gif_every)
    out = result.summary()
    out["seed"] = args.seed
    if args.json:
        print(json.dumps(out))
    else:
        print(f"{world.name} case {spec.kind}: NOT winnable. {result.describe()}")
    return EXIT_OK


def _mission_counterexample(args: argparse.Namespace, world, spec, mission) -> int:
    from otg_games.missions import counterexample_trace, solve_scenario_mission

    result = solve_scenario_mission(world, spec, mission, max_gib=args.max_gib, playable=True)
    line = _mission_line(result, world.name, spec.kind)
    if result.realizable is not False:
        if args.json:
            print(json.dumps({**result.summary(), "counterexample": None, "seed": args.seed}))
        else:
            print(f"{line}: there is no counterexample")
        return EXIT_FAILED
    trace = counterexample_trace(world, spec, result)
    if args.out:
        _write(args.out, trace.to_json())
    if args.gif:
        from otg_games import plotting

        plotting.save_gif(trace, world, args.gif, every=args.gif_every, mission=mission)
    out = result.summary()
    out["seed"] = args.seed
    if args.json:
        print(json.dumps(out))
    else:
        ce = result.counterexample
        shape = (f"a play of {_count(len(ce.cells), 'step')} ending where {ce.why}" if ce.cycle_start < 0 else
                 f"a lasso: {_count(ce.cycle_start, 'step')}, then a cycle of "
                 f"{_count(len(ce.cells) - ce.cycle_start, 'step')} forever, on which {ce.why}")
        print(f"{line}. The environment's counter-strategy: {shape}; real: {str(ce.real).lower()}")
    return EXIT_OK


def _cmd_plot(args: argparse.Namespace) -> int:
    from cases import WORLDS, resolve_scenario
    from otg_games.trace import load_trace, trace_misfit

    if args.png is None and args.gif is None:
        raise InputError("otg plot needs --png FILE and/or --gif FILE")
    _check_output(args.png, "--png", _image_suffixes() if args.png else None, force=args.force)
    _check_output(args.gif, "--gif", (".gif",), force=args.force)
    if args.step is not None and args.png is None:
        raise InputError("--step chooses the frame of --png; a GIF draws every step (thin it with --gif-every)")
    trace = load_trace(args.trace)
    source = args.world or trace.world
    if args.world is None and source not in WORLDS:
        raise InputError(f"the trace ran in {source!r}, not a built-in world; give its TOML with --world")
    world, _ = resolve_scenario(source, **{k: trace.rules.get(k) for k in ("corner_cutting", "obstacle_rule")})
    misfit = trace_misfit(trace, world)
    if misfit:
        raise InputError(f"{misfit}; give the world it ran in with --world")
    from otg_games import plotting

    if args.png:
        plotting.save_frame(trace, world, args.png, step=args.step)
        print(f"wrote {args.png}")
    if args.gif:
        plotting.save_gif(trace, world, args.gif, every=args.gif_every)
        print(f"wrote {args.gif}")
    return EXIT_OK


def _cmd_sweep(args: argparse.Namespace) -> int:
    from otg_games.probability.sweep import parse_param, sweep

    params: dict = {}
    for text in args.param:
        name, values = parse_param(text)
        if name in params:
            raise InputError(f"--param {name} is given twice")
        params[name] = values
    if args.out is not None:
        same = args.resume is not None and args.out.resolve() == args.resume.resolve()
        _check_output(args.out, "--out", (".csv", ".parquet"), force=args.force or same)
    if args.plot is not None:
        _check_output(args.plot, "--plot", _image_suffixes(), force=args.force)
    _refuse_drone_table(args.world, "sweep")
    _refuse_mission_table(args.world, "sweep")
    result = sweep(args.world, args.case, runs=args.runs, params=params, planner=args.planner, seed=args.seed,
                   max_steps=args.max_steps, out=args.out, resume=args.resume, scheduler=args.scheduler,
                   workers=args.workers, chunk=args.chunk, progress=not args.json, force=args.force)
    for note in result.notes:
        print(f"otg: note: {note}", file=sys.stderr)
    if args.plot is not None:
        from otg_games import plotting

        plotting.plot_sweep(result, args.plot)
    if args.json:
        print(json.dumps(result.summary))
        return EXIT_OK
    names = list(result.params)
    head = " ".join(f"{n:>9}" for n in names)
    print(f"{head}{' ' if names else ''}{'runs':>5} {'reached':>7} {'blocked':>7} {'collis.':>7} {'limit':>6} "
          f"{'error':>5} {'success':>7} {'95% interval':>15} {'steps mean':>10} {'median':>6} {'p95':>6}")
    for s in result.summary:
        o = s["outcomes"]
        st = s["steps"]
        fmt = (lambda v: "-" if v is None else f"{v:.1f}")
        vals = " ".join(f"{str(s['params'][n]):>9}" for n in names)
        print(f"{vals}{' ' if names else ''}{s['runs']:>5} {o['reached']:>7} {o['blocked']:>7} {o['collision']:>7} "
              f"{o['step_limit']:>6} {o['error']:>5} {s['success_rate']:>7.3f} "
              f"{'[' + format(s['ci_low'], '.3f') + ', ' + format(s['ci_high'], '.3f') + ']':>15} "
              f"{fmt(st['mean']):>10} {fmt(st['median']):>6} {fmt(st['p95']):>6}")
    if result.out:
        print(f"wrote {result.out} ({len(result.rows)} runs{', ' + str(result.resumed) + ' resumed' if result.resumed else ''})")
    if args.plot is not None:
        print(f"wrote {args.plot}")
    return EXIT_OK


def _cmd_probability(args: argparse.Namespace) -> int:
    from otg_games.probability.exact import case_probability

    if not (0 < args.eps < 1):
        raise InputError(f"--eps must be in (0, 1), got {args.eps}")
    world, spec = _scenario(args)
    result = case_probability(world, spec, planner=args.planner, horizon=args.horizon, eps=args.eps,
                              max_gib=args.max_gib, method=args.method)
    out = result.summary()
    out["seed"] = args.seed  # exact: no randomness to seed (echoed, as otg solve does)
    if args.json:
        print(json.dumps(out))
    else:
        within = f"within {_count(args.horizon, 'move')}" if args.horizon else "eventually"
        how = (f"{result.method}: {result.reason}; {out['seconds']:.2f} s" if result.method != "mdp" else
               f"{out['states']:,} states, {out['choices']:,} choices, {out['seconds']:.2f} s")
        print(f"{world.name} case {spec.kind}, {args.planner} planner: reaches the goal {within} with probability "
              f"{result.probability:.9f} (in [{result.lower:.9f}, {result.upper:.9f}]; {how})")
    return EXIT_OK


def _cmd_verdicts(args: argparse.Namespace) -> int:
    from cases import WORLDS
    from otg_games.verdicts.experiments import paper_verdicts

    from otg_games.verdicts.experiments import PAPER_CASES

    for name in args.world or ():
        if name not in WORLDS:
            raise InputError(f"unknown world {name!r}; built-in worlds: {', '.join(WORLDS)}")
    for kind in args.case or ():
        if kind not in PAPER_CASES:
            raise InputError(f"unknown case {kind!r}; the paper's cases: {', '.join(PAPER_CASES)}")
    schedules = ("constant", "paper") if args.schedule == "both" else (args.schedule,)
    header = f"{'world':<11} {'case':<6} {'schedule':<9} {'verdict':<13} {'steps':>5}  {'method':<11} {'s':>7} {'MiB':>7}"

    def line(row) -> None:
        steps = "" if row["worst_case_steps"] is None else str(row["worst_case_steps"])
        if row["worst_case_steps"] is not None and not row.get("steps_exact", True):
            steps = "<=" + steps
        print(f"{row['world']:<11} {row['case']:<6} {row['schedule']:<9} {row['verdict']:<13} {steps:>5}  "
              f"{row['method']:<11} {row['seconds']:>7.2f} {row['peak_mib']:>7.0f}", flush=True)

    if not args.json:
        print(header, flush=True)
    rows = paper_verdicts(schedules, args.world, args.case or PAPER_CASES, method=args.method,
                          progress=None if args.json else line)
    if args.json:
        print(json.dumps(rows))
    else:
        decided = sum(r["exact"] for r in rows)
        print(f"{decided} of {len(rows)} definite")
    return EXIT_OK


def _cmd_paper(args: argparse.Namespace) -> int:
    from otg_games.paper import make_paper_figures

    _check_output(args.out, "--out", folder=True, force=args.force, names=("index.html", "README.md"))
    make_paper_figures(args.out, seed=args.seed, progress=lambda line: print(line, flush=True), period=args.period,
                       schedule=args.schedule, count=args.count)
    return EXIT_OK


COMMANDS = {
    "probability": _cmd_probability,
    "sweep": _cmd_sweep,
    "verdicts": _cmd_verdicts,
    "worlds": _cmd_worlds,
    "simulate": _cmd_simulate,
    "demo": _cmd_demo,
    "solve": _cmd_solve,
    "methods": _cmd_methods,
    "counterexample": _cmd_counterexample,
    "plot": _cmd_plot,
    "paper": _cmd_paper,
}


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``otg``; returns the exit code.

    Warnings raised while a command runs (numpy's overflow notes, say) are
    held back: shown after a command that succeeds, dropped when it ends in
    a usage or input error, whose one line then stands alone.
    """
    with warnings.catch_warnings(record=True) as caught:  # the filters stay as they are (tests make some errors)
        code = _main(argv)
    if code != EXIT_USAGE:
        for w in caught:
            warnings.showwarning(w.message, w.category, w.filename, w.lineno)
    return code


def _main(argv: Sequence[str] | None) -> int:
    """The command, its errors turned into exit codes and one line each."""
    parser = _build_parser()
    try:
        args = parser.parse_args(argv)
        code = COMMANDS[args.command](args)
        sys.stdout.flush()  # a full device fails here, inside the handlers below, not at exit
        return code
    except _UsageError as exc:
        prog, _, message = str(exc).partition(": ")
        print(f"{prog}: error: {message}", file=sys.stderr)
        return EXIT_USAGE
    except (InputError, SolverError) as exc:
        print(f"otg: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except MemoryError:
        print("otg: error: out of memory; use a coarser h, a smaller world or region, or fewer obstacles",
              file=sys.stderr)
        return EXIT_USAGE
    except BrokenPipeError:  # the reader (e.g. head) went away: stop quietly
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return EXIT_FAILED
    except OSError as exc:  # stdout on a full or read-only device (files go through OutputError)
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        print(f"otg: error: cannot write the output: {exc.strerror or exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt as exc:  # pragma: no cover
        print(f"otg: {exc}" if str(exc) else "otg: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())

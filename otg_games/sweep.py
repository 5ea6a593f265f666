"""Sweeps: many seeded runs over a parameter grid, on Dask distributed, summarised with exact intervals.

``sweep(world_or_toml, kind, runs=N, params={"period": [1, 2, 4]})`` runs
the on-the-go loop ``runs`` times for every combination of the swept
parameters and summarises each combination: the count of every outcome,
the success rate with its exact (Clopper-Pearson) 95% interval, and the
mean, median and 95th percentile of steps, path length, replans and
planning time.

* **Deterministic.**  Run i of every combination uses the seed
  ``SeedSequence([base_seed, i]).generate_state(1)[0]``: the same for any
  number of workers and any chunking, and the same across combinations
  (common random numbers, so that combinations differ by their parameters
  only).
* **Distributed.**  The runs go to a Dask ``Client``: by default a
  ``LocalCluster`` with one single-threaded worker process per core (nothing
  to start by hand); ``scheduler="tcp://host:8786"`` sends them to an
  existing cluster (``dask scheduler`` and ``dask worker``).  Seeds travel
  in chunks of ``chunk`` runs, so the per-run overhead stays small.
* **Nothing lost.**  Rows stream back as chunks finish and are appended to
  ``out`` (CSV with a header) at once, so an interrupted sweep keeps every
  finished run; ``resume=FILE`` reads such a file and runs only what is
  missing.  A run that raises is recorded (outcome ``error``, with its seed
  and message) and the sweep goes on.  (Parquet, ``.parquet``, is written
  once at the end from the collected rows.)
"""

from __future__ import annotations

import csv
import itertools
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable

import numpy as np

from abstraction import InputError, check_seed, check_whole_number

__all__ = ["SweepResult", "sweep", "run_chunk", "run_seed", "clopper_pearson", "summarize", "parse_param",
           "SWEEPABLE", "OUTCOMES", "ROW_FIELDS"]

#: Parameters a sweep may vary (each is a case parameter of ``simulate``).
SWEEPABLE: tuple[str, ...] = ("period", "count", "max_total", "schedule")
#: Every outcome a row can have ("error": the run raised).
OUTCOMES: tuple[str, ...] = ("reached", "blocked", "collision", "step_limit", "error")
#: The columns of every row, before the swept parameters.
ROW_FIELDS: tuple[str, ...] = ("combination", "run", "seed", "outcome", "steps", "path_length", "replans",
                               "planning_seconds", "message", "fallbacks")


def run_seed(base_seed: int, run: int) -> int:
    """The seed of run ``run`` (0-based) of every combination.

    Parameters
    ----------
    base_seed : int
    run : int

    Returns
    -------
    int

    Examples
    --------
    >>> run_seed(0, 0) == run_seed(0, 0) != run_seed(0, 1)
    True
    """
    return int(np.random.SeedSequence([int(base_seed), int(run)]).generate_state(1, dtype=np.uint32)[0])


def parse_param(text: str) -> tuple[str, list[Any]]:
    """``"period=1,2,4"`` -> ``("period", [1, 2, 4])``.

    Parameters
    ----------
    text : str

    Returns
    -------
    name : str
    values : list

    Raises
    ------
    InputError
        For a malformed text, an unknown parameter or a bad value.

    Examples
    --------
    >>> parse_param("count=1,3")
    ('count', [1, 3])
    """
    name, sep, rest = text.partition("=")
    name = name.strip()
    if not sep or not rest.strip():
        raise InputError(f"--param wants NAME=V1,V2,...; got {text!r}")
    if name not in SWEEPABLE:
        raise InputError(f"--param {name!r} cannot be swept; sweepable: {', '.join(SWEEPABLE)}")
    values: list[Any] = []
    for raw in rest.split(","):
        raw = raw.strip()
        if name == "schedule":
            if raw not in ("constant", "paper"):
                raise InputError(f"--param schedule takes constant or paper, got {raw!r}")
            values.append(raw)
            continue
        try:
            values.append(check_whole_number(int(raw), f"--param {name}", minimum=1))
        except ValueError:
            raise InputError(f"--param {name} takes whole numbers >= 1, got {raw!r}") from None
    if len(set(values)) != len(values):
        raise InputError(f"--param {name} repeats a value: {rest}")
    return name, values


def clopper_pearson(successes: int, trials: int, confidence: float = 0.95) -> tuple[float, float]:
    """The exact (Clopper-Pearson) confidence interval of a success probability.

    Parameters
    ----------
    successes, trials : int
    confidence : float

    Returns
    -------
    (float, float)
        ``(nan, nan)`` for zero trials.

    Examples
    --------
    >>> [round(x, 4) for x in clopper_pearson(0, 10)]
    [0.0, 0.3085]
    """
    from scipy.stats import beta

    if trials == 0:
        return math.nan, math.nan
    alpha = 1 - confidence
    lo = 0.0 if successes == 0 else float(beta.ppf(alpha / 2, successes, trials - successes + 1))
    hi = 1.0 if successes == trials else float(beta.ppf(1 - alpha / 2, successes + 1, trials - successes))
    return lo, hi


def run_chunk(world_or_toml: str, kind: str | None, planner: str, combination: int, params: dict[str, Any],
              runs: list[int], base_seed: int, max_steps: int) -> list[dict[str, Any]]:
    """Run some runs of one combination (what a worker executes); a run that raises becomes an ``error`` row.

    Parameters
    ----------
    world_or_toml : str
    kind : str or None
    planner : str
    combination : int
        Index of the combination.
    params : dict
        Its parameter values.
    runs : list of int
        Run indices.
    base_seed : int
    max_steps : int

    Returns
    -------
    list of dict
        One row per run (:data:`ROW_FIELDS` and the parameters).
    """
    from otg_games.loop import simulate

    rows = []
    for run in runs:
        seed = run_seed(base_seed, run)
        row: dict[str, Any] = {"combination": combination, "run": run, "seed": seed}
        try:
            agent = planner if planner != "game" else _game_planner(world_or_toml, kind, params)
            trace = simulate(world_or_toml, kind, planner=agent, seed=seed, max_steps=max_steps, **params)
            s = trace.summary()
            row.update(outcome=s["outcome"], steps=s["steps"], path_length=s["path_length"],
                       replans=s["replans"], planning_seconds=s["planning_seconds"], message=s["message"],
                       fallbacks=s.get("fallbacks"))
        except Exception as exc:  # noqa: BLE001 - a failing run is data, the sweep goes on
            row.update(outcome="error", steps=None, path_length=None, replans=None, planning_seconds=None,
                       message=f"{type(exc).__name__}: {exc}", fallbacks=None)
        row.update(params)
        rows.append(row)
    return rows


#: Solved games of this process, by scenario: a worker solves each combination once, whatever its chunks.
_VERDICTS: dict[tuple, Any] = {}


def _game_planner(world_or_toml: str, kind: str | None, params: dict[str, Any]):
    """A fresh :class:`~otg_games.game_planner.GamePlanner` (its own counters) on this process's solved game."""
    from cases import resolve_scenario
    from otg_games.game_planner import GamePlanner

    key = (world_or_toml, kind, tuple(sorted((k, str(v)) for k, v in params.items())))
    if key not in _VERDICTS:
        world, spec = resolve_scenario(world_or_toml, kind, **params)
        try:
            _VERDICTS[key] = GamePlanner.for_case(world, spec).verdict
        except Exception as exc:  # noqa: BLE001 - remembered: every run of the combination reports it
            _VERDICTS[key] = exc
    verdict = _VERDICTS[key]
    if isinstance(verdict, Exception):
        raise verdict
    return GamePlanner(verdict=verdict)


def _stats(values: list[float]) -> dict[str, float | None]:
    if not values:
        return {"mean": None, "median": None, "p95": None}
    arr = np.asarray(values, dtype=float)
    return {"mean": float(arr.mean()), "median": float(np.median(arr)), "p95": float(np.percentile(arr, 95))}


def summarize(rows: Iterable[dict[str, Any]], combinations: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """One summary per combination (see the module docstring).

    Parameters
    ----------
    rows : iterable of dict
    combinations : list of dict
        The parameter values of each combination, by index.

    Returns
    -------
    list of dict
        ``params``, ``runs``, ``outcomes`` (a count per outcome),
        ``success_rate``, ``ci_low``, ``ci_high``, and ``steps``,
        ``path_length``, ``replans``, ``planning_seconds`` as mean / median
        / p95 over the runs that did not fail.
    """
    by_combo: dict[int, list[dict[str, Any]]] = {i: [] for i in range(len(combinations))}
    for row in rows:
        by_combo[int(row["combination"])].append(row)
    out = []
    for i, params in enumerate(combinations):
        group = sorted(by_combo[i], key=lambda r: int(r["run"]))
        counts = {o: sum(1 for r in group if r["outcome"] == o) for o in OUTCOMES}
        ok = [r for r in group if r["outcome"] != "error"]
        reached = counts["reached"]
        lo, hi = clopper_pearson(reached, len(group))
        entry = {"params": params, "runs": len(group), "outcomes": counts,
                 "success_rate": reached / len(group) if group else math.nan, "ci_low": lo, "ci_high": hi}
        for key in ("steps", "path_length", "replans", "planning_seconds"):
            entry[key] = _stats([float(r[key]) for r in ok])
        out.append(entry)
    return out


@dataclass
class SweepResult:
    """A finished sweep: every row, the summary per combination, where the rows went."""

    rows: list[dict[str, Any]]
    summary: list[dict[str, Any]]
    combinations: list[dict[str, Any]]
    out: str | None = None
    resumed: int = 0
    params: dict[str, list[Any]] = field(default_factory=dict)


def _read_rows(path: Path) -> list[dict[str, Any]]:
    with path.open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    for row in rows:
        for key in ("combination", "run", "seed"):
            row[key] = int(row[key])
        for key in ("steps", "replans"):
            row[key] = int(row[key]) if row.get(key) not in (None, "") else None
        for key in ("path_length", "planning_seconds"):
            row[key] = float(row[key]) if row.get(key) not in (None, "") else None
    return rows


def sweep(world_or_toml: str, kind: str | None = None, *, runs: int = 100,
          params: dict[str, list[Any]] | None = None, planner: str = "wavefront", seed: int = 0,
          max_steps: int = 2000, out: str | os.PathLike | None = None, resume: str | os.PathLike | None = None,
          scheduler: str | None = None, workers: int | None = None, chunk: int = 25,
          progress: bool | Callable[[int, int, float], None] = False) -> SweepResult:
    """Run a sweep (see the module docstring).

    Parameters
    ----------
    world_or_toml : str
        A built-in world or a TOML scenario.
    kind : str, optional
        The case kind (default: the file's).
    runs : int
        Runs per combination.
    params : dict, optional
        Swept parameter -> values (:data:`SWEEPABLE`); none: one combination.
    planner : {"wavefront", "astar", "game"}
        ``game``: the winning strategy of the case's solved game
        (:class:`~otg_games.game_planner.GamePlanner`, the wavefront outside
        its winning region); each worker solves each combination once.  A
        combination no method can give a strategy for (for example a game
        too large) makes its runs ``error`` rows with the reason.
    seed : int
        The base seed.
    max_steps : int
        Step budget of each run.
    out : path-like, optional
        ``.csv``: rows appended as chunks finish; ``.parquet``: written at the end.
    resume : path-like, optional
        A CSV of an interrupted sweep with the same settings: its runs are
        kept, the missing ones run (and appended to it, or to ``out``).
    scheduler : str, optional
        Address of an existing Dask scheduler.
    workers : int, optional
        Local worker processes (default: the machine's cores).
    chunk : int
        Runs per task.
    progress : bool or callable
        True: a progress bar with the success rate so far; a callable is
        called with (runs done, runs in all, success rate).

    Returns
    -------
    SweepResult

    Raises
    ------
    InputError
        For bad settings (checked before any run), or a resume file of
        another sweep.

    Examples
    --------
    >>> res = sweep("paper-2d", "static", runs=2, workers=1, chunk=2)   # doctest: +SKIP
    >>> res.summary[0]["success_rate"]                                   # doctest: +SKIP
    1.0
    """
    from otg_games.loop import simulate

    runs = check_whole_number(runs, "runs")
    chunk = check_whole_number(chunk, "chunk")
    seed = check_seed(seed)
    max_steps = check_whole_number(max_steps, "max_steps")
    if workers is not None:
        workers = check_whole_number(workers, "workers")
        if scheduler is not None:
            raise InputError("--workers sets the local cluster's size; an existing --scheduler has its own workers")
    if planner not in ("wavefront", "astar", "game"):
        raise InputError(f"a sweep runs the wavefront, astar or game planner, got {planner!r}")
    params = dict(params or {})
    for name in params:
        if name not in SWEEPABLE:
            raise InputError(f"{name!r} cannot be swept; sweepable: {', '.join(SWEEPABLE)}")
    names = list(params)
    combinations = [dict(zip(names, values)) for values in itertools.product(*(params[n] for n in names))]
    for combo in combinations:  # every combination is a valid scenario before anything runs
        simulate(world_or_toml, kind, planner="wavefront" if planner == "game" else planner, seed=seed, max_steps=1,
                 **combo)
    out_path = None if out is None else Path(out)
    if out_path is not None and out_path.suffix not in (".csv", ".parquet"):
        raise InputError(f"--out must end in .csv or .parquet, got {out_path.name!r}")
    if out_path is not None and out_path.suffix == ".parquet":
        try:
            import pyarrow  # noqa: F401
        except ImportError:
            raise InputError("--out .parquet needs pyarrow (pip install pyarrow); use .csv") from None
    done: list[dict[str, Any]] = []
    if resume is not None:
        resume_path = Path(resume)
        if not resume_path.is_file():
            raise InputError(f"--resume {resume_path}: no such file")
        done = _read_rows(resume_path)
        for row in done:
            combo = int(row["combination"])
            if combo >= len(combinations) or row["seed"] != run_seed(seed, int(row["run"])) or any(
                    str(row.get(n)) != str(combinations[combo][n]) for n in names):
                raise InputError(f"--resume {resume_path} holds runs of another sweep (other parameters or seed)")
        if out_path is None:
            out_path = resume_path
    have = {(int(r["combination"]), int(r["run"])) for r in done}
    jobs = [(c, [r for r in range(lo, min(runs, lo + chunk)) if (c, r) not in have])
            for c in range(len(combinations)) for lo in range(0, runs, chunk)]
    jobs = [(c, rs) for c, rs in jobs if rs]
    fields = list(ROW_FIELDS) + names
    writer_state: dict[str, Any] = {}

    def write(rows: list[dict[str, Any]]) -> None:
        if out_path is None or out_path.suffix != ".csv":
            return
        new = not out_path.exists() or out_path.stat().st_size == 0
        with out_path.open("a", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=fields, extrasaction="ignore")
            if new:
                w.writeheader()
            w.writerows(rows)
        writer_state["written"] = writer_state.get("written", 0) + len(rows)

    rows = list(done)
    total = runs * len(combinations)
    bar = None
    if progress is True:
        from otg_games.progress import start_progress

        bar = start_progress(total, "runs")
        bar.update(len(done))
    report = progress if callable(progress) else None
    if jobs:
        client, cluster = _client(scheduler, workers)
        try:
            from distributed import as_completed

            futures = [client.submit(run_chunk, world_or_toml, kind, planner, c, combinations[c], rs, seed, max_steps,
                                     pure=False) for c, rs in jobs]
            for future in as_completed(futures):
                batch = future.result()
                rows.extend(batch)
                write(batch)
                rate = sum(r["outcome"] == "reached" for r in rows) / len(rows)
                if bar is not None:
                    bar.update(len(batch))
                    bar.set_postfix(success=f"{rate:.3f}")
                if report is not None:
                    report(len(rows), total, rate)
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    if bar is not None:
        bar.close()
    rows.sort(key=lambda r: (int(r["combination"]), int(r["run"])))
    if out_path is not None and out_path.suffix == ".parquet":
        import pyarrow as pa
        import pyarrow.parquet as pq

        table = pa.Table.from_pylist([{k: r.get(k) for k in fields} for r in rows])
        pq.write_table(table, out_path)
    return SweepResult(rows=rows, summary=summarize(rows, combinations), combinations=combinations,
                       out=None if out_path is None else str(out_path), resumed=len(done), params=params)


#: Dask settings of the local cluster's workers (see :func:`_client`).
_QUIET_WORKERS = {"distributed.admin.tick.interval": "1s", "distributed.admin.system-monitor.interval": "5s",
                  "distributed.worker.memory.monitor-interval": "1s", "distributed.worker.profile.enabled": False}


def _client(scheduler: str | None, workers: int | None):
    """A Dask client: on an existing scheduler, or on a fresh local cluster (and the cluster, to close)."""
    try:
        from distributed import Client, LocalCluster
    except ImportError:  # pragma: no cover - a dependency of the package
        raise InputError("otg sweep needs dask[distributed] (pip install 'dask[distributed]')") from None
    if scheduler is not None:
        try:
            return Client(scheduler, timeout="5s"), None
        except (OSError, TimeoutError) as exc:
            raise InputError(f"--scheduler {scheduler}: cannot connect ({exc})") from None
    import dask

    n = workers or os.cpu_count() or 1
    # A worker's own housekeeping wakes its event loop every 20 ms (tick), 100 ms (memory monitor) and
    # 500 ms (system monitor), and its profiler samples every thread's stack every 10 ms; each wake-up takes
    # the GIL from the run.  On a 2-core machine that cost ~10% of a sweep's wall time against a plain
    # multiprocessing pool (benchmarks/bench_sweep.py); a sweep needs none of it that often.  The settings
    # travel to the worker processes with the cluster's config.
    with dask.config.set(_QUIET_WORKERS):
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                               silence_logs=40)
    return Client(cluster), cluster

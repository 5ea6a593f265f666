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
* **Nothing lost, nothing mixed.**  The table (``out``: CSV, or Parquet
  with ``.parquet``) is written to a temporary file beside it
  (:mod:`otg_games.outputs`), CSV rows synced to disk as chunks finish,
  and renamed into place when the sweep ends, also when it is interrupted
  (Ctrl-C: every finished run is kept, in either format).  A process
  killed outright leaves its finished CSV rows in the temporary
  ``.NAME.*.partial.csv`` beside, which ``resume`` accepts.  An existing
  ``out`` is refused unless ``resume`` names it (continue it) or ``force``
  (replace it); one sweep at a time writes a file (a lock beside it).
* **Resumed exactly.**  Every row carries the sweep's identity (a hash of
  the scenario's content, the case, the planner, the seed, the step budget
  and the swept parameters' names); ``resume=FILE`` (CSV or Parquet)
  accepts only a table of this very sweep, with every run at most once and
  none beyond ``runs``, keeps its rows and runs only what is missing (into
  ``out`` when given, FILE itself being left as it was).  The partial last
  line that a crash leaves is dropped, and said so in ``SweepResult.notes``.
  A run that raises is recorded (outcome ``error``, with its seed and
  message) and the sweep goes on.
"""

from __future__ import annotations

import contextlib
import csv
import hashlib
import itertools
import json
import logging
import math
import os
import tempfile
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable

import numpy as np

from abstraction import InputError, check_seed, check_whole_number
from otg_games.outputs import OutputError, OutputLock, atomic_path, check_output, fsync_file

__all__ = ["SweepResult", "SweepInterrupted", "ShippedScenario", "sweep", "sweep_identity", "run_chunk", "run_seed", "clopper_pearson", "summarize", "parse_param",
           "SWEEPABLE", "OUTCOMES", "ROW_FIELDS"]

#: Parameters a sweep may vary (each is a case parameter of ``simulate``).
SWEEPABLE: tuple[str, ...] = ("period", "count", "max_total", "schedule")
#: Every outcome a row can have ("error": the run raised).
OUTCOMES: tuple[str, ...] = ("reached", "blocked", "collision", "step_limit", "error")
#: The columns of every row, before the swept parameters.
ROW_FIELDS: tuple[str, ...] = ("combination", "run", "seed", "outcome", "steps", "path_length", "replans",
                               "planning_seconds", "message", "fallbacks")
#: The last column of every written row: the sweep's identity (:func:`sweep_identity`).
IDENTITY_FIELD = "sweep"


def run_seed(base_seed: int, run: int) -> int:
    """The seed of run ``run`` (0-based) of every combination.

    Parameters
    ----------
    base_seed : int
        The sweep's seed.
    run : int
        The run's index (0-based).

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
        The file's content.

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
        Successes among the trials.
    confidence : float
        The interval's confidence level.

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


def run_chunk(world_or_toml: "str | ShippedScenario", kind: str | None, planner: str, combination: int,
              params: dict[str, Any], runs: list[int], base_seed: int, max_steps: int) -> list[dict[str, Any]]:
    """Run some runs of one combination (what a worker executes); a run that raises becomes an ``error`` row.

    Parameters
    ----------
    world_or_toml : str or ShippedScenario
        A built-in world, a TOML path, or a scenario shipped by content
        (what :func:`sweep` sends, so that a worker on another machine needs
        no copy of the file).
    kind : str or None
        The case kind (None: the scenario's).
    planner : str
        ``wavefront``, ``astar`` or ``game``.
    combination : int
        Index of the combination.
    params : dict
        Its parameter values.
    runs : list of int
        Run indices.
    base_seed : int
        The sweep's seed (each run's own is :func:`run_seed`).
    max_steps : int
        The step budget of each run.

    Returns
    -------
    list of dict
        One row per run (:data:`ROW_FIELDS` and the parameters).
    """
    from otg_games.loop import simulate

    with _scenario_on_disk(world_or_toml) as source:
        return _run_runs(simulate, source, kind, planner, combination, params, runs, base_seed, max_steps)


@dataclass(frozen=True)
class ShippedScenario:
    """A TOML scenario travelling by content to the workers (a worker elsewhere has no such path).

    Attributes
    ----------
    name : str
        The file's name (its stem names the world, as the original's did).
    text : str
        The file's content.
    """

    name: str
    text: str


@contextlib.contextmanager
def _scenario_on_disk(source):
    """A path or name to resolve: a shipped scenario written to a private temporary folder for the runs."""
    if not isinstance(source, ShippedScenario):
        yield source
        return
    with tempfile.TemporaryDirectory(prefix="otg-sweep-") as folder:
        path = Path(folder) / source.name
        path.write_text(source.text, encoding="utf-8")
        yield str(path)


def _ship(world_or_toml: str):
    """What the workers get: a built-in world's name, or a TOML file's content (never its path)."""
    path = Path(world_or_toml)
    if path.suffix == ".toml" and path.is_file():
        return ShippedScenario(name=path.name, text=path.read_text(encoding="utf-8-sig"))
    return world_or_toml


def _run_runs(simulate, world_or_toml, kind, planner, combination, params, runs, base_seed, max_steps):
    """The runs of :func:`run_chunk` on a scenario that resolves here."""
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
    """A fresh :class:`~otg_games.verdicts.game_planner.GamePlanner` (its own counters) on this process's solved game."""
    from cases import resolve_scenario
    from otg_games.verdicts.game_planner import GamePlanner

    key = (hashlib.sha256(Path(world_or_toml).read_bytes()).hexdigest() if str(world_or_toml).endswith(".toml")
           and Path(world_or_toml).is_file() else world_or_toml, kind,
           tuple(sorted((k, str(v)) for k, v in params.items())))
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
        One row per run.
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
    notes: list[str] = field(default_factory=list)


def sweep_identity(world_or_toml: str, kind: str | None, planner: str, seed: int, max_steps: int,
                   names: list[str]) -> str:
    """The identity of a sweep, written into every row: what must match for ``resume`` to continue it.

    Parameters
    ----------
    world_or_toml : str
        A built-in world, or a TOML scenario (its content counts, not its path).
    kind : str or None
        The case kind.
    planner : str
        The planner.
    seed : int
        The base seed.
    max_steps : int
        The step budget of each run.
    names : list of str
        The swept parameters, in order.

    Returns
    -------
    str
        Twelve hex digits.
    """
    path = Path(world_or_toml)
    scenario = hashlib.sha256(path.read_bytes()).hexdigest() if path.suffix == ".toml" and path.is_file() \
        else world_or_toml
    text = json.dumps([scenario, kind, planner, int(seed), int(max_steps), list(names)])
    return hashlib.sha256(text.encode()).hexdigest()[:12]


def _typed(row: dict[str, Any]) -> dict[str, Any]:
    """A row read back from a table, its numbers as numbers."""
    for key in ("combination", "run", "seed"):
        row[key] = int(row[key])
    for key in ("steps", "replans", "fallbacks"):
        row[key] = int(float(row[key])) if row.get(key) not in (None, "") else None
    for key in ("path_length", "planning_seconds"):
        row[key] = float(row[key]) if row.get(key) not in (None, "") else None
    return row


def _read_table(path: Path, fields: list[str]) -> tuple[list[dict[str, Any]], list[str]]:
    """The rows of a sweep table (CSV or Parquet) and notes; InputError for anything that is not one."""
    notes: list[str] = []
    not_ours = f"--resume {path}: not a table written by otg sweep"
    if path.suffix == ".parquet":
        try:
            import pyarrow.parquet as pq

            table = pq.read_table(path)
        except ImportError:
            raise InputError("--resume of a .parquet table needs pyarrow (pip install pyarrow)") from None
        except Exception as exc:  # noqa: BLE001 - pyarrow raises many types for a file that is not Parquet
            raise InputError(f"{not_ours} ({type(exc).__name__}: {exc})") from None
        header = list(table.column_names)
        raw = table.to_pylist()
    else:
        try:
            text = path.read_bytes().decode("utf-8")
        except UnicodeDecodeError:
            raise InputError(f"{not_ours} (it is not text; a Parquet table must end in .parquet)") from None
        except OSError as exc:
            raise InputError(f"--resume {path}: {exc.strerror}") from None
        lines = text.splitlines(keepends=True)
        if lines and not lines[-1].endswith(("\n", "\r")):
            lines.pop()  # the partial last line of a sweep that was killed while writing it
            notes.append(f"{path}: dropped its partial last line (a sweep killed while writing it)")
        try:
            reader = csv.DictReader(lines)
            header = list(reader.fieldnames or [])
            raw = list(reader)
        except csv.Error as exc:
            raise InputError(f"{not_ours} ({exc})") from None
    if header != fields:
        raise InputError(f"{not_ours} with these settings: its columns are {', '.join(header) or '(none)'}, "
                         f"this sweep's {', '.join(fields)}")
    rows = []
    for i, row in enumerate(raw):
        try:
            rows.append(_typed(dict(row)))
        except (TypeError, ValueError, KeyError) as exc:
            raise InputError(f"{not_ours}: row {i + 1} does not parse ({exc})") from None
    return rows, notes


def _check_resumed(path: Path, rows: list[dict[str, Any]], identity: str, combinations: list[dict[str, Any]],
                   names: list[str], runs: int, seed: int) -> None:
    """Refuse a resumed table that is not exactly a part of this sweep."""
    seen: set[tuple[int, int]] = set()
    for row in rows:
        combo, run = int(row["combination"]), int(row["run"])
        if row.get("sweep") != identity or combo >= len(combinations) or row["seed"] != run_seed(seed, run) or any(
                str(row.get(n)) != str(combinations[combo][n]) for n in names):
            raise InputError(f"--resume {path} holds runs of another sweep (another scenario, case, planner, seed, "
                             "step budget or parameters)")
        if run >= runs:
            most = max(int(r["run"]) for r in rows) + 1
            raise InputError(f"--resume {path} holds {most} runs of a combination, more than --runs {runs}; "
                             f"give --runs {most} or more")
        if (combo, run) in seen:
            raise InputError(f"--resume {path} holds run {run} of combination {combo} twice: it is not one sweep's "
                             "table (two sweeps wrote it at once?)")
        seen.add((combo, run))


class SweepInterrupted(KeyboardInterrupt):
    """Ctrl-C during a sweep, after its finished runs were saved; the message says where."""


def sweep(world_or_toml: str, kind: str | None = None, *, runs: int = 100,
          params: dict[str, list[Any]] | None = None, planner: str = "wavefront", seed: int = 0,
          max_steps: int = 2000, out: str | os.PathLike | None = None, resume: str | os.PathLike | None = None,
          scheduler: str | None = None, workers: int | None = None, chunk: int = 25,
          progress: bool | Callable[[int, int, float], None] = False, force: bool = False) -> SweepResult:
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
        (:class:`~otg_games.verdicts.game_planner.GamePlanner`, the wavefront outside
        its winning region); each worker solves each combination once.  A
        combination no method can give a strategy for (for example a game
        too large) makes its runs ``error`` rows with the reason.
    seed : int
        The base seed.
    max_steps : int
        Step budget of each run.
    out : path-like, optional
        The table, ``.csv`` (synced as chunks finish) or ``.parquet``; renamed
        into place when the sweep ends or is interrupted.  Refused when it
        exists, unless it is ``resume`` or ``force`` is set.
    resume : path-like, optional
        A table (CSV or Parquet) of an interrupted run of this same sweep:
        its runs are kept, the missing ones run; the whole table goes to
        ``out`` (default: ``resume`` itself, replaced when complete).
    scheduler : str, optional
        Address of an existing Dask scheduler.
    workers : int, optional
        Local worker processes (default: the machine's cores).
    chunk : int
        Runs per task.
    progress : bool or callable
        True: a progress bar with the success rate so far; a callable is
        called with (runs done, runs in all, success rate).
    force : bool
        Replace an existing ``out`` (that is not ``resume``).

    Returns
    -------
    SweepResult

    Raises
    ------
    InputError
        For bad settings (checked before any run), or a resume file of
        another sweep.
    OutputError
        When ``out`` exists (without ``force``), another sweep is writing it,
        or the system refuses the write.
    SweepInterrupted
        On Ctrl-C, after the finished runs were written to ``out``.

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
    fields = list(ROW_FIELDS) + names + [IDENTITY_FIELD]
    identity = sweep_identity(world_or_toml, kind, planner, seed, max_steps, names)
    done: list[dict[str, Any]] = []
    notes: list[str] = []
    resume_path = None if resume is None else Path(resume)
    if resume_path is not None:
        if resume_path.suffix not in (".csv", ".parquet"):
            raise InputError(f"--resume must be a .csv or .parquet table, got {resume_path.name!r}")
        if not resume_path.is_file():
            raise InputError(f"--resume {resume_path}: no such file")
        if out_path is None:
            out_path = resume_path
    if out_path is not None and (resume_path is None or out_path.resolve() != resume_path.resolve()):
        check_output(out_path, "--out", force=force)
    lock = None if out_path is None else OutputLock(out_path, "--out")
    if lock is not None:
        lock.acquire()  # before reading a table we are about to replace: no other sweep writes it meanwhile
    try:
        if resume_path is not None:
            done, notes = _read_table(resume_path, fields)
            _check_resumed(resume_path, done, identity, combinations, names, runs, seed)
            for row in done:
                row.pop(IDENTITY_FIELD, None)
        have = {(int(r["combination"]), int(r["run"])) for r in done}
        jobs = [(c, [r for r in range(lo, min(runs, lo + chunk)) if (c, r) not in have])
                for c in range(len(combinations)) for lo in range(0, runs, chunk)]
        jobs = [(c, rs) for c, rs in jobs if rs]
        rows = _run_jobs(jobs, done, fields, identity, out_path, world_or_toml, kind, planner, combinations,
                         seed, max_steps, runs, scheduler, workers, progress)
    finally:
        if lock is not None:
            lock.release()
    rows.sort(key=lambda r: (int(r["combination"]), int(r["run"])))
    return SweepResult(rows=rows, summary=summarize(rows, combinations), combinations=combinations,
                       out=None if out_path is None else str(out_path), resumed=len(done), params=params, notes=notes)


class _Table:
    """The sweep's table being written: a temporary file beside ``out``, renamed into place by :meth:`close`."""

    def __init__(self, out_path: Path | None, fields: list[str], identity: str) -> None:
        self.out_path, self.fields, self.identity = out_path, fields, identity
        self._atomic = None
        self._fh = None
        self._writer = None
        if out_path is None:
            return
        self._atomic = atomic_path(out_path, "--out")
        self.tmp = self._atomic.__enter__()
        if out_path.suffix == ".csv":
            self._fh = open(self.tmp, "w", newline="", encoding="utf-8")
            self._writer = csv.DictWriter(self._fh, fieldnames=fields, extrasaction="ignore")
            self._writer.writeheader()

    def add(self, batch: list[dict[str, Any]]) -> None:
        """Write finished rows (a CSV syncs them at once; a Parquet table is written at the end)."""
        if self._writer is None:
            return
        try:
            self._writer.writerows([{**r, IDENTITY_FIELD: self.identity} for r in batch])
            fsync_file(self._fh)
        except OSError as exc:
            self.abandon()
            raise OutputError(f"cannot write --out {self.out_path}: {exc.strerror}") from None

    def close(self, rows: list[dict[str, Any]]) -> None:
        """Complete the table (every row in ``rows``) and rename it into place."""
        if self._atomic is None:
            return
        atomic, self._atomic = self._atomic, None
        try:
            if self._fh is not None:
                self._fh.close()
            else:
                import pyarrow as pa
                import pyarrow.parquet as pq

                ordered = sorted(rows, key=lambda r: (int(r["combination"]), int(r["run"])))
                table = pa.Table.from_pylist([{**{k: r.get(k) for k in self.fields}, IDENTITY_FIELD: self.identity}
                                              for r in ordered])
                pq.write_table(table, self.tmp)
        except BaseException as exc:
            atomic.__exit__(type(exc), exc, exc.__traceback__)
            raise
        atomic.__exit__(None, None, None)

    def abandon(self) -> None:
        """Drop the temporary file (the target keeps its old content)."""
        if self._fh is not None:
            self._fh.close()
            self._fh = None
        if self._atomic is not None:
            atomic, self._atomic = self._atomic, None
            self.tmp.unlink(missing_ok=True)
            del atomic


def _run_jobs(jobs, done, fields, identity, out_path, world_or_toml, kind, planner, combinations, seed, max_steps,
              runs, scheduler, workers, progress) -> list[dict[str, Any]]:
    """Run the missing chunks on Dask, writing the table as they finish; on Ctrl-C keep what finished."""
    table = _Table(out_path, fields, identity)
    rows = list(done)
    table.add(done)
    total = runs * len(combinations)
    bar = None
    if progress is True:
        from otg_games.progress import start_progress

        bar = start_progress(total, "runs")
        bar.update(len(done))
    report = progress if callable(progress) else None
    client = cluster = None
    try:
        if jobs:
            client, cluster = _client(scheduler, workers)
            from distributed import as_completed

            shipped = _ship(world_or_toml)  # the content, not the path: a worker may run on another machine
            futures = [client.submit(run_chunk, shipped, kind, planner, c, combinations[c], rs, seed, max_steps,
                                     pure=False) for c, rs in jobs]
            for future in as_completed(futures):
                batch = future.result()
                rows.extend(batch)
                table.add(batch)
                rate = sum(r["outcome"] == "reached" for r in rows) / len(rows)
                if bar is not None:
                    bar.update(len(batch))
                    bar.set_postfix(success=f"{rate:.3f}")
                if report is not None:
                    report(len(rows), total, rate)
    except KeyboardInterrupt:
        _quiet_dask()
        _close(client, cluster)
        client = cluster = None
        table.close(rows)
        kept = f"; {len(rows)} finished runs kept in {out_path} (continue with --resume {out_path})" \
            if out_path is not None else ""
        raise SweepInterrupted(f"interrupted{kept}") from None
    except OutputError:
        table.abandon()
        raise
    except BaseException:
        table.close(rows)  # a failure of the cluster: the finished runs are still results
        raise
    finally:
        if bar is not None:
            bar.close()
        _close(client, cluster)
    table.close(rows)
    return rows


def _quiet_dask() -> None:
    """Silence Dask's shutdown logging after Ctrl-C (its tracebacks would follow our one line)."""
    for name in ("distributed", "tornado", "asyncio"):
        logging.getLogger(name).setLevel(logging.CRITICAL)


def _close(client, cluster) -> None:
    """Close a client and its local cluster, if any."""
    if client is not None:
        client.close()
    if cluster is not None:
        cluster.close()


#: Dask settings of the local cluster's workers (see :func:`_client`).
_QUIET_WORKERS = {"distributed.admin.tick.interval": "1s", "distributed.admin.system-monitor.interval": "5s",
                  "distributed.worker.memory.monitor-interval": "1s", "distributed.worker.profile.enabled": False}


def _reachable(scheduler: str) -> None:
    """Refuse a tcp:// scheduler address nothing listens at, before Dask tries (its errors name the wrong cause)."""
    from urllib.parse import urlsplit

    if not scheduler.startswith("tcp://"):
        return
    try:
        parts = urlsplit(scheduler)
        host, port = parts.hostname, parts.port
    except ValueError as exc:
        raise InputError(f"--scheduler {scheduler}: not a Dask scheduler address ({exc})") from None
    if not host or port is None:
        raise InputError(f"--scheduler {scheduler}: give host and port, for example tcp://127.0.0.1:8786")
    import socket

    try:
        socket.create_connection((host, port), timeout=5).close()
    except OSError as exc:
        raise InputError(f"--scheduler {scheduler}: cannot connect ({exc.strerror or exc or 'timed out'})") from None


def _client(scheduler: str | None, workers: int | None):
    """A Dask client: on an existing scheduler, or on a fresh local cluster (and the cluster, to close)."""
    try:
        from distributed import Client, LocalCluster
    except ImportError:  # pragma: no cover - a dependency of the package
        raise InputError("otg sweep needs dask[distributed] (pip install 'dask[distributed]')") from None
    if scheduler is not None:
        _reachable(scheduler)
        try:
            return Client(scheduler, timeout="5s"), None
        except (OSError, TimeoutError) as exc:
            raise InputError(f"--scheduler {scheduler}: cannot connect ({exc})") from None
        except ValueError as exc:  # an address Dask cannot parse (an unknown scheme, a port that is no number)
            raise InputError(f"--scheduler {scheduler}: not a Dask scheduler address ({exc}); "
                             "for example tcp://127.0.0.1:8786") from None
        except (MemoryError, Exception) as exc:  # noqa: BLE001 - something answers there that speaks no Dask
            _quiet_dask()
            raise InputError(f"--scheduler {scheduler}: what answers there is not a Dask scheduler "
                             f"({type(exc).__name__})") from None
    import dask

    n = workers or os.cpu_count() or 1
    # A worker's own housekeeping wakes its event loop every 20 ms (tick), 100 ms (memory monitor) and
    # 500 ms (system monitor), and its profiler samples every thread's stack every 10 ms; each wake-up takes
    # the GIL from the run.  On a 2-core machine that cost ~10% of a sweep's wall time against a plain
    # multiprocessing pool (benchmarks/bench_sweep.py); a sweep needs none of it that often.  The settings
    # travel to the worker processes with the cluster's config.
    # no dashboard; the scheduler's own HTTP server still takes a port, and when another cluster on the machine
    # holds its default (8787) Dask warns on stderr and takes another: nothing for the user, so not shown
    with dask.config.set(_QUIET_WORKERS), warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="Port .* is already in use", category=UserWarning)
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                               silence_logs=40)
    return Client(cluster), cluster

"""Sweeps: deterministic whatever the workers and chunks, exact intervals, failures kept, resumable."""

from __future__ import annotations

import csv
import json

import pytest

from otg_games.cli import main
from otg_games.probability.sweep import clopper_pearson, parse_param, run_chunk, run_seed, summarize, sweep

KEY = ("combination", "run", "seed", "outcome", "steps", "path_length", "replans", "message", "count")


def _keyed(rows):
    return [tuple(str(r.get(k)) for k in KEY) for r in rows]


def test_clopper_pearson_matches_known_values():
    assert [round(x, 4) for x in clopper_pearson(0, 10)] == [0.0, 0.3085]
    assert [round(x, 4) for x in clopper_pearson(10, 10)] == [0.6915, 1.0]
    assert [round(x, 4) for x in clopper_pearson(5, 10)] == [0.1871, 0.8129]


def test_the_same_rows_for_any_number_of_workers_and_any_chunking(tmp_path):
    params = {"count": [1, 3]}
    one = sweep("paper-2d", "3", runs=8, params=params, workers=1, chunk=8, seed=5)
    two = sweep("paper-2d", "3", runs=8, params=params, workers=2, chunk=3, seed=5, out=tmp_path / "r.csv")
    assert _keyed(one.rows) == _keyed(two.rows)
    assert [r["seed"] for r in one.rows[:8]] == [run_seed(5, i) for i in range(8)]
    assert [s["runs"] for s in one.summary] == [8, 8]
    with (tmp_path / "r.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert {"seed", "outcome", "steps", "path_length", "count"} <= set(rows[0]) and len(rows) == 16


def test_a_resumed_sweep_keeps_the_finished_runs_and_runs_the_rest(tmp_path):
    full = sweep("paper-2d", "2a", runs=6, workers=1, chunk=2, out=tmp_path / "full.csv")
    lines = (tmp_path / "full.csv").read_text().splitlines()
    partial = tmp_path / "partial.csv"
    partial.write_text("\n".join(lines[:4]) + "\n")           # the header and 3 finished runs
    resumed = sweep("paper-2d", "2a", runs=6, workers=1, chunk=2, resume=partial)
    assert resumed.resumed == 3
    assert _keyed(resumed.rows) == _keyed(full.rows)
    assert len(partial.read_text().splitlines()) == 7
    with pytest.raises(ValueError, match="another sweep"):
        sweep("paper-2d", "2a", runs=6, workers=1, seed=9, resume=partial)


def test_a_failing_run_is_a_row_with_its_seed_and_message():
    rows = run_chunk("nowhere-world", None, "wavefront", 0, {}, [0, 1], 0, 10)
    assert [r["outcome"] for r in rows] == ["error", "error"]
    assert rows[0]["seed"] == run_seed(0, 0) and "unknown world" in rows[0]["message"]
    summary = summarize(rows, [{}])[0]
    assert summary["outcomes"]["error"] == 2 and summary["success_rate"] == 0.0


def test_parquet_rows_and_the_cli(tmp_path, capsys):
    pyarrow = pytest.importorskip("pyarrow.parquet")
    out = tmp_path / "runs.parquet"
    assert main(["sweep", "paper-2d", "--case", "static", "--runs", "3", "--workers", "1", "--out", str(out),
                 "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary[0]["success_rate"] == 1.0 and summary[0]["ci_low"] > 0.29 and summary[0]["steps"]["median"] == 43
    table = pyarrow.read_table(out)
    assert table.num_rows == 3 and {"seed", "outcome", "steps", "path_length"} <= set(table.column_names)


@pytest.mark.parametrize("argv, words", [
    (["sweep", "paper-2d", "--param", "colour=1"], "cannot be swept"),
    (["sweep", "paper-2d", "--param", "count=0"], "whole numbers >= 1"),
    (["sweep", "paper-2d", "--param", "count=1", "--param", "count=2"], "given twice"),
    (["sweep", "paper-2d", "--out", "runs.txt"], ".csv"),
    (["sweep", "paper-2d", "--workers", "2", "--scheduler", "tcp://127.0.0.1:1"], "has its own workers"),
    (["sweep", "paper-2d", "--case", "2a", "--param", "max_total=3"], "does not apply to case 2a"),
])
def test_bad_sweeps_exit_2_before_any_run(capsys, argv, words):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert words in err and err.count("\n") == 1


def test_parse_param():
    assert parse_param("schedule=constant,paper") == ("schedule", ["constant", "paper"])


def test_a_sweep_runs_on_an_existing_scheduler_by_address():
    from distributed import LocalCluster

    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        remote = sweep("paper-2d", "static", runs=4, chunk=2, scheduler=cluster.scheduler_address)
    local = sweep("paper-2d", "static", runs=4, chunk=4, workers=1)
    assert _keyed(remote.rows) == _keyed(local.rows)
    with pytest.raises(ValueError, match="cannot connect"):
        sweep("paper-2d", "static", runs=1, scheduler="tcp://127.0.0.1:1")


def test_the_game_planner_solves_each_combination_once_per_process(monkeypatch):
    """Two chunks of case 1 (count 1): one solve; every run plays the strategy (no fallback) and reaches."""
    import otg_games.probability.sweep as sweep_module
    from otg_games.verdicts.game_planner import GamePlanner

    calls = []
    original = GamePlanner.for_case.__func__
    monkeypatch.setattr(sweep_module, "_VERDICTS", {})
    monkeypatch.setattr(GamePlanner, "for_case", classmethod(lambda cls, w, s, **k: calls.append(1) or
                                                             original(cls, w, s, **k)))
    rows = run_chunk("paper-2d", "1", "game", 0, {"count": 1}, [0, 1], 0, 2000)
    rows += run_chunk("paper-2d", "1", "game", 0, {"count": 1}, [2], 0, 2000)
    assert len(calls) == 1
    assert [r["outcome"] for r in rows] == ["reached"] * 3 and all(r["fallbacks"] == 0 for r in rows)


def test_a_combination_without_a_strategy_gives_error_rows_with_the_reason(monkeypatch):
    import otg_games.probability.sweep as sweep_module

    from cases import get_case_kind

    monkeypatch.setattr(sweep_module, "_VERDICTS", {})
    # with only the face product, paper-3d-b case 4 is unknown: its game would not fit
    kind = get_case_kind("4")
    monkeypatch.setattr(kind, "methods", ("face-product",))  # only the product game, which would not fit
    rows = run_chunk("paper-3d-b", "4", "game", 0, {}, [0, 1], 0, 5)
    assert [r["outcome"] for r in rows] == ["error", "error"]
    assert "GameTooLargeError" in rows[0]["message"] or "too large" in rows[0]["message"].lower()


def test_an_existing_table_is_refused_unless_resumed_or_forced(tmp_path, capsys):
    out = tmp_path / "t.csv"
    base = ["sweep", "paper-2d", "--case", "2a", "--runs", "2", "--workers", "1", "--out", str(out)]
    assert main(base + ["--param", "count=1,3"]) == 0
    before = out.read_text()
    capsys.readouterr()
    assert main(base + ["--param", "period=1,2"]) == 2
    assert "exists" in capsys.readouterr().err and out.read_text() == before
    assert main(base + ["--param", "period=1,2", "--force"]) == 0
    with out.open() as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 4 and "period" in rows[0] and "count" not in rows[0]


def test_resume_into_another_file_writes_every_run_there_and_leaves_the_source(tmp_path):
    full = sweep("paper-2d", "2a", runs=4, workers=1, chunk=2, out=tmp_path / "full.csv")
    lines = (tmp_path / "full.csv").read_text().splitlines()
    part = tmp_path / "part.csv"
    part.write_text("\n".join(lines[:3]) + "\n")
    res = sweep("paper-2d", "2a", runs=4, workers=1, chunk=2, resume=part, out=tmp_path / "b.csv")
    assert res.resumed == 2 and _keyed(res.rows) == _keyed(full.rows)
    assert len((tmp_path / "b.csv").read_text().splitlines()) == 5 and len(part.read_text().splitlines()) == 3


def test_resume_counts_exactly_and_refuses_what_is_not_this_sweep(tmp_path):
    src = tmp_path / "s.csv"
    sweep("paper-2d", "static", runs=4, workers=1, out=src)
    text = src.read_text()
    with pytest.raises(ValueError, match="more than --runs 2"):
        sweep("paper-2d", "static", runs=2, workers=1, resume=src)
    twice = tmp_path / "twice.csv"
    twice.write_text(text + text.splitlines(keepends=True)[1])
    with pytest.raises(ValueError, match="twice"):
        sweep("paper-2d", "static", runs=4, workers=1, resume=twice)
    with pytest.raises(ValueError, match="another sweep"):
        sweep("paper-2d", "static", runs=4, workers=1, max_steps=99, resume=src)
    for name, content in [("foreign.csv", b"a,b\n1,2\n"), ("binary.csv", bytes(range(256))), ("empty.csv", b"")]:
        (tmp_path / name).write_bytes(content)
        with pytest.raises(ValueError, match="not a table written by otg sweep"):
            sweep("paper-2d", "static", runs=4, workers=1, resume=tmp_path / name)


def test_the_partial_last_line_of_a_killed_sweep_is_dropped_and_run_again(tmp_path):
    src = tmp_path / "s.csv"
    full = sweep("paper-2d", "static", runs=3, workers=1, out=src)
    text = src.read_text()
    src.write_text(text[: text.rindex("\n", 0, len(text) - 1) + 12])   # a crash in the middle of the last row
    res = sweep("paper-2d", "static", runs=3, workers=1, resume=src)
    assert res.resumed == 2 and any("partial last line" in n for n in res.notes)
    assert _keyed(res.rows) == _keyed(full.rows) and len(src.read_text().splitlines()) == 4


@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_an_interrupted_sweep_keeps_every_finished_run_and_resumes(tmp_path, suffix):
    if suffix == ".parquet":
        pytest.importorskip("pyarrow")
    from otg_games.probability.sweep import SweepInterrupted

    out = tmp_path / f"runs{suffix}"

    def stop_after_first_chunk(done, total, rate):
        raise KeyboardInterrupt

    with pytest.raises(SweepInterrupted, match="2 finished runs kept"):
        sweep("paper-2d", "static", runs=6, workers=1, chunk=2, out=out, progress=stop_after_first_chunk)
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]   # no temporary file, no lock left
    res = sweep("paper-2d", "static", runs=6, workers=1, chunk=2, resume=out)
    assert res.resumed == 2 and [s["runs"] for s in res.summary] == [6]
    again = sweep("paper-2d", "static", runs=6, workers=1, chunk=2, resume=out)
    assert again.resumed == 6


def test_one_sweep_at_a_time_writes_a_table(tmp_path):
    from otg_games.outputs import OutputError, OutputLock

    out = tmp_path / "runs.csv"
    with OutputLock(out, "--out"):
        with pytest.raises(OutputError, match="being written by another process"):
            sweep("paper-2d", "static", runs=1, workers=1, out=out)
    assert not out.exists()


def test_a_toml_scenario_travels_by_content_not_by_path(tmp_path, monkeypatch):
    """A worker elsewhere has no copy of the file: the sweep ships its text, and the world keeps its name."""
    from otg_games.probability.sweep import ShippedScenario, _ship

    scenario = tmp_path / "corridor.toml"
    scenario.write_text('[world]\nbounds = [[0, 4], [0, 2.4]]\nstart = [0.2, 0.2]\ngoal = [3.8, 0.2]\n')
    shipped = _ship(str(scenario))
    assert shipped == ShippedScenario(name="corridor.toml", text=scenario.read_text())
    elsewhere = tmp_path / "worker"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)  # the path means nothing here
    rows = run_chunk(shipped, None, "wavefront", 0, {}, [0, 1], 0, 100)
    assert [r["outcome"] for r in rows] == ["reached", "reached"]
    assert _ship("paper-2d") == "paper-2d"

"""The bad-input catalogue (tests/data/bad/): one clear line, exit 2, no traceback, nothing written, quickly."""

from __future__ import annotations

import time
from pathlib import Path

import pytest

from cases import load_scenario
from otg_games.cli import main

BAD = Path(__file__).resolve().parent / "data" / "bad"
TOMLS = sorted(p for p in BAD.glob("*.toml") if not p.name.startswith(("ok-", "cli-")))
COMMANDS = [line.split("=>") for line in (BAD / "cli.txt").read_text().splitlines()
            if line.strip() and not line.startswith("#")]


def expected(path: Path) -> str:
    first = path.read_text(encoding="utf-8-sig").splitlines()[0]
    assert first.startswith("# expect: "), f"{path.name} must start with '# expect: <message>'"
    return first[len("# expect: "):]


def run_cli(argv: list[str], capsys, tmp_path: Path, monkeypatch) -> tuple[int, str, float]:
    monkeypatch.chdir(tmp_path)
    t0 = time.perf_counter()
    code = main(argv)
    seconds = time.perf_counter() - t0
    err = capsys.readouterr().err
    assert list(tmp_path.iterdir()) == [], f"{argv} wrote {list(tmp_path.iterdir())}"
    return code, err, seconds


@pytest.mark.parametrize("path", TOMLS, ids=[p.stem for p in TOMLS])
@pytest.mark.parametrize("command", ["simulate", "solve"])
def test_bad_scenario_files(path, command, capsys, tmp_path, monkeypatch):
    code, err, seconds = run_cli([command, str(path)], capsys, tmp_path, monkeypatch)
    assert code == 2
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert expected(path) in err
    assert seconds < 10


@pytest.mark.parametrize("args, message", COMMANDS, ids=[a.strip() for a, _ in COMMANDS])
def test_bad_command_lines(args, message, capsys, tmp_path, monkeypatch):
    argv = args.replace("{bad}", str(BAD)).split()
    code, err, seconds = run_cli(argv, capsys, tmp_path, monkeypatch)
    assert code == 2, err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert message.strip() in err
    assert not err.startswith("otg: error: otg ")  # no doubled prefix
    assert seconds < 10


def test_a_byte_order_mark_is_accepted():
    assert load_scenario(BAD / "ok-byte-order-mark.toml").world.grid.shape == (10, 6)


def test_counts_beyond_the_region_do_not_hang(capsys):
    """count 10^9 over a two-cell region: the subsets stop at the region's size."""
    doorway = Path(__file__).resolve().parent / "data" / "doorway-2a.toml"
    t0 = time.perf_counter()
    assert main(["solve", str(doorway), "--count", "1000000000"]) == 1  # the doorway fills: not winnable
    assert time.perf_counter() - t0 < 10
    assert "NOT winnable" in capsys.readouterr().out


def test_output_piped_into_a_closed_reader_is_not_a_traceback(monkeypatch):
    """Like `otg worlds | head -c 0`: the reader is gone before the first line is written."""
    import os
    import sys

    read_end, write_end = os.pipe()
    os.close(read_end)
    closed = os.fdopen(write_end, "w", buffering=1)
    monkeypatch.setattr(sys, "stdout", closed)
    try:
        assert main(["worlds"]) == 1      # stopped quietly: no BrokenPipeError escapes
    finally:
        monkeypatch.undo()
        try:
            closed.close()
        except OSError:
            pass


def test_points_on_grid_lines_go_to_the_upper_cell():
    from cases import get_world

    for name in ("paper-2d", "paper-3d-a", "paper-3d-b"):
        grid = get_world(name).grid
        for axis in range(grid.ndim):
            for k in range(1, grid.shape[axis]):
                point = grid.lo + grid.h
                point = point.copy()
                point[axis] = grid.lo[axis] + k * grid.cell_width
                assert grid.point_to_index(point)[axis] == k, (name, axis, k)


def test_library_entry_points_refuse_bad_seeds_and_budgets():
    from abstraction import InputError
    from cases import get_world, paper_case
    from otg_games import find_counterexample, run_on_the_go

    world = get_world("paper-2d")
    for seed in (-1, "abc", 1.5, True):
        with pytest.raises(InputError, match="seed"):
            run_on_the_go(world, paper_case("1"), seed=seed)
    with pytest.raises(InputError, match="max_moves must be at least 1"):
        find_counterexample(world, paper_case("2a", count=1), max_moves=0)
    with pytest.raises(InputError, match="2D but paper-3d-a is 3D"):
        run_on_the_go(get_world("paper-3d-a"), paper_case("4"))


def test_a_walled_off_goal_is_said_plainly():
    from cases import build_case_spec, build_world
    from otg_games import find_counterexample

    w = build_world([[0, 2.0], [0, 1.2]], 0.2, [0.2, 0.2], [1.8, 0.2], [[[0.8, 1.2], [0.0, 1.2]]])
    cx = find_counterexample(w, build_case_spec(w, "static"))
    assert "static obstacles wall it off" in cx.describe()


def test_huge_counts_and_caps_mean_every_cell_and_answer_at_once(tmp_path):
    """count 10^8 (2a) and max_total 10^9 (2b) over a region of a few hundred cells: the same as "all of them"."""
    from cases import build_case, build_case_spec, build_world
    from otg_games.verdicts.verdict import solve_case

    w = build_world([[0, 4.0], [0, 3.2]], 0.2, [0.2, 0.2], [3.8, 3.0], [[[1.2, 1.6], [0.0, 2.4]]])
    region = [[2.0, 3.2], [0.8, 2.4]]
    room = int(build_case(w, build_case_spec(w, "2a", region=region, count=1)).region_cells.sum())
    for kind, huge, every in [("2a", dict(count=10**8), dict(count=room)),
                              ("2b", dict(count=1, max_total=10**9), dict(count=1, max_total=room))]:
        t0 = time.perf_counter()
        big = solve_case(w, build_case_spec(w, kind, region=region, **huge))
        assert time.perf_counter() - t0 < 30
        same = solve_case(w, build_case_spec(w, kind, region=region, **every))
        assert (big.winnable, big.worst_case_steps) == (same.winnable, same.worst_case_steps)


def test_a_mover_step_past_its_region_reaches_all_of_it(recwarn):
    """step = [1e300, 1e300]: no overflow, no warning, and the answer of a step that spans the region."""
    from cases import build_case_spec, build_world
    from otg_games.verdicts.verdict import solve_case

    w = build_world([[0, 2.0], [0, 1.6]], 0.2, [0.6, 1.4], [1.4, 0.2])
    mover = {"box": [[0.8, 1.0], [1.0, 1.2]], "region": [[0.4, 2.0], [0.6, 1.2]]}
    huge = solve_case(w, build_case_spec(w, "4", movers=[dict(mover, step=[1e300, 1e300])]))
    spans = solve_case(w, build_case_spec(w, "4", movers=[dict(mover, step=[1.6, 0.6])]))
    assert (huge.winnable, huge.worst_case_steps) == (spans.winnable, spans.worst_case_steps)
    assert not [w for w in recwarn if issubclass(w.category, RuntimeWarning)]


def test_warnings_raised_before_an_input_error_do_not_precede_its_one_line(capsys, monkeypatch):
    """numpy's notes printed before the error line (issue 26): an error's line stands alone."""
    import warnings

    import otg_games.cli as cli

    def noisy(args):
        warnings.warn("overflow encountered in cast", RuntimeWarning)
        raise cli.InputError("the one line")

    monkeypatch.setitem(cli.COMMANDS, "worlds", noisy)
    assert main(["worlds"]) == 2
    err = capsys.readouterr().err
    assert err == "otg: error: the one line\n"

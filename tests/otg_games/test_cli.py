"""The otg command line: it runs, and bad input exits 2 with one line."""

import json
import subprocess
import sys

import pytest

from otg_games.cli import main


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_simulate_json_has_the_fields(capsys, tmp_path):
    code, out, err = run(capsys, "simulate", "paper-2d", "--case", "4", "--seed", "7", "--json",
                         "--trace", str(tmp_path / "t.json"))
    assert code == 0, err
    data = json.loads(out)
    for key in ("outcome", "steps", "replans", "path_length", "seconds", "seed"):
        assert key in data
    assert data["seed"] == 7 and data["outcome"] == "reached"
    trace = json.loads((tmp_path / "t.json").read_text())
    assert len(trace["cells"]) == data["steps"] + 1


def test_simulate_summary_line(capsys):
    code, out, _ = run(capsys, "simulate", "paper-2d", "--planner", "astar")
    assert code == 0 and out.count("\n") == 1 and "reached" in out


def test_demo_prints_a_table(capsys):
    code, out, _ = run(capsys, "demo")
    assert code == 0
    lines = out.strip().splitlines()
    assert lines[0].split()[:3] == ["world", "case", "outcome"]
    assert len(lines) == 10 and all("reached" in line for line in lines[1:])


def test_worlds(capsys):
    code, out, _ = run(capsys, "worlds", "--json")
    assert code == 0 and {w["name"] for w in json.loads(out)} == {"paper-2d", "paper-3d-a", "paper-3d-b"}


@pytest.mark.parametrize(
    "argv, words",
    [
        (["simulate", "atlantis"], "unknown world 'atlantis'"),
        (["simulate", "paper-2d", "--case", "9"], "invalid choice"),
        (["simulate", "paper-2d", "--seed", "x"], "--seed must be a whole number"),
        (["simulate", "paper-2d", "--period", "0"], "positive whole number"),
        (["simulate", "missing.toml"], "cannot read missing.toml"),
        ([], "required: COMMAND"),
        (["fly"], "invalid choice"),
    ],
)
def test_bad_input_exits_2_with_one_line(capsys, argv, words):
    code, out, err = run(capsys, *argv)
    assert code == 2
    assert err.count("\n") == 1 and words in err and "Traceback" not in err


def test_bad_toml_exits_2(capsys, tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text("[world]\nbounds = [[0, 1], [0, 1]]\nstart = [0.1, 0.1]\ngoal = [0.9, 0.9]\nh = 0\n")
    code, _, err = run(capsys, "simulate", str(path))
    assert code == 2 and "h (the cell half-width) must be positive" in err


def test_console_script_runs_as_a_process():
    proc = subprocess.run([sys.executable, "-m", "otg_games.cli", "simulate", "nowhere"],
                          capture_output=True, text=True)
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr


def test_plot_redraws_a_saved_trace(tmp_path, capsys):
    trace = tmp_path / "run.json"
    assert main(["simulate", "paper-2d", "--case", "4", "--trace", str(trace)]) == 0
    assert main(["plot", str(trace), "--png", str(tmp_path / "last.png"), "--gif", str(tmp_path / "run.gif")]) == 0
    assert (tmp_path / "last.png").stat().st_size > 1000 and (tmp_path / "run.gif").stat().st_size > 1000
    capsys.readouterr()
    assert main(["plot", str(trace)]) == 2
    assert "needs --png" in capsys.readouterr().err
    door = tmp_path / "door.json"
    assert main(["counterexample", "tests/data/doorway-2a.toml", "--out", str(door)]) == 0
    capsys.readouterr()
    assert main(["plot", str(door), "--png", str(tmp_path / "door.png")]) == 2
    assert "give its TOML with --world" in capsys.readouterr().err
    assert main(["plot", str(door), "--world", "tests/data/doorway-2a.toml", "--png", str(tmp_path / "door.png")]) == 0


def test_human_output_names_cells_by_coordinates_and_counts_right(capsys):
    assert main(["counterexample", "tests/data/doorway-2a.toml"]) == 0
    out = capsys.readouterr().out
    assert "after 2 moves in a cycle of 2 moves" in out and "(1.8, 1.4) [4, 3]" in out
    assert main(["simulate", "paper-2d", "--case", "1", "--count", "1", "--planner", "game"]) == 0
    out = capsys.readouterr().out
    assert "periods by the winning strategy and 0 wavefront fallbacks" in out


def test_version_and_help_show_defaults_and_exit_codes(capsys):
    import pytest

    with pytest.raises(SystemExit) as done:
        main(["--version"])
    assert done.value.code == 0 and "otg-games" in capsys.readouterr().out
    with pytest.raises(SystemExit):
        main(["simulate", "--help"])
    text = capsys.readouterr().out
    assert "(default: wavefront)" in text and "exit codes: 0 success" in text and "(default: None)" not in text


def test_solve_export_writes_a_parity_game_other_solvers_can_check(tmp_path, capsys):
    from pathlib import Path

    import numpy as np

    from solvers import read_pgsolver, solve_parity

    scenario = str(Path(__file__).resolve().parents[1] / "data" / "doorway-2a.toml")
    pg = tmp_path / "game.pg"
    assert main(["solve", scenario, "--count", "1", "--method", "face-product", "--export", str(pg), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["export"] == [str(pg), str(pg) + ".sol"]
    game, priority = read_pgsolver(pg)
    lines = (tmp_path / "game.pg.sol").read_text().splitlines()
    assert lines[0] == f"paritysol {game.n_vertices - 1};"
    winner = np.array([int(line.split()[1].rstrip(";")) for line in lines[1:]])
    assert np.array_equal(solve_parity(game, priority).winner, winner)
    for line in lines[1:]:
        parts = line.rstrip(";").split()
        if len(parts) == 3:  # the winner's own vertex: its move is an edge of the game
            v, succ = int(parts[0]), int(parts[2])
            assert succ in game.successors(v).tolist()
    assert main(["solve", scenario, "--export", str(pg)]) == 2
    assert "add --method face-product" in capsys.readouterr().err


def test_verdicts_table_decides_the_paper_experiments(capsys):
    argv = ["verdicts", "--world", "paper-2d", "--schedule", "constant", "--json"]
    assert main(argv + ["--case", "static", "--case", "1", "--case", "2b"]) == 0
    rows = {row["case"]: row for row in json.loads(capsys.readouterr().out)}
    assert set(rows) == {"static", "1", "2b"}
    assert (rows["static"]["verdict"], rows["static"]["worst_case_steps"]) == ("winnable", 43)
    assert (rows["1"]["verdict"], rows["1"]["worst_case_steps"], rows["1"]["method"]) == ("winnable", 48, "most-vital")
    assert rows["2b"]["verdict"] == "not winnable" and rows["2b"]["method"] == "timed-cut"
    for row in rows.values():
        assert row["peak_mib"] > 0 and row["seconds"] >= 0
    assert main(["verdicts", "--world", "nowhere"]) == 2
    assert "unknown world 'nowhere'" in capsys.readouterr().err
    assert main(["verdicts", "--case", "5"]) == 2
    assert "unknown case '5'" in capsys.readouterr().err


def test_solve_json_says_unknown_with_the_reason_and_exits_1(capsys):
    """paper-3d-b case 4 under a ceiling of 0.2 GiB: joint-routes, which decides it, does not fit (said)."""
    assert main(["solve", "paper-3d-b", "--case", "4", "--max-gib", "0.2", "--json"]) == 1
    out = json.loads(capsys.readouterr().out)
    assert out["winnable"] is None and out["verdict"] == "unknown" and out["exact"] is False
    assert "no route outruns" in out["reason"] and out["worst_case_steps"] is None
    assert "joint-routes needs about 0.33 GiB, over the ceiling of 0.20 GiB" in out["reason"]
    assert main(["solve", "paper-2d", "--case", "1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert (out["verdict"], out["exact"], out["steps_exact"], out["worst_case_steps"]) == ("winnable", True, True, 48)


def test_probability_says_which_argument_answered(capsys):
    """Text: the method and its reason where no MDP was built; --json: the same fields and the bounds."""
    assert main(["probability", "paper-2d", "--case", "2a", "--count", "1", "--planner", "wavefront"]) == 0
    text = capsys.readouterr().out
    assert "probability 1.000000000" in text and "never-blocked: no 1 cell where obstacles may appear cuts any cell" in text
    assert main(["probability", "paper-2d", "--case", "2a", "--count", "1", "--planner", "wavefront", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert (out["method"], out["lower"], out["upper"], out["states"]) == ("never-blocked", 1.0, 1.0, 0)

"""The grid's rules reach the simulator, the planners, the games and the verdicts."""

import json

import numpy as np

from cases import build_world, parse_scenario, paper_case, resolve_scenario
from otg_games.loop import run_on_the_go
from otg_games.verdicts.verdict import solve_case


def squeeze_world(**rules):
    """2 x 2 cells; the two off-diagonal cells blocked: only a corner-cutting diagonal joins start and goal."""
    return build_world([[0, 0.8], [0, 0.8]], 0.2, [0.2, 0.2], [0.6, 0.6],
                       [[[0.4, 0.8], [0.0, 0.4]], [[0.0, 0.4], [0.4, 0.8]]], name="squeeze", **rules)


def test_corner_cutting_opens_the_squeeze_everywhere():
    closed, open_ = squeeze_world(), squeeze_world(corner_cutting=True)
    for world, reached, winnable, steps in ((closed, "blocked", False, None), (open_, "reached", True, 1)):
        trace = run_on_the_go(world, paper_case("static", world), max_steps=20)
        assert trace.outcome.value == reached
        assert trace.rules["corner_cutting"] is world.grid.corner_cutting
        for method in ("auto", "explicit"):
            verdict = solve_case(world, paper_case("static", world), method=method)
            assert verdict.winnable is winnable and verdict.worst_case_steps == steps


def test_touching_obstacles_block_under_the_papers_rule():
    # a 5 x 3 corridor world; the wall box only touches the middle row's cells from above and below
    kwargs = dict(bounds=[[0, 2.0], [0, 1.2]], h=0.2, start=[0.2, 0.6], goal=[1.8, 0.6],
                  obstacles=[[[0.8, 1.2], [0.0, 0.4]], [[0.8, 1.2], [0.8, 1.2]]])
    overlap, touch = build_world(**kwargs), build_world(**kwargs, obstacle_rule="touch")
    assert overlap.static_blocked.sum() == 2 and touch.static_blocked.sum() == 9
    assert solve_case(overlap, paper_case("static", overlap)).winnable
    assert solve_case(touch, paper_case("static", touch)).winnable is False
    assert run_on_the_go(touch, paper_case("static", touch), max_steps=20).outcome.value == "blocked"


def test_the_region_stays_the_cells_it_overlaps():
    world = build_world([[0, 2.0], [0, 1.2]], 0.2, [0.2, 0.2], [1.8, 0.2], obstacle_rule="touch")
    from cases.models import build_case

    case = paper_case("1", world, region=[[0.8, 1.2], [0.4, 0.8]], count=1)
    assert build_case(world, case).region_cells.sum() == 1


def test_toml_keys_and_command_line_flags(tmp_path, capsys):
    from otg_games.cli import main

    text = """[world]
bounds = [[0, 0.8], [0, 0.8]]
h = 0.2
start = [0.2, 0.2]
goal = [0.6, 0.6]
obstacles = [[[0.4, 0.8], [0.0, 0.4]], [[0.0, 0.4], [0.4, 0.8]]]
corner_cutting = true
"""
    path = tmp_path / "squeeze.toml"
    path.write_text(text)
    world, _ = resolve_scenario(str(path))
    assert world.rules == {"corner_cutting": True, "obstacle_rule": "overlap"}
    path.write_text(text.replace("corner_cutting = true", ""))
    assert main(["simulate", str(path), "--json"]) == 1
    assert json.loads(capsys.readouterr().out)["outcome"] == "blocked"
    trace_path = tmp_path / "run.json"
    assert main(["simulate", str(path), "--corner-cutting", "--json", "--trace", str(trace_path)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["outcome"] == "reached" and out["rules"]["corner_cutting"] is True
    assert main(["solve", str(path), "--corner-cutting", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["worst_case_steps"] == 1
    png = tmp_path / "re.png"
    assert main(["plot", str(trace_path), "--world", str(path), "--png", str(png)]) == 0
    assert png.exists()


def test_parse_scenario_reads_the_rules():
    sc = parse_scenario({"world": {"bounds": [[0, 2], [0, 2]], "h": 0.5, "start": [0.2, 0.2], "goal": [1.8, 1.8],
                                   "obstacle_rule": "touch"}})
    assert sc.world.grid.obstacle_rule == "touch" and sc.world.grid.corner_cutting is False


def test_built_in_worlds_take_the_rules(tmp_path):
    world, case = resolve_scenario("paper-2d", "static", obstacle_rule="touch")
    plain, _ = resolve_scenario("paper-2d", "static")
    assert world.static_blocked.sum() > plain.static_blocked.sum()
    assert world.grid.obstacle_rule == "touch" and plain.grid.obstacle_rule == "overlap"
    assert np.array_equal(world.obstacles, plain.obstacles)

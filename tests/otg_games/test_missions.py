"""Missions played on the go, the slugs examples, and the command line."""

from __future__ import annotations

import json

import numpy as np
import pytest

from abstraction import InputError
from cases import build_case, build_case_spec, build_world
from cases.missions import build_mission, solve_mission
from otg_games.cli import main as otg
from otg_games.missions import counterexample_trace, run_mission, solve_scenario_mission
from otg_games.slugs_examples import delivery_scenario, evasion_scenario

WORLD = build_world([[0, 2.4], [0, 1.6]], 0.2, [0.2, 0.2], [2.2, 1.4], [[[0.8, 1.2], [0, 0.8]]], name="room")
REGIONS = {"home": [[0, 0.4], [0, 0.4]], "dock": [[2.0, 2.4], [0, 0.8]]}
MOVER = [{"box": [[1.2, 1.6], [0.8, 1.2]], "region": [[0.8, 2.4], [0.8, 1.6]], "step": [0.4, 0.0]}]


def case4():
    return build_case_spec(WORLD, "4", movers=MOVER)


def test_patrol_under_an_assumption_is_played_without_violation():
    mission = build_mission(WORLD, regions=REGIONS, events={"away": {"mover": 1, "box": [[1.6, 2.4], [0.8, 1.6]]}},
                            assume=["G F away"], patrol=["home", "dock"])
    result = solve_scenario_mission(WORLD, case4(), mission)
    assert result.realizable is True
    for env in ("random", "adversary"):
        trace = run_mission(WORLD, case4(), result=result, max_steps=300, environment=env, seed=2)
        report = trace.mission
        assert report["violations"] == [] and trace.steps == 300
        assert report["visit_counts"]["home"] >= 5 and report["visit_counts"]["dock"] >= 5
        cells = trace.cells
        moves = [abs(np.subtract(*WORLD.grid.unravel([a, b]))).max() for a, b in zip(cells, cells[1:])]
        assert max(moves) <= 1  # every step is a move of the game: one cell at most
        occupied = [set(o) for o in trace.obstacles]
        assert all(c not in occupied[trace.env_index[k]] for k, c in enumerate(cells))


def test_without_the_assumption_it_is_not_realizable_and_the_counterexample_is_real():
    mission = build_mission(WORLD, regions=REGIONS, patrol=["home", "dock"])
    result = solve_scenario_mission(WORLD, case4(), mission)
    assert result.realizable is False
    ce = result.counterexample
    assert ce.real and ce.cycle_start >= 0
    trace = counterexample_trace(WORLD, case4(), result)
    assert trace.lasso is not None and trace.steps == len(ce.cells) - 1
    with pytest.raises(InputError, match="no strategy to play"):
        run_mission(WORLD, case4(), result=result)


def test_a_finite_mission_stops_when_accomplished():
    mission = build_mission(WORLD, regions=REGIONS, sequence=["dock", "home"])
    trace = run_mission(WORLD, build_case_spec(WORLD, "static"), mission, max_steps=500)
    assert trace.outcome.value == "reached" and trace.steps < 40
    order = [v["region"] for v in trace.mission["visits"]]
    assert order.index("dock") < len(order) - 1 - order[::-1].index("home")


def test_bad_environment_is_refused():
    mission = build_mission(WORLD, regions=REGIONS, patrol=["home"])
    with pytest.raises(InputError, match="environment must be one of"):
        run_mission(WORLD, build_case_spec(WORLD, "static"), mission, environment="angry")


def test_paper_schedule_exact_when_the_environment_settles_and_restricted_otherwise():
    mission = build_mission(WORLD, regions=REGIONS, patrol=["home", "dock"])
    settles = build_case_spec(WORLD, "1", schedule="paper", region=[[1.2, 2.4], [0.8, 1.6]], count=1)
    assert solve_scenario_mission(WORLD, settles, mission).realizable is not None
    moving = build_case_spec(WORLD, "4", schedule="paper", movers=MOVER)
    # the movers never settle: the robot restricted to the kept moves of every long period, then standing still
    # as long as the environment chooses; here it wins (the mover, which shadows it under a constant period,
    # moves at ever rarer changes)
    result = solve_scenario_mission(WORLD, moving, mission)
    assert result.realizable is True and "for as long as the environment chooses" in result.reason
    assert result.strategy.waits
    trace = run_mission(WORLD, moving, result=result, max_steps=2000, environment="adversary", seed=5)
    assert trace.mission["violations"] == [] and trace.mission["visit_counts"]["dock"] >= 3
    # with inputs too: the environment picks the requests during the waits, and the robot waits on the dock
    with_inputs = build_mission(WORLD, regions=REGIONS, inputs=["req"], respond=[{"when": "req", "visit": "dock"}])
    answered = solve_scenario_mission(WORLD, moving, with_inputs)
    assert answered.realizable is True and answered.strategy.waits
    for env in ("random", "adversary"):
        trace = run_mission(WORLD, moving, result=answered, max_steps=500, environment=env, seed=2)
        assert trace.mission["violations"] == [] and trace.outcome.value == "step_limit"


def test_paper_schedule_the_stronger_robot_proves_the_environments_win():
    # three free cells in an L: start (1, 0), b = (1, 1), a = (0, 2); 2b's one cell can only go on b, which the
    # robot may stand on, so the environment need not settle; and "!b U a" cannot hold: a lies behind b
    world = build_world(bounds=[[0, 0.8], [0, 1.2]], h=0.2, start=[0.6, 0.2], goal=[0.2, 1.0],
                        obstacles=[[[0, 0.4], [0, 0.8]], [[0.4, 0.8], [0.8, 1.2]]])
    spec = build_case_spec(world, "2b", schedule="paper", period=1, count=1, max_total=1,
                           region=[[0.4, 0.8], [0.4, 0.8]])
    mission = build_mission(world, regions={"a": [[0, 0.4], [0.8, 1.2]], "b": [[0.4, 0.8], [0.4, 0.8]]},
                            ltl="!b U a")
    result = solve_scenario_mission(world, spec, mission)
    assert result.realizable is False and "ends every period longer than" in result.reason
    ce = result.counterexample
    assert ce.real and ce.shortened
    trace = counterexample_trace(world, spec, result)
    assert trace.mission["periods_shortened"] and "shorter than the schedule's" in trace.message


def test_a_budget_too_small_is_unknown_not_wrong():
    mission = build_mission(WORLD, regions=REGIONS, patrol=["home", "dock"])
    result = solve_scenario_mission(WORLD, case4(), mission, max_work=50)
    assert result.realizable is None and "budget" in result.reason


def test_delivery_is_realizable_and_its_strategy_keeps_clear():
    world, spec, mission = delivery_scenario()
    result = solve_mission(build_case(world, spec), mission)
    assert result.realizable is True
    trace = run_mission(world, spec, result=result, max_steps=400, environment="adversary", seed=3)
    assert trace.mission["violations"] == []
    occupied = [set(o) for o in trace.obstacles]
    assert all(c not in occupied[trace.env_index[k]] for k, c in enumerate(trace.cells))


def test_evasion_small_configurations():
    for n, c, known in ((8, 0, True), (8, 1, False)):
        world, spec, mission = evasion_scenario(n, c)
        assert solve_mission(build_case(world, spec), mission).realizable is known


SCENARIO = """
[world]
name = "room"
bounds = [[0, 2.4], [0, 1.6]]
h = 0.2
start = [0.2, 0.2]
goal = [2.2, 1.4]
obstacles = [[[0.8, 1.2], [0.0, 0.8]]]

[case]
kind = "4"
[[case.movers]]
box = [[1.2, 1.6], [0.8, 1.2]]
region = [[0.8, 2.4], [0.8, 1.6]]
step = [0.4, 0.0]

[mission]
patrol = ["home", "dock"]
assume = ["G F away"]
[mission.regions]
home = [[0, 0.4], [0, 0.4]]
dock = [[2.0, 2.4], [0, 0.8]]
[mission.events]
away = { mover = 1, box = [[1.6, 2.4], [0.8, 1.6]] }
"""


def test_cli_solve_simulate_counterexample(tmp_path, capsys):
    path = tmp_path / "room.toml"
    path.write_text(SCENARIO)
    assert otg(["solve", str(path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["realizable"] is True and out["verdict"] == "realizable"
    assert otg(["simulate", str(path), "--max-steps", "120", "--trace", str(tmp_path / "t.json"),
                "--plot", str(tmp_path / "t.png")]) == 0
    assert "violations: none" in capsys.readouterr().out
    saved = json.loads((tmp_path / "t.json").read_text())
    assert saved["mission"]["violations"] == [] and (tmp_path / "t.png").stat().st_size > 0
    assert otg(["counterexample", str(path)]) == 1  # realizable: no counterexample
    bare = tmp_path / "bare.toml"
    bare.write_text("[mission]\npatrol = [\"home\", \"dock\"]\n[mission.regions]\nhome = [[0, 0.4], [0, 0.4]]\n"
                    "dock = [[2.0, 2.4], [0, 0.8]]\n")
    capsys.readouterr()
    assert otg(["counterexample", str(path), "--mission", str(bare), "--out", str(tmp_path / "ce.json")]) == 0
    assert "real: true" in capsys.readouterr().out
    assert json.loads((tmp_path / "ce.json").read_text())["lasso"] is not None


@pytest.mark.parametrize("args,message", [
    (["simulate", "{p}", "--planner", "wavefront"], "played by its winning strategy"),
    (["simulate", "paper-2d", "--environment", "adversary"], "has no mission"),
    (["simulate", "{p}", "--drone-mode", "paper"], "--drone-mode flies the drone"),
    (["simulate", "{p}", "--drone-controller", "synthesized"], "--drone-controller flies the drone"),
    (["simulate", "{p}", "--kinodynamic"], "--kinodynamic flies the drone"),
    (["solve", "{p}", "--method", "explicit"], "solved on its explicit"),
    (["solve", "paper-2d", "--mission", "{p}"], "holds one [mission] table"),
    (["sweep", "{p}", "--runs", "2"], "otg sweep measures reaching the goal"),
    (["probability", "{p}"], "otg probability measures reaching the goal"),
])
def test_cli_refusals(tmp_path, capsys, args, message):
    path = tmp_path / "room.toml"
    path.write_text(SCENARIO)
    assert otg([a.replace("{p}", str(path)) for a in args]) == 2
    assert message in capsys.readouterr().err


def test_environment_safety_assumptions_are_honoured_strictly():
    # a one-cell-wide corridor (y 0.8..1.2 above a wall) where case 2a may drop an obstacle every period
    world = build_world([[0, 2.0], [0, 1.2]], 0.2, [0.2, 0.2], [1.8, 0.2], [[[0.8, 1.2], [0.0, 0.8]]])
    spec = build_case_spec(world, "2a", region=[[0.8, 1.2], [0.8, 1.2]], count=1)
    regions = {"far": [[1.6, 2.0], [0.0, 0.4]]}
    events = {"blocks": {"obstacle": [[0.8, 1.2], [0.8, 1.2]]}}
    plain = solve_scenario_mission(world, spec, build_mission(world, regions=regions, events=events, reach=["far"]))
    assert plain.realizable is False and plain.counterexample.real
    # assumed never to block: realizable; assumed to block only right after it did not (a step rule): still not
    never = build_mission(world, regions=regions, events=events, assume=["G !blocks"], reach=["far"])
    assert solve_scenario_mission(world, spec, never).realizable is True
    alternating = build_mission(world, regions=regions, events=events, assume=["G (blocks -> X !blocks)"],
                                reach=["far"])
    assert solve_scenario_mission(world, spec, alternating).realizable is True
    # an initial assumption that fails at once: the robot wins every play
    false_start = build_mission(world, regions=regions, events=events, assume=["blocks"], reach=["far"])
    assert solve_scenario_mission(world, spec, false_start).realizable is True


def test_reach_the_goal_is_decided_by_the_kinds_methods_and_agrees_with_the_verdict():
    from otg_games.verdicts.verdict import solve_case
    from tests.cases.tiny_cases import random_tiny_case

    rng = np.random.default_rng(2525)
    checked = 0
    for kind in ("1", "2a", "2b", "3", "4"):
        for schedule in ("constant", "paper"):
            drawn = random_tiny_case(rng, kind, schedule)
            if drawn is None:
                continue
            world, spec = drawn
            mission = build_mission(world, reach=["goal"])
            by_methods = solve_scenario_mission(world, spec, mission)
            assert by_methods.route.startswith("method registry")
            assert by_methods.realizable == solve_case(world, spec).winnable
            if spec.schedule == "constant":
                on_product = solve_scenario_mission(world, spec, mission, playable=True)
                assert on_product.realizable == by_methods.realizable and on_product.route == "gr1"
            checked += 1
    assert checked >= 6


def test_sizes_the_translation_refuses():
    from cases.missions import MissionError
    from cases.missions.compile import compile_mission

    with pytest.raises(MissionError, match="at most 12"):
        build_mission(WORLD, regions=REGIONS, inputs=[f"i{k}" for k in range(13)], patrol=["home"])
    flags = {f"f{k}": {"set": "home", "clear": "dock"} for k in range(41)}
    with pytest.raises(MissionError, match="monitor would have"):
        compile_mission(build_mission(WORLD, regions=REGIONS, flags=flags, patrol=["home"]))
    events = {"e": {"mover": 2, "box": [[1.6, 2.4], [0.8, 1.6]]}}
    with pytest.raises(MissionError, match="the case has 1 mover"):
        solve_scenario_mission(WORLD, case4(), build_mission(WORLD, regions=REGIONS, events=events, assume="G F e",
                                                             patrol=["home"]))


def test_a_saved_mission_trace_is_redrawn_with_its_regions_and_a_damaged_one_refused(tmp_path, capsys):
    path = tmp_path / "room.toml"
    path.write_text(SCENARIO)
    trace_file = tmp_path / "run.json"
    assert otg(["simulate", str(path), "--max-steps", "40", "--trace", str(trace_file)]) == 0
    assert otg(["plot", str(trace_file), "--world", str(path), "--png", str(tmp_path / "again.png")]) == 0
    assert (tmp_path / "again.png").stat().st_size > 0
    data = json.loads(trace_file.read_text())
    data["mission"]["regions"]["home"] = "nowhere"
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(data))
    capsys.readouterr()
    assert otg(["plot", str(bad), "--world", str(path), "--png", str(tmp_path / "bad.png")]) == 2
    assert "mission.regions" in capsys.readouterr().err

"""The restructure (issue 9) keeps every seeded trace and verdict: compared with runs recorded before it."""

import pytest

from cases import build_case, get_world, paper_case, resolve_scenario
from otg_games import DroneAgent, find_counterexample, run_on_the_go, solve_case
from tests.golden import DRONE_RUNS, GRID_RUNS, VERDICT_RUNS, canonical, golden_name, load_golden

GRID = load_golden("grid-runs.json")
VERDICTS = load_golden("verdicts.json")


@pytest.mark.parametrize("world, kind, planner, seed", GRID_RUNS)
def test_grid_runs_are_unchanged(world, kind, planner, seed):
    w = get_world(world)
    got = canonical(run_on_the_go(w, paper_case(kind, w), planner, seed=seed))
    want = GRID[golden_name(world, kind, planner, seed)]
    if kind == "2b" and want["outcome"] == "blocked" and "waited" in want["message"]:
        # the one deliberate change since the recording (issue 12): case 2b at its cap stops at once
        # instead of waiting 10 periods; the run is the recorded one up to that point
        assert got["outcome"] == "blocked" and "max_total" in got["message"]
        n = len(got["cells"])
        assert got["cells"] == want["cells"][:n] and got["obstacles"] == want["obstacles"][: len(got["obstacles"])]
        return
    assert got == want


@pytest.mark.parametrize("world, kind, seed", DRONE_RUNS)
def test_drone_runs_with_the_constant_schedule_are_unchanged(world, kind, seed):
    w = get_world(world)
    got = canonical(run_on_the_go(w, paper_case(kind, w), DroneAgent(), seed=seed))
    assert got == load_golden(golden_name("drone", world, kind, seed))


@pytest.mark.parametrize("scenario, count", VERDICT_RUNS)
def test_verdicts_and_counterexamples_are_unchanged(scenario, count):
    world, spec = resolve_scenario(str(_data(scenario)), None, count=count)
    want = VERDICTS[golden_name(scenario, count)]
    # recorded with the product game on the face, the method these scenarios had then (now "face-product")
    summary = solve_case(world, spec, method="face-product").summary()
    cx = find_counterexample(world, spec, method="face-product")
    summary["counterexample"] = None if cx is None else cx.summary()
    summary["counterexample_trace"] = None if cx is None else canonical(cx.trace)
    # the keys of the recording (issue 10 added verdict, exact, steps_exact, reason and peak_mib)
    recorded = want["winnable"]
    got = {key: summary[key] for key in want}
    if want["winnable"] is False and not build_case(world, spec).rules.face_exact:
        # a loss on a face that over-approximates the environment is no proof (issue 24): the face product says
        # unknown now, with the same recorded play; the verdict is the explicit game's (below)
        assert got.pop("winnable") is None and summary["verdict"] == "unknown"
        assert got["counterexample"].pop("winnable") is None
        want = {key: value for key, value in want.items() if key != "winnable"}
        want["counterexample"] = {k: v for k, v in want["counterexample"].items() if k != "winnable"}
    assert got == want
    # the kinds' own methods (issue 24: the explicit game under the real rule first) give the same verdict
    auto = solve_case(world, spec)
    assert (auto.winnable, auto.worst_case_steps) == (recorded, want["worst_case_steps"])


def _data(name):
    from pathlib import Path

    return Path(__file__).resolve().parent / "data" / name

"""The figures' chosen settings really show what their captions promise."""

import pytest

from cases import build_world, get_case_kind, get_world, paper_case
from otg_games.loop import run_on_the_go
from otg_games.paper import COMPARISON_OBSTACLE, VISIBLE_SETTINGS


@pytest.mark.parametrize("world_name, kind", sorted(VISIBLE_SETTINGS))
def test_every_chosen_setting_shows_a_repair(world_name, kind):
    world = get_world(world_name)
    settings = dict(VISIBLE_SETTINGS[(world_name, kind)])
    seed = settings.pop("seed")
    static = run_on_the_go(world, paper_case("static", world))
    trace = run_on_the_go(world, paper_case(kind, world, **settings), seed=seed)
    assert trace.outcome.value == "reached"
    assert trace.cells != static.cells, "the obstacles never touched the path: no repair to show"
    # and the paper's own settings with seed 0 are the ones that show nothing (why the choice exists)
    if get_case_kind(kind).parameters and "count" in settings:
        plain = run_on_the_go(world, paper_case(kind, world), seed=0)
        assert plain.cells == static.cells


def test_the_comparison_goes_around_the_obstacle_known_in_advance():
    w = get_world("paper-2d")
    big = build_world(w.grid.bounds, w.grid.h, w.start, w.goal, list(w.obstacles) + [COMPARISON_OBSTACLE])
    around = run_on_the_go(big, paper_case("static", big))
    plain = run_on_the_go(w, paper_case("static", w))
    assert around.outcome.value == "reached" and around.path_length > plain.path_length + 1.0
    whole_region = build_world(w.grid.bounds, w.grid.h, w.start, w.goal,
                               list(w.obstacles) + [paper_case("1", w).region])
    assert run_on_the_go(whole_region, paper_case("static", whole_region)).outcome.value == "blocked"

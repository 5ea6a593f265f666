"""The game face over-approximates the simulator (check_case), for every case."""

import numpy as np
import pytest

from abstraction import GameTooLargeError
from cases import build_case, build_case_spec, build_world, check_case, game_face, get_world, paper_case

TINY = build_world([[0, 2.0], [0, 1.6]], 0.2, [0.2, 0.2], [1.8, 1.4], [[[0.8, 1.2], [0.0, 0.8]]], name="tiny")

CASES = [
    ("paper-2d", "static", {}),
    ("paper-2d", "1", {"count": 2}),
    ("paper-2d", "2a", {"count": 2}),
    ("paper-2d", "2b", {"count": 1, "max_total": 2}),
    ("paper-2d", "4", {}),
    ("paper-3d-a", "4", {}),
]


@pytest.mark.parametrize("world, kind, options", CASES)
def test_check_case_on_every_case(world, kind, options):
    w = get_world(world)
    model = build_case(w, paper_case(kind, w, **options))
    assert check_case(model, seeds=range(12), changes=10) == 120


def test_check_case_on_case_3():
    spec = build_case_spec(TINY, "3", count=1, max_total=2)
    assert check_case(build_case(TINY, spec), seeds=range(15), changes=6) == 90


def test_environment_sizes():
    w = get_world("paper-2d")
    env = game_face(build_case(w, paper_case("2a", w, count=2)))
    assert env.n_states == 1 + 40 + 780
    env1 = game_face(build_case(w, paper_case("1", w, count=1)))
    assert env1.n_states == 1 + 1 + 40 and env1.settled_states().sum() == 41


def test_case_4_footprint_covers_core_and_steps_are_bounded():
    w = get_world("paper-2d")
    env = game_face(build_case(w, paper_case("4", w)))
    for comp in env.components:
        assert (comp.core <= comp.occupancy).all()
        anchors = np.asarray(comp.labels)
        for v in range(comp.n_values):
            moves = anchors[comp.successors(v)] - anchors[v]
            assert np.abs(moves).max() <= 1  # step <= one cell (2h in x, h in y)
            assert v in comp.successors(v)   # a mover may always stay


def test_accumulating_cases_refuse_huge_budgets_by_counting():
    w = get_world("paper-2d")
    with pytest.raises(GameTooLargeError, match="environment states .* lower max_total"):
        game_face(build_case(w, paper_case("2b", w)))
    with pytest.raises(GameTooLargeError, match="case 3"):
        game_face(build_case(w, paper_case("3", w)))


def test_growth_moves_are_counted_exactly_and_refused_before_enumerating():
    from cases.game_face import count_growth_moves

    w = get_world("paper-2d")
    env = game_face(build_case(w, paper_case("2b", w, count=1, max_total=2)))
    assert env.components[0].n_successor_edges() == count_growth_moves(40, 1, 2)
    with pytest.raises(GameTooLargeError, match="environment moves"):
        game_face(build_case(w, paper_case("2b", w, count=5, max_total=5)))  # 760k states, 22.6M moves

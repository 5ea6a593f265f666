"""Case 3's exact probabilities, with the covered path in the state: PRISM's answers, the simulator, the bounds."""

from __future__ import annotations

import numpy as np
import pytest

from abstraction import UnsupportedParameterError
from cases import build_case_spec, build_world
from otg_games.loop import run_on_the_go
from otg_games.probability.exact import case_probability
from otg_games.probability.explored import explored_probability
from cases import build_case
from tests.cases.random_worlds import random_world


def corridor():
    """5 x 2 cells, start and goal at opposite ends (the independent PRISM model's world)."""
    return build_world([[0, 2.0], [0, 0.8]], 0.2, [0.2, 0.2], [1.8, 0.2])


def test_the_prism_reference_values():
    world = corridor()
    spec = build_case_spec(world, "3", count=1, max_total=2)
    best = case_probability(world, spec, planner="optimal", method="mdp", eps=1e-12)
    wave = case_probability(world, spec, planner="wavefront", method="mdp", eps=1e-12)
    assert best.method == wave.method == "explicit-mdp"
    assert abs(best.probability - 169 / 210) < 1e-9 and abs(wave.probability - 4 / 5) < 1e-9
    assert best.lower <= 169 / 210 <= best.upper


def test_the_wavefront_probability_is_what_the_simulator_does():
    world = corridor()
    spec = build_case_spec(world, "3", count=1, max_total=2)
    runs = 600
    reached = sum(run_on_the_go(world, spec, "wavefront", seed=s).outcome.value == "reached" for s in range(runs))
    rate = reached / runs
    assert abs(rate - 0.8) < 4 * np.sqrt(0.8 * 0.2 / runs)  # 4 standard errors


@pytest.mark.parametrize("seed", range(12))
def test_best_is_at_least_the_wavefront_and_both_are_probabilities(seed):
    rng = np.random.default_rng(9_000 + seed)
    world = None
    while world is None:
        world = random_world(rng, max_x=4, max_y=3)
    spec = build_case_spec(world, "3", count=1, max_total=int(rng.integers(1, 3)), period=int(rng.integers(1, 3)))
    best = case_probability(world, spec, method="mdp")
    wave = case_probability(world, spec, planner="wavefront", method="mdp")
    assert 0.0 <= wave.lower <= wave.upper <= 1.0 and 0.0 <= best.lower <= best.upper <= 1.0
    assert wave.lower <= best.upper + 1e-12
    auto = case_probability(world, spec)
    assert abs(auto.probability - best.probability) <= 1e-8


def test_refusals_say_why():
    world = corridor()
    with pytest.raises(UnsupportedParameterError, match="constant schedule only"):
        case_probability(world, build_case_spec(world, "3", count=1, max_total=2, schedule="paper"), method="mdp")
    with pytest.raises(UnsupportedParameterError, match="drop --horizon"):
        case_probability(world, build_case_spec(world, "3", count=1, max_total=2), method="mdp", horizon=5)
    spec = build_case_spec(world, "3", count=1, max_total=2)
    with pytest.raises(UnsupportedParameterError, match="more than"):
        explored_probability(world, spec, build_case(world, spec), planner="optimal", eps=1e-9, max_bytes=2**30,
                             max_vertices=50)

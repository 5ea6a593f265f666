"""Probabilities by rounds (any schedule) against the MDP of the constant period and against the simulator."""

from __future__ import annotations

import numpy as np
import pytest

from abstraction import GameTooLargeError, UnsupportedParameterError
from cases import build_case, build_case_spec, build_world
from otg_games.probability.exact import case_probability
from otg_games.probability.rounds import round_lengths, rounds_probability
from tests.cases.random_worlds import random_region, random_world


def by_rounds(world, spec, planner, horizon, max_wait):
    model = build_case(world, spec)
    return rounds_probability(world, model, model.rules.game_face(model), planner=planner, horizon=horizon,
                              max_wait=max_wait, max_bytes=2**31)


def random_case(rng, kind):
    """A random small world, or (seven draws in ten) a corridor one or two cells wide with the region across
    it: there the draws often cut the way, so the probabilities are fractional."""
    if rng.random() < 0.3:
        world = None
        while world is None or world.start_cell == world.goal_cell:
            world = random_world(rng, max_x=5, max_y=3)
        region = random_region(rng, world)
    else:
        nx, ny = int(rng.integers(4, 8)), int(rng.integers(1, 3))
        world = build_world([[0, 0.4 * nx], [0, 0.4 * ny]], 0.2, [0.2, 0.2], [0.4 * nx - 0.2, 0.2], [])
        x0 = int(rng.integers(1, nx - 1))
        region = [[0.4 * x0, 0.4 * min(nx - 1, x0 + int(rng.integers(1, 3)))], [0, 0.4 * ny]]
    spec = build_case_spec(world, kind, region=region, count=int(rng.integers(1, 3)),
                           max_total=int(rng.integers(1, 4)), period=int(rng.integers(1, 4)))
    return world, spec


@pytest.mark.parametrize("kind", ["2a", "2b"])
def test_rounds_of_a_constant_period_are_the_mdp_within_a_horizon(kind):
    """The same model two ways: rounds of T moves each, and the MDP over (cell, state, position in the period)."""
    fractional = 0
    for seed in range(30):
        rng = np.random.default_rng(31_000 + seed + (0 if kind == "2a" else 500))
        world, spec = random_case(rng, kind)
        horizon = int(rng.integers(3, 14))
        for planner, wait in (("optimal", "loop"), ("wavefront", 10), ("wavefront", 1), ("wavefront", None)):
            mdp = case_probability(world, spec, planner=planner, horizon=horizon, method="mdp", max_wait=wait)
            rounds = by_rounds(world, spec, planner, horizon, None if planner == "optimal" else wait)
            assert rounds.lower - 1e-12 <= mdp.probability <= rounds.upper + 1e-12, (seed, planner, wait, rounds, mdp)
            assert rounds.upper - rounds.lower <= 1e-12
            fractional += 1e-6 < rounds.value < 1 - 1e-6
    assert fractional >= 10, fractional


@pytest.mark.parametrize("kind", ["2a", "2b"])
def test_the_closed_forms_after_the_long_periods_are_the_rounds_played_out(kind):
    """Eventually, the rounds stop at the first period longer than any path and close with a formula; a
    horizon long enough for every wait left plays those rounds out one by one instead: the same value."""
    played, fractional, values = 0, 0, set()
    for seed in range(40):
        rng = np.random.default_rng(32_000 + seed + (0 if kind == "2a" else 500))
        world, spec = random_case(rng, kind)
        spec = build_case_spec(world, kind, region=spec.region.tolist(), count=spec.count, max_total=spec.max_total,
                               period=spec.period, schedule="paper")
        n_free = int((~world.static_blocked).sum())
        for planner, wait in (("wavefront", 0), ("wavefront", 1), ("wavefront", 3), ("optimal", None)):
            closed = by_rounds(world, spec, planner, None, wait)
            lengths = round_lengths(spec.period, "paper", n_free, None)
            for _ in range((wait or 0) + 2):  # enough long periods for every wait left
                lengths.append(lengths[-1] * len(lengths))
            out = by_rounds(world, spec, planner, int(sum(lengths)), wait)
            if planner == "wavefront":
                assert abs(closed.value - out.value) <= 1e-12, (seed, wait, closed, out)
            else:  # the horizon's value can only approach the eventual one from below
                assert out.value <= closed.upper + 1e-12 and closed.lower <= closed.upper
            played += 1
            fractional += 1e-6 < closed.value < 1 - 1e-6
            values.add(round(closed.value, 6))
    # 2b's draws only add: in these small worlds a cut either comes in time or never (values 0 and 1)
    assert fractional >= (10 if kind == "2a" else 0) and {0.0, 1.0} <= values, (played, fractional, values)


def test_the_paper_schedule_matches_the_simulator():
    """A corridor where two of four cells appear every period (2a): the paper's periods 1, 1, 2, 6, ... make the
    robot wait through longer and longer blockages; 300 simulated runs within a horizon (5 sigma)."""
    from otg_games import run_on_the_go

    world = build_world([[0, 4.0], [0, 0.8]], 0.2, [0.2, 0.2], [3.8, 0.2], [])
    spec = build_case_spec(world, "2a", region=[[1.6, 2.4], [0.0, 0.8]], count=2, period=1, schedule="paper")
    horizon = 30
    for max_wait in (1, 10):
        exact = case_probability(world, spec, planner="wavefront", horizon=horizon, max_wait=max_wait)
        assert exact.method == "rounds" and 0.05 < exact.probability < 0.95, exact
        runs = 300
        hits = sum(run_on_the_go(world, spec, "wavefront", seed=s, max_steps=horizon, max_wait=max_wait)
                   .outcome.value == "reached" for s in range(runs))
        sd = max((exact.probability * (1 - exact.probability) / runs) ** 0.5, 1e-3)
        assert abs(hits / runs - exact.probability) <= 5 * sd, (max_wait, hits / runs, exact)
    eventually = case_probability(world, spec, planner="wavefront", max_wait=None)
    best = case_probability(world, spec, method="mdp")
    assert eventually.method == best.method == "rounds"
    assert eventually.lower <= best.upper + 1e-12 and best.lower >= 1.0 - 1e-9  # it waits for a gap: surely


def test_an_eps_below_the_rounds_rounding_is_refused():
    world = build_world([[0, 4.0], [0, 0.8]], 0.2, [0.2, 0.2], [3.8, 0.2], [])
    spec = build_case_spec(world, "2a", region=[[1.6, 2.4], [0.0, 0.8]], count=2, schedule="paper")
    r = case_probability(world, spec, planner="wavefront", horizon=30)
    assert 0 < r.upper - r.lower <= 1e-9
    with pytest.raises(UnsupportedParameterError, match="wider than eps"):
        case_probability(world, spec, planner="wavefront", horizon=30, eps=(r.upper - r.lower) / 2)


def test_round_lengths_and_refusals():
    assert round_lengths(1, "paper", 50, None) == [1, 1, 2, 6, 24, 120]
    assert round_lengths(3, "constant", 50, 7) == [3, 3, 3]
    with pytest.raises(UnsupportedParameterError, match="never gives a period"):
        round_lengths(2, "constant", 50, None)
    world = build_world([[0, 4.0], [0, 0.8]], 0.2, [0.2, 0.2], [3.8, 0.2], [])
    spec = build_case_spec(world, "2a", region=[[1.6, 2.4], [0.0, 0.8]], count=2, schedule="paper")
    model = build_case(world, spec)
    with pytest.raises(GameTooLargeError, match="the rounds would need"):
        rounds_probability(world, model, model.rules.game_face(model), planner="optimal", horizon=None,
                           max_wait=None, max_bytes=1000)

"""Winning strategies win against an adversarial environment, whose every move is a move of the case (issue 24)."""

from __future__ import annotations

import zlib

import numpy as np
import pytest

from cases import build_case, get_world, paper_case
from otg_games.adversary import WorstOfSamples
from otg_games.verdicts.game_planner import GamePlanner
from otg_games.loop import run_on_the_go
from otg_games.verdicts.verdict import solve_case
from tests.cases.tiny_cases import random_tiny_case
from tests.reference_scale import scaled


class CheckedAdversary(WorstOfSamples):
    """The adversary, each of its changes judged by the kind's own legality rule as it is made."""

    def __init__(self, samples: int) -> None:
        super().__init__(samples)
        self.changes = 0

    def change(self, model, rng, state, history, plan=None):
        new = super().change(model, rng, state, history, plan)
        self.changes += 1
        violation = model.rules.check_change(model, state, new, list(history), state.changes + 1)
        assert violation is None, violation.message
        return new


@pytest.mark.parametrize("schedule", ["constant", "paper"])
@pytest.mark.parametrize("kind", ["1", "2a", "2b", "3", "4"])
def test_a_winning_strategy_arrives_within_its_bound_against_the_adversary(kind, schedule):
    rng = np.random.default_rng(zlib.crc32(f"adversary {kind} {schedule}".encode()))
    played = 0
    for draw in range(scaled(8)):
        wider = draw % 3 == 2  # worlds one cell wide among them, up to three movers
        drawn = random_tiny_case(rng, kind, schedule, min_side=1 if wider else 2, max_movers=3 if wider else 2)
        if drawn is None:
            continue
        world, spec = drawn
        verdict = solve_case(world, spec)
        if not verdict.winnable:
            continue
        for seed in range(3):
            adversary = CheckedAdversary(4)
            trace = run_on_the_go(world, spec, GamePlanner(verdict=verdict), seed=seed, environment=adversary,
                                  max_steps=verdict.steps_upper + 5)
            assert trace.outcome.value == "reached", (kind, schedule, trace.message)
            assert trace.steps <= verdict.steps_upper, (kind, schedule, trace.steps, verdict.steps_upper)
            played += 1
    assert played > 0, "no tiny world of this kind was winnable: the draw needs widening"


def test_the_adversary_keeps_the_robot_out_where_the_game_says_not_winnable():
    """paper-2d case 2a, count 1: one obstacle straight ahead after every move (not winnable, issue 14)."""
    w = get_world("paper-2d")
    spec = paper_case("2a", w, count=1)
    assert solve_case(w, spec).winnable is False
    adversary = CheckedAdversary(2)
    trace = run_on_the_go(w, spec, environment=adversary, max_steps=300)
    assert trace.outcome.value != "reached" and adversary.changes > 0
    random_run = run_on_the_go(w, spec, max_steps=300)
    assert random_run.outcome.value == "reached"  # the random environment lets it through: the adversary is needed


def test_a_bad_environment_is_refused():
    from abstraction import InputError

    w = get_world("paper-2d")
    with pytest.raises(InputError, match="change"):
        run_on_the_go(w, paper_case("1", w), environment=object())
    with pytest.raises(InputError, match="samples"):
        WorstOfSamples(0)
    assert build_case(w, paper_case("1", w)).rules.name == "1"

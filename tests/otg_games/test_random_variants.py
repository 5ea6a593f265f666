"""Random held-out variants: one experiment per seed, every draw a valid case of the paper's worlds."""

from __future__ import annotations

import pytest

from abstraction import InputError
from otg_games.verdicts.random_variants import random_variant


def test_a_seed_names_one_experiment():
    a, b = random_variant(7), random_variant(7)
    assert a[0] == b[0] and (a[2].kind, a[2].schedule, a[2].period) == (b[2].kind, b[2].schedule, b[2].period)


def test_the_draws_cover_every_kind_and_both_schedules_on_valid_cases():
    seen = {(random_variant(s)[2].kind, random_variant(s)[2].schedule) for s in range(60)}
    assert {k for k, _ in seen} == {"1", "2a", "2b", "3", "4"} and {s for _, s in seen} == {"constant", "paper"}


@pytest.mark.parametrize("seed", [-1, 1.5, True, "3"])
def test_a_bad_seed_is_refused(seed):
    with pytest.raises(InputError, match="seed"):
        random_variant(seed)

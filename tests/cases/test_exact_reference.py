"""The verdict on tiny random worlds equals an independent exhaustive solver's, every kind, both schedules.

Issue 24: no crash, no unknown, ``winnable`` and ``worst_case_steps`` (exact:
``steps_exact``) equal to :mod:`tests.cases.reference_game`, which plays
the simulator's rules from DESIGN.md with sets and loops.  The suite draws
a few worlds per kind and schedule; ``OTG_REFERENCE_SCALE`` draws more (the
closing note of issue 24 gives the run at scale).
"""

from __future__ import annotations

import math
import zlib

import numpy as np
import pytest

from otg_games.verdicts.verdict import solve_case
from tests.cases.reference_game import reference_value
from tests.cases.tiny_cases import random_tiny_case
from tests.reference_scale import scaled

KINDS = ["static", "1", "2a", "2b", "3", "4"]


def _check_against_the_reference(kind, schedule, stream, max_states=300_000, **draw):
    """``scaled(4)`` draws of the stream: a definite verdict equal to the exhaustive solver's, exact steps."""
    rng = np.random.default_rng(zlib.crc32(stream.encode()))
    checked = 0
    while checked < scaled(4):
        drawn = random_tiny_case(rng, kind, schedule, **draw)
        if drawn is None:
            continue
        world, spec = drawn
        try:
            ref = reference_value(world, spec, max_states=max_states)
        except RuntimeError:  # the reference's own size limit: draw another
            continue
        verdict = solve_case(world, spec)
        where = (kind, schedule, spec.period, world.grid.shape, world.start.tolist(), world.goal.tolist(),
                 len(spec.movers))
        assert verdict.winnable is not None, (where, verdict.reason)
        if ref == math.inf:
            assert verdict.winnable is False, where
        else:
            assert verdict.winnable and verdict.steps_exact and verdict.worst_case_steps == ref, (where, ref,
                                                                                               verdict.summary())
        checked += 1


@pytest.mark.parametrize("schedule", ["constant", "paper"])
@pytest.mark.parametrize("kind", KINDS)
def test_the_verdict_is_the_exhaustive_solvers(kind, schedule):
    _check_against_the_reference(kind, schedule, f"{kind} {schedule}")


@pytest.mark.parametrize("schedule", ["constant", "paper"])
@pytest.mark.parametrize("kind", KINDS)
def test_the_verdict_is_the_exhaustive_solvers_on_wider_draws(kind, schedule):
    """Worlds one cell wide among them, case 4 with one to three movers (issue 24's "checked harder")."""
    _check_against_the_reference(kind, schedule, f"wider {kind} {schedule}", max_states=100_000, max_x=5, max_y=3,
                                 min_side=1, max_movers=3)

"""Case 4's ``frozen-movers``: a trap by a subset of the movers, the others held, is a real trap (issue 24).

On tiny random worlds with two or three movers, every loss it claims is
the exhaustive solver's (an independent reading of the rules), and the
driver's replay under the simulator's rule accepts it.  On paper-2d with
both movers as fast as the robot, unknown before, it proves the loss.
"""

from __future__ import annotations

import math
import zlib

import numpy as np
import pytest

from cases import build_case
from cases.methods import Budget, Status, get_method
from otg_games.verdicts.counterexample import find_counterexample
from otg_games.verdicts.variants import variant
from otg_games.verdicts.verdict import solve_case
from tests.cases.reference_game import reference_value
from tests.cases.tiny_cases import random_tiny_case
from tests.reference_scale import scaled


@pytest.mark.parametrize("schedule", ["constant", "paper"])
def test_every_trap_it_claims_is_the_exhaustive_solvers(schedule):
    rng = np.random.default_rng(zlib.crc32(f"frozen-movers {schedule}".encode()))
    method = get_method("frozen-movers")
    checked = claimed = 0
    while checked < scaled(10):
        drawn = random_tiny_case(rng, "4", schedule, max_x=5, max_y=3, min_side=1, max_movers=3)
        if drawn is None or len(drawn[1].movers) < 2:
            continue
        world, spec = drawn
        try:
            ref = reference_value(world, spec, max_states=60_000)
        except RuntimeError:
            continue
        checked += 1
        result = method.solve(build_case(world, spec), Budget())
        assert result.status is not Status.WINNABLE
        if result.status is Status.NOT_WINNABLE:
            claimed += 1
            assert ref == math.inf, (schedule, world.grid.shape, ref, result.reason)
            verdict = solve_case(world, spec, method="frozen-movers")  # the driver replays it as real
            assert verdict.winnable is False, verdict.reason
    assert claimed > 0, "no draw was a trap: the draw needs widening"


def test_it_proves_the_loss_of_paper_2d_with_movers_as_fast_as_the_robot():
    # (chasing-movers, before it in the kind's list, proves it too: forced here)
    world, spec = variant("2d case 4, movers as fast as the robot", "constant")
    verdict = solve_case(world, spec, method="frozen-movers")
    assert verdict.winnable is False and verdict.method == "frozen-movers", verdict.reason
    cx = find_counterexample(world, spec)
    assert cx is not None and not cx.spurious, cx.reason

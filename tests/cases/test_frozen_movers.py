"""Case 4's ``frozen-movers``: a trap by a subset of the movers, the others held, is a real trap (issue 24).

On tiny random worlds with two or three movers, every loss it claims is
the exhaustive solver's (an independent reading of the rules), and the
driver's replay under the simulator's rule accepts it.  On paper-2d with
both movers as fast as the robot, unknown before, it proves the loss.
"""

from __future__ import annotations

import pytest

from otg_games.verdicts.counterexample import find_counterexample
from otg_games.verdicts.variants import variant
from otg_games.verdicts.verdict import solve_case
from tests.cases.trap_checks import check_claimed_traps
from tests.reference_scale import scaled


@pytest.mark.parametrize("schedule", ["constant", "paper"])
def test_every_trap_it_claims_is_the_exhaustive_solvers(schedule):
    check_claimed_traps("frozen-movers", schedule, scaled(10), min_movers=2)


def test_it_proves_the_loss_of_paper_2d_with_movers_as_fast_as_the_robot():
    # (chasing-movers, before it in the kind's list, proves it too: forced here)
    world, spec = variant("2d case 4, movers as fast as the robot", "constant")
    verdict = solve_case(world, spec, method="frozen-movers")
    assert verdict.winnable is False and verdict.method == "frozen-movers", verdict.reason
    cx = find_counterexample(world, spec)
    assert cx is not None and not cx.spurious, cx.reason

"""Case 4's ``chasing-movers``: movers chasing the robot by a fixed rule; a trap there is a real trap (issue 24).

Its rule keeps, per state, exactly one of the real rule's moves: the one
whose box centre is nearest the robot (ties: staying, then the lowest
position).  On tiny random worlds with one to three movers every loss it
claims is the exhaustive solver's (an independent reading of the rules)
and the driver's replay under the simulator's rule accepts it; on paper
2D with the movers as fast as the robot it proves the loss, with the
counterexample replayed as real.
"""

from __future__ import annotations

import zlib

import numpy as np
import pytest

from cases import build_case
from cases.kinds.case4.chasing import ChasingMoverRule, box_centres
from cases.methods.explicit import explicit_rule_of
from otg_games.verdicts.counterexample import find_counterexample
from otg_games.verdicts.variants import variant
from otg_games.verdicts.verdict import solve_case
from tests.cases.tiny_cases import random_tiny_case
from tests.cases.trap_checks import check_claimed_traps
from tests.reference_scale import scaled


def test_its_rule_keeps_one_real_move_per_state_the_nearest_to_the_robot():
    rng = np.random.default_rng(zlib.crc32(b"chasing rule"))
    checked = 0
    while checked < 20:
        drawn = random_tiny_case(rng, "4", "constant", max_x=6, max_y=4, max_movers=2)
        if drawn is None:
            continue
        world, spec = drawn
        model = build_case(world, spec)
        real = explicit_rule_of(model)
        if not all(lat.allowed.any() for lat in real.lattices):
            continue
        checked += 1
        chase = ChasingMoverRule(world.grid.n_cells, real.lattices, range(len(real.lattices)), world.grid.centres)
        m = 30
        words = np.stack([real.initial_words()] * m)
        for i, lat in enumerate(real.lattices):  # random allowed positions, random robot cells, no covered path
            words = real._set(words, i, rng.choice(np.flatnonzero(lat.allowed), m))
        cells = rng.integers(0, world.grid.n_cells, m)
        for stage, lat in enumerate(real.lattices):
            p_all, w_all = real.env_moves(stage, cells, words, None)
            p_one, w_one = chase.env_moves(stage, cells, words, None)
            assert np.array_equal(p_one, np.arange(m)[np.isin(np.arange(m), p_all)])  # one each, where any
            centres = box_centres(lat)
            for row in range(m):
                options = real._field(w_all[p_all == row], stage)
                chosen = int(real._field(w_one[p_one == row], stage)[0])
                assert chosen in options.tolist()
                gaps = ((centres[options] - world.grid.centres[cells[row]]) ** 2).sum(axis=1)
                best = ((centres[chosen] - world.grid.centres[cells[row]]) ** 2).sum()
                assert best <= gaps.min() + 1e-9


@pytest.mark.parametrize("schedule", ["constant", "paper"])
def test_every_trap_it_claims_is_the_exhaustive_solvers(schedule):
    check_claimed_traps("chasing-movers", schedule, scaled(10))


def test_it_proves_the_loss_of_paper_2d_with_movers_as_fast_as_the_robot():
    world, spec = variant("2d case 4, movers as fast as the robot", "constant")
    verdict = solve_case(world, spec)
    assert verdict.winnable is False and verdict.method == "chasing-movers", verdict.reason
    cx = find_counterexample(world, spec)
    assert cx is not None and not cx.spurious, cx.reason

"""One check for the case-4 methods that prove traps in a weaker environment: each claim is the exhaustive solver's."""

from __future__ import annotations

import math
import zlib

import numpy as np

from cases import build_case
from cases.methods import Budget, Status, get_method
from otg_games.verdicts.verdict import solve_case
from tests.cases.reference_game import reference_value
from tests.cases.tiny_cases import random_tiny_case


def check_claimed_traps(name: str, schedule: str, draws: int, min_movers: int = 1) -> None:
    """On ``draws`` tiny random case-4 worlds, every loss method ``name`` claims is real.

    Real means the independent exhaustive solver finds no win, and the
    driver's replay under the simulator's rule accepts the play.  The method
    never claims a win, and at least one draw must be a trap.
    """
    rng = np.random.default_rng(zlib.crc32(f"{name} {schedule}".encode()))
    method = get_method(name)
    checked = claimed = 0
    while checked < draws:
        drawn = random_tiny_case(rng, "4", schedule, max_x=5, max_y=3, min_side=1, max_movers=3)
        if drawn is None or len(drawn[1].movers) < min_movers:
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
            verdict = solve_case(world, spec, method=name)  # the driver replays it as real
            assert verdict.winnable is False, verdict.reason
    assert claimed > 0, "no draw was a trap: the draw needs widening"

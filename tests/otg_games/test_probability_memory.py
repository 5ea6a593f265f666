"""The probability route's memory estimate bounds its measured peak: the game, the MDP and the wavefront's waits."""

import json
import subprocess
import sys

import pytest

MEASURE = r"""
import json, sys
import otg_games.probability.exact as P
from cases import build_case, build_case_spec, build_world, estimate_game_size, get_world, paper_case
from cases.game_face import game_face
from otg_games.verdicts.verdict import peak_mib  # VmHWM: getrusage's maximum is inherited from the parent process

corridor = build_world([[0, 24.0], [0, 0.8]], 0.2, [0.2, 0.2], [23.8, 0.2], [], name="corridor")
cube = build_world([[0, 3.2]] * 3, 0.2, [0.2] * 3, [3.0] * 3, [], name="cube")
paper = get_world("paper-2d")
scenarios = {
    "optimal, paper-2d case 1, two cells": (paper, paper_case("1", paper, count=2), "optimal", "loop"),
    "optimal, a cube, case 2a": (cube, build_case_spec(cube, "2a", region=[[0.8, 2.0]] * 3, count=2), "optimal",
                                 "loop"),
    "wavefront, a corridor, case 2a, 30 waits": (corridor, build_case_spec(corridor, "2a",
                                                 region=[[6.0, 9.2], [0, 0.8]], count=3), "wavefront", 30),
}
world, spec, planner, wait = scenarios[sys.argv[1]]
game_face(build_case(world, spec))      # the interpreter, numpy and the model: the baseline
base = peak_mib() * 2**20
needed = {}
guard = P._refuse_over
def spy(n, max_bytes, what):
    needed[what.split(" (")[0]] = n
    guard(n, max_bytes, what)
P._refuse_over = spy
P.case_probability(world, spec, planner=planner, max_wait=wait, method="mdp", max_gib=8)
print(json.dumps({"estimate": max(needed.values()), "used": peak_mib() * 2**20 - base, "checks": len(needed)}))
"""


@pytest.mark.parametrize("scenario", ["optimal, paper-2d case 1, two cells", "optimal, a cube, case 2a",
                                      "wavefront, a corridor, case 2a, 30 waits"])
def test_the_route_estimate_bounds_the_measured_peak(scenario):
    out = subprocess.run([sys.executable, "-c", MEASURE, scenario], capture_output=True, text=True, check=True)
    result = json.loads(out.stdout)
    assert result["used"] <= result["estimate"], result
    assert result["estimate"] <= 4 * max(result["used"], 50 * 2**20), result  # a bound, not a wild guess
    assert result["checks"] == (2 if "waits" in scenario else 1)


def test_the_route_is_refused_before_the_game_is_built_and_the_waits_before_their_copies():
    from abstraction import GameTooLargeError
    from cases import get_world, paper_case
    from otg_games.probability.exact import case_probability

    w = get_world("paper-2d")
    with pytest.raises(GameTooLargeError, match="optimal planner's MDP .* for the game alone"):
        case_probability(w, paper_case("1", w), method="mdp", max_gib=2.5)  # the game alone: 2.33 GiB
    with pytest.raises(GameTooLargeError, match="max_wait = 200 \\(a copy of its [0-9,]+ waiting vertices"):
        case_probability(w, paper_case("2a", w, count=2), planner="wavefront", method="mdp", max_gib=0.25,
                         max_wait=200)

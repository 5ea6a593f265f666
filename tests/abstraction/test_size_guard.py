"""The size guard's estimate bounds the measured peak memory of building and solving, across the case kinds."""

import json
import subprocess
import sys

import pytest

MEASURE = r"""
import json, sys
from cases import build_case, build_case_spec, estimate_game_size, get_world, paper_case
from cases.game_face import game_face
from otg_games.verdicts.verdict import peak_mib  # VmHWM: getrusage's maximum is inherited from the parent process

w = get_world("paper-2d")
specs = {
    "2a": lambda: paper_case("2a", w, count=2),
    "2b": lambda: paper_case("2b", w, count=1, max_total=2),
    "one mover": lambda: build_case_spec(w, "4", movers=[{"box": [[4.0, 4.4], [1.2, 1.6]], "region": [[0, 10], [0, 8]]}]),
    "step beyond the region": lambda: build_case_spec(w, "4", movers=[
        {"box": [[4.0, 4.4], [1.2, 1.6]], "region": [[2.8, 7.2], [0.0, 2.4]], "step": [3.0, 3.0]}]),
    "1, count 1": lambda: paper_case("1", w, count=1),
    "4, the paper's two movers": lambda: paper_case("4", w),
}
spec = specs[sys.argv[1]]()
model = build_case(w, spec)
game_face(model)                        # the interpreter, numpy and the model: the baseline
base = peak_mib() * 2**20
estimate = estimate_game_size(w, spec).bytes
model.rules.solve_product(model, method="explicit", max_bytes=8 * 2**30)   # the product on the coarse face
peak = peak_mib() * 2**20
print(json.dumps({"estimate": estimate, "used": peak - base}))
"""


@pytest.mark.parametrize("scenario", ["2a", "2b", "one mover", "step beyond the region", "1, count 1",
                                      "4, the paper's two movers"])
def test_the_estimate_bounds_the_measured_peak(scenario):
    out = subprocess.run([sys.executable, "-c", MEASURE, scenario], capture_output=True, text=True, check=True)
    result = json.loads(out.stdout)
    assert result["used"] <= result["estimate"], result
    assert result["estimate"] <= 6 * max(result["used"], 50 * 2**20), result  # a bound, not a wild guess

"""A scenario's [drone] table reaches the drone, and nowhere else."""

import json

import pytest

from abstraction import InputError
from otg_games.cli import main
from otg_games.drone.model import DroneParams

WORLD = """[world]
bounds = [[0, 4], [0, 2.4], [0, 2.4]]
h = 0.2
start = [0.2, 1.2, 1.2]
goal = [3.8, 1.2, 1.2]
"""


def test_the_table_sets_the_drones_parameters(tmp_path, capsys):
    path = tmp_path / "drone.toml"
    path.write_text(WORLD + "\n[drone]\nv_max = 1.0\ntau = 0.2\n")
    trace = tmp_path / "run.json"
    assert main(["simulate", str(path), "--kinodynamic", "--trace", str(trace), "--json"]) == 0
    flight = json.loads(trace.read_text())["flight"]
    assert flight["tau"] == 0.2
    speeds = [state[5] for state in flight["states"]]
    assert max(speeds) > 0.5 + 1e-9  # faster than the paper's 0.5 m/s bound: the table's bound is used
    assert max(speeds) <= 1.0 + 1e-9
    capsys.readouterr()
    path.write_text(WORLD)
    assert main(["simulate", str(path), "--kinodynamic", "--trace", str(trace), "--json", "--force"]) == 0
    assert max(s[5] for s in json.loads(trace.read_text())["flight"]["states"]) <= 0.5 + 1e-9


@pytest.mark.parametrize("table, words", [({"v_max": 0}, "drone.v_max must be positive"),
                                          ({"substeps": 1.5}, "drone.substeps"),
                                          ({"theta_max": 1.6}, "below pi/2"),
                                          ({"kind": 1}, "unknown key"),
                                          ({"v_max": 1e-300}, "outside the range the model is built for"),
                                          ({"tau": 1e6}, "drone.tau = 1000000.0 s is outside the range"),
                                          ({"substeps": 10**9}, "more than 1,000")])
def test_bad_tables_are_refused(table, words):
    with pytest.raises(InputError, match=words):
        DroneParams.from_table(table)

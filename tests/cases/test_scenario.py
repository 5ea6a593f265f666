"""TOML worlds and scenarios; every error names its field."""

import pytest

from abstraction import InputError
from cases import get_world, load_scenario, paper_case, resolve_scenario

DOORWAY = """
[world]
name = "doorway"
bounds = [[0, 4], [0, 2.4]]
h = 0.2
start = [0.2, 0.2]
goal = [3.8, 0.2]
obstacles = [[[1.8, 2.2], [0.4, 2.4]]]

[case]
kind = "4"
period = 2

[[case.movers]]
box = [[2.2, 2.6], [0.0, 0.4]]
region = [[2.2, 4.0], [0.0, 2.4]]
step = [0.4, 0.4]
"""


def write(tmp_path, text, name="s.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_loads_world_and_case(tmp_path):
    sc = load_scenario(write(tmp_path, DOORWAY))
    assert sc.world.name == "doorway" and sc.world.grid.shape == (10, 6)
    assert sc.case.kind == "4" and sc.case.period == 2
    assert sc.case.movers[0].step.tolist() == [0.4, 0.4]


def test_defaults_h_and_mover_step(tmp_path):
    text = DOORWAY.replace("h = 0.2\n", "").replace("step = [0.4, 0.4]\n", "")
    sc = load_scenario(write(tmp_path, text))
    assert sc.world.grid.h == 0.2
    assert sc.case.movers[0].step.tolist() == [0.4, 0.2]


def test_resolve_overrides_the_case_kind(tmp_path):
    path = write(tmp_path, DOORWAY)
    world, spec = resolve_scenario(str(path), "3", count=2)
    assert spec.kind == "3" and spec.count == 2 and spec.period == 2


def test_resolve_takes_a_path_as_it_takes_its_string(tmp_path):
    path = write(tmp_path, DOORWAY)
    (w1, s1), (w2, s2) = resolve_scenario(path), resolve_scenario(str(path))
    assert w1.name == w2.name and w1.start_cell == w2.start_cell and (s1.kind, s1.period) == (s2.kind, s2.period)
    with pytest.raises(InputError, match="TOML file's path"):
        resolve_scenario(42)


@pytest.mark.parametrize(
    "old, new, words",
    [
        ('bounds = [[0, 4], [0, 2.4]]', 'bounds = [[4, 0], [0, 2.4]]', "world.bounds is empty or inverted on axis 0"),
        ('start = [0.2, 0.2]', 'start = [5.0, 0.2]', r"world.start \[5.0, 0.2\] lies outside X"),
        ('goal = [3.8, 0.2]', 'goal = [2.0, 1.0]', "world.goal .* blocked by a static obstacle"),
        ('h = 0.2', 'h = -1', "world.h .* must be positive"),
        ('h = 0.2', 'h = "big"', "h must be a number"),
        ('obstacles = [[[1.8, 2.2], [0.4, 2.4]]]', 'obstacles = [[[1.8, 1.8], [0.4, 2.4]]]',
         r"obstacles\[0\] is empty or inverted on axis 0"),
        ('kind = "4"', 'kind = "5"', "case.kind must be one of"),
        ('period = 2', 'period = 0', "case.period must be at least 1"),
        ('box = [[2.2, 2.6], [0.0, 0.4]]', 'box = [[2.2, 2.6]]', r"case.movers\[0\].box must be 2"),
        ('step = [0.4, 0.4]', 'step = [0.4, -1]', r"case.movers\[0\].step must be 2 non-negative"),
        ('name = "doorway"', 'nmae = "doorway"', "unknown key"),
        ('start = [0.2, 0.2]', 'start = [0.2, nan]', "world.start must be finite"),
    ],
)
def test_bad_fields_are_named(tmp_path, old, new, words):
    assert old in DOORWAY
    with pytest.raises(InputError, match=words):
        load_scenario(write(tmp_path, DOORWAY.replace(old, new)))


def test_malformed_and_missing_files(tmp_path):
    with pytest.raises(InputError, match="malformed TOML"):
        load_scenario(write(tmp_path, "[world\nbounds = 3"))
    with pytest.raises(InputError, match="cannot read"):
        load_scenario(tmp_path / "absent.toml")
    with pytest.raises(InputError, match="world.bounds is required"):
        load_scenario(write(tmp_path, "[world]\nstart = [0, 0]\ngoal = [1, 1]\n"))
    with pytest.raises(InputError, match="case.region is required"):
        load_scenario(write(tmp_path, DOORWAY.replace('kind = "4"', 'kind = "1"')))


def test_unknown_world_and_case():
    with pytest.raises(InputError, match="unknown world 'paper-9d'"):
        get_world("paper-9d")
    with pytest.raises(InputError, match="unknown case '7'"):
        paper_case("7")


def test_the_schema_document_examples_load_and_every_kind_has_one():
    """docs/scenarios.md: the world example, and each case example in that world, load."""
    import re
    from pathlib import Path

    from cases import CASE_KINDS, parse_scenario

    try:
        import tomllib
    except ImportError:  # Python 3.10
        import tomli as tomllib

    text = (Path(__file__).resolve().parents[2] / "docs" / "scenarios.md").read_text()
    blocks = re.findall(r"```toml\n(.*?)```", text, flags=re.S)
    world = next(b for b in blocks if "[world]" in b).split("[case]")[0]
    kinds, drones, missions = [], 0, 0
    mover_case = next(b for b in blocks if "[[case.movers]]" in b)
    for block in blocks:
        if "[mission]" in block:  # every mission example loads in the world with the case-4 example's mover
            from cases.scenario import scenario_mission  # noqa: F401  (the missions' reader)

            scenario = parse_scenario(tomllib.loads(world + mover_case + block), source="docs/scenarios.md")
            assert scenario.mission_table is not None
            missions += 1
            continue
        if "[drone]" in block:  # the drone table's example: the drone model reads it
            from otg_games.drone.model import DroneParams

            scenario = parse_scenario(tomllib.loads(world + block), source="docs/scenarios.md")
            assert DroneParams.from_table(scenario.drone) != DroneParams()
            drones += 1
            continue
        case = block[block.index("[case]"):]
        scenario = parse_scenario(tomllib.loads(world + case), source="docs/scenarios.md")
        kinds.append(scenario.case.kind)
    assert sorted(kinds) == sorted(CASE_KINDS) and drones == 1 and missions == 10
    for key in ("name", "bounds", "h", "start", "goal", "obstacles", "obstacle_rule", "corner_cutting", "kind",
                "period", "schedule", "region", "count", "max_total", "box", "step", "psi_max", "theta_max", "v_max",
                "omega_max", "alpha_max", "a_max", "tau", "substeps", "reach", "avoid", "sequence", "patrol",
                "respond", "persist", "finite", "ltl", "guarantee", "assume", "inputs"):
        assert f"`{key}`" in text, key


def test_unknown_keys_point_to_the_schema(tmp_path):
    path = tmp_path / "u.toml"
    path.write_text('[world]\nbounds = [[0, 4], [0, 2.4]]\nstart = [0.2, 0.2]\ngoal = [3.8, 0.2]\ncolour = 1\n')
    with pytest.raises(InputError, match="docs/scenarios.md"):
        load_scenario(path)

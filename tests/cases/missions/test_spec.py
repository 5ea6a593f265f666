"""Missions as written: patterns become formulas, and every mistake is named."""

from __future__ import annotations

import pytest

from cases import build_world, get_world, parse_scenario
from cases.missions import MissionError, build_mission, parse_mission

WORLD = get_world("paper-2d")
R = {"a": [[0, 1], [0, 1]], "b": [[9, 10], [7, 8]]}


@pytest.mark.parametrize("pattern,expected", [
    (dict(reach=["a", "b"]), ["F a", "F b"]),
    (dict(avoid="a"), ["G !a"]),
    (dict(sequence=["a", "b", "goal"]), ["F (a & (F (b & (F goal))))"]),
    (dict(patrol=["a", "b"]), ["G (F a)", "G (F b)"]),
    (dict(respond=[{"when": "a", "visit": "b"}]), ["G (a -> (F b))"]),
    (dict(persist="a"), ["F (G a)"]),
    (dict(finite=["a"]), ["F (G !a)"]),
    (dict(ltl="G F a & G !b"), ["(G (F a)) & (G !b)"]),
])
def test_patterns_are_formulas(pattern, expected):
    assert [str(g) for g in build_mission(WORLD, regions=R, **pattern).guarantees] == expected


@pytest.mark.parametrize("kwargs,message", [
    (dict(reach="c"), "unknown atom 'c'"),
    (dict(regions={"G": [[0, 1], [0, 1]]}, reach="G"), "reserved"),
    (dict(regions={"goal": [[0, 1], [0, 1]]}, reach="goal"), "built-in atom"),
    (dict(regions={"1a": [[0, 1], [0, 1]]}, reach="a"), "is not a name"),
    (dict(regions={"a": [[0, 1]]}, reach="a"), "mission.regions.a"),
    (dict(regions=R), "has no objective"),
    (dict(regions=R, events={"e": {"mover": 0, "box": [[0, 1], [0, 1]]}}, reach="a"), "mover's number"),
    (dict(regions=R, events={"e": {"what": 1}}, reach="a"), "obstacle = box"),
    (dict(regions=R, flags={"f": {"set": "F a"}}, reach="f"), "state formulas"),
    (dict(regions=R, respond=[{"when": "a"}]), "when = formula, visit = formula"),
    (dict(regions=R, inputs="req", reach="a"), "list of names"),
    (dict(regions=R, inputs=["a"], reach="a"), "already the name"),
])
def test_mistakes_are_named(kwargs, message):
    kwargs.setdefault("regions", R)
    with pytest.raises(MissionError, match=message):
        build_mission(WORLD, **kwargs)


def test_mover_events_are_checked_against_the_case():
    with pytest.raises(MissionError, match="the case has 2 mover"):
        build_mission(WORLD, regions=R, events={"e": {"mover": 3, "box": [[0, 1], [0, 1]]}}, reach="a", n_movers=2)


def test_toml_mission_table_is_validated_when_read():
    world = {"bounds": [[0, 2], [0, 2]], "h": 0.5, "start": [0.5, 0.5], "goal": [1.5, 1.5]}
    scenario = parse_scenario({"world": world, "mission": {"patrol": ["goal", "start"]}})
    assert scenario.mission_table == {"patrol": ["goal", "start"]}
    with pytest.raises(MissionError, match="unknown key"):
        parse_scenario({"world": world, "mission": {"visit": ["goal"]}})
    with pytest.raises(MissionError, match="unknown atom"):
        parse_scenario({"world": world, "mission": {"reach": ["dock"]}})


def test_parse_mission_needs_a_table():
    with pytest.raises(MissionError, match="must be a table"):
        parse_mission(["reach"], build_world([[0, 1], [0, 1]], 0.25, [0.1, 0.1], [0.9, 0.9]))


def test_json_round_trip_keeps_the_formulas():
    m = build_mission(WORLD, regions=R, inputs=["req"], flags={"f": {"set": "req", "clear": "a"}},
                      assume="G F req", guarantee=["G F !f"])
    data = m.to_json()
    assert data["assume"] == ["G (F req)"] and data["guarantee"] == ["G (F !f)"]
    assert data["flags"] == {"f": {"set": "req", "clear": "a"}}

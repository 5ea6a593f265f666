"""The case-kind registry: one class per kind, looked up by name, extensible from user code."""

import ast
import importlib.util
from pathlib import Path

import numpy as np
import pytest

from abstraction import InputError
from cases import (
    CASE_KINDS, CaseKind, build_case, case_kind_names, check_case, get_case_kind, get_world, paper_case,
    register_case_kind, resolve_scenario, unregister_case_kind,
)
from cases.kinds.static import StaticKind
from otg_games.cli import main

REPO = Path(__file__).resolve().parents[2]
PACKAGES = ["solvers", "abstraction", "cases", "otg_games"]


def test_the_built_in_kinds_are_registered_in_the_paper_order():
    assert CASE_KINDS == ("static", "1", "2a", "2b", "3", "4")
    assert case_kind_names()[:6] == CASE_KINDS
    assert [get_case_kind(k).waits_when_blocked for k in CASE_KINDS] == [False, True, True, True, False, False]
    assert all(isinstance(get_case_kind(k), CaseKind) for k in CASE_KINDS)


def test_registry_errors_name_the_problem():
    with pytest.raises(InputError, match="unknown case '9'"):
        get_case_kind("9")
    with pytest.raises(InputError, match="built-in case kind; choose another"):
        register_case_kind(StaticKind, replace=True)
    with pytest.raises(InputError, match="must subclass"):
        register_case_kind(object())  # type: ignore[arg-type]
    with pytest.raises(InputError, match="built-in"):
        unregister_case_kind("2a")

    class Nameless(CaseKind):
        pass

    with pytest.raises(InputError, match="non-empty name"):
        register_case_kind(Nameless)


def _kind_comparisons(path: Path):
    """Comparisons of a name or attribute called *kind* with a string literal (or a tuple of them)."""
    tree = ast.parse(path.read_text())

    def is_kind(node):
        name = node.id if isinstance(node, ast.Name) else node.attr if isinstance(node, ast.Attribute) else ""
        return "kind" in name.lower()

    def is_literal(node):
        if isinstance(node, ast.Constant):
            return isinstance(node.value, str)
        if isinstance(node, (ast.Tuple, ast.List, ast.Set)):
            return any(isinstance(e, ast.Constant) and isinstance(e.value, str) for e in node.elts)
        return False

    for node in ast.walk(tree):
        if isinstance(node, ast.Compare):
            sides = [node.left, *node.comparators]
            if any(is_kind(s) for s in sides) and any(is_literal(s) for s in sides):
                yield node.lineno


@pytest.mark.parametrize("package", PACKAGES)
def test_no_module_outside_the_registry_compares_a_case_kind_to_a_literal(package):
    found = []
    for path in (REPO / package).rglob("*.py"):
        if path.parent.name == "kinds" and path.parent.parent.name == "cases":
            continue
        found += [f"{path.relative_to(REPO)}:{line}" for line in _kind_comparisons(path)]
    assert not found, f"case kinds compared to string literals outside cases/kinds: {found}"


def test_the_scan_finds_a_comparison(tmp_path):
    bad = tmp_path / "bad.py"
    bad.write_text("if case.kind in ('1', '2a'):\n    pass\nif kind == '4':\n    pass\n")
    assert list(_kind_comparisons(bad)) == [1, 3]


@pytest.mark.parametrize("kind", CASE_KINDS)
def test_every_built_in_kind_keeps_its_contract(kind):
    world = get_world("paper-2d")
    count = {"2b": {"count": 1, "max_total": 2}, "3": {"count": 1, "max_total": 1}}.get(kind, {"count": 1})
    model = build_case(world, paper_case(kind, world, **count))
    assert check_case(model, seeds=range(4), changes=6) == 24


def _door_example():
    spec = importlib.util.spec_from_file_location("custom_case_kind", REPO / "examples" / "custom_case_kind.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture
def door(tmp_path):
    module = _door_example()
    register_case_kind(module.DoorKind, replace=True)
    toml = tmp_path / "door.toml"
    toml.write_text(module.SCENARIO)
    yield toml
    unregister_case_kind("door")


def test_a_registered_kind_works_in_simulate_and_solve(door, capsys):
    import json

    assert main(["simulate", str(door), "--seed", "1", "--json"]) == 0
    sim = json.loads(capsys.readouterr().out)
    assert sim["case"] == "door" and sim["outcome"] == "reached"
    assert main(["solve", str(door), "--json"]) == 0
    solved = json.loads(capsys.readouterr().out)
    assert solved["winnable"] is True and solved["worst_case_steps"] >= 8
    # --case picks it up as well, and the contract holds
    assert main(["simulate", str(door), "--case", "door", "--json"]) == 0
    world, spec = resolve_scenario(str(door))
    assert check_case(build_case(world, spec), seeds=range(5)) > 0


def test_a_registered_kind_runs_and_replays_by_its_own_rules(door):
    from cases.replay import judge_face_play
    from otg_games import find_counterexample, run_on_the_go, solve_case

    world, spec = resolve_scenario(str(door))
    model = build_case(world, spec)
    door_cells = set(np.flatnonzero(model.region_cells & ~model.protected).tolist())
    trace = run_on_the_go(world, spec, seed=0)
    assert trace.outcome.value == "reached"
    closed = [set(cells) for cells in trace.obstacles]
    assert door_cells in closed and set() in closed            # the door really closes and opens again
    for step, cell in enumerate(trace.cells):
        assert cell not in set(trace.obstacles_at(step))          # never closed on the robot
    # winnable, so no counterexample; the kind's replay accepts its own moves and refuses a wrong one
    verdict = solve_case(world, spec)
    assert verdict.winnable and find_counterexample(world, spec) is None
    face = solve_case(world, spec, method="face-product")
    env = face.encoding.env
    outside = next(c for c in range(world.grid.n_cells) if c not in door_cells and not world.static_blocked[c])
    assert model.rules.replay_change(model, env, 0, 1, [outside], None, 1).legal        # open -> closed
    assert not model.rules.replay_change(model, env, 0, 0, [outside], None, 1).legal    # must close
    play = judge_face_play(model, face.encoding, [face.encoding.initial_vertex])   # judged by the kind's replay
    assert not play.spurious and play.reason == "every environment change is one the real case can make"


def test_a_kind_name_unknown_to_the_registry_is_refused_in_toml(tmp_path):
    toml = tmp_path / "x.toml"
    toml.write_text('[world]\nbounds = [[0, 1], [0, 1]]\nh = 0.25\nstart = [0.1, 0.1]\ngoal = [0.9, 0.9]\n'
                    '[case]\nkind = "door"\n')
    with pytest.raises(InputError, match="case.kind must be one of"):
        resolve_scenario(str(toml))


def test_a_face_too_large_for_memory_is_refused_before_it_is_allocated():
    """paper-3d-a, case 2a, two cells of a 1,288-cell region per change: 830,117 sets x 15,625 cells (24 GiB)."""
    import resource

    from cases import build_case, get_world, paper_case
    from cases.methods import ShapeRefused, get_method

    world = get_world("paper-3d-a")
    spec = paper_case("2a", world, count=2, period=2, region=[[3.0, 6.4], [3.2, 7.2], [0.0, 9.2]])
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    refusal = get_method("face-product").applies(build_case(world, spec))
    assert isinstance(refusal, ShapeRefused) and "the memory ceiling" in refusal.message
    assert resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before < 1 << 20  # under 1 GiB more (in KiB)


def test_a_face_is_refused_against_the_users_own_lower_ceiling():
    """A face that fits the default ceiling but not ``max_gib``: refused under it, not allocated past it."""
    from cases import build_case, get_world, paper_case
    from cases.methods import MethodRefusedError
    from otg_games.verdicts.verdict import solve_case

    world = get_world("paper-2d")
    spec = paper_case("2a", world, count=2)  # thousands of sets over 2,000 cells: megabytes
    assert solve_case(world, spec, method="face-product", max_gib=1.0).winnable is not None
    with pytest.raises(MethodRefusedError, match="the memory ceiling is 1.00e-04 GiB"):
        solve_case(world, spec, method="face-product", max_gib=1e-4)
    assert build_case(world, spec) is not None

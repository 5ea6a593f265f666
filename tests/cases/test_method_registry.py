"""Every registered (kind, method) pair agrees with the exact explicit game on random tiny worlds (issue 23).

The test reads the registries when it is collected, so a kind or method a
user registers before the suite runs is checked the same way (the door of
``examples/custom_case_kind.py`` is registered here for that).  Where a
method decides a draw, its verdict is the explicit game's and its bounds
contain the explicit game's minimax; where it refuses, the refusal is a
typed :class:`cases.methods.Refusal` with a message.
"""

from __future__ import annotations

import importlib.util
import json
import zlib
from pathlib import Path

import numpy as np
import pytest

from cases import case_kind_names, get_case_kind, register_case_kind
from cases.methods import Budget, MethodRefusedError, Refusal, Status, get_method, method_names
from otg_games.cli import main
from otg_games.verdicts.verdict import solve_case
from tests.cases.tiny_cases import random_tiny_case
from tests.reference_scale import scaled

_example = Path(__file__).resolve().parents[2] / "examples" / "custom_case_kind.py"
_spec = importlib.util.spec_from_file_location("custom_case_kind", _example)
_door = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_door)
register_case_kind(_door.DoorKind, replace=True)

PAIRS = [(kind, name) for kind in case_kind_names() for name in get_case_kind(kind).methods]


def test_every_method_declares_itself():
    for name in method_names():
        method = get_method(name)
        assert method.name == name and method.description.strip() and "\n" not in method.description
        assert method.proves.verdicts <= {"winnable", "not winnable"} and method.proves.steps in (
            "exact", "upper bound", "bounds")


@pytest.mark.parametrize("kind, name", PAIRS)
def test_every_kind_method_pair_agrees_with_the_explicit_game(kind, name):
    register_case_kind(_door.DoorKind, replace=True)  # another test may have restored the registry since collection
    rng = np.random.default_rng(zlib.crc32(f"{kind} {name}".encode()))
    method = get_method(name)
    for draw in range(scaled(12)):
        wider = draw % 3 == 2  # a third of the draws: worlds one cell wide among them, up to three movers
        drawn = random_tiny_case(rng, kind, ("constant", "paper")[draw % 2], min_side=1 if wider else 2,
                                 max_movers=3 if wider else 2)
        if drawn is None:
            continue
        world, spec = drawn
        from cases import build_case

        model = build_case(world, spec)
        refusal = method.applies(model)
        if refusal is not None:
            assert isinstance(refusal, Refusal) and refusal.message
            continue
        exact = solve_case(world, spec, method="explicit")
        result = method.solve(model, Budget())
        if result.status is Status.UNKNOWN:
            assert isinstance(result.refusal, Refusal) and result.refusal.message
            continue
        verdict = solve_case(world, spec, method=name)  # through the driver: a loss is replayed as real
        if verdict.winnable is None:
            continue  # the method's loss did not replay (a face's spurious play): the driver said unknown
        assert verdict.winnable == exact.winnable, (kind, name, spec.period, spec.schedule, verdict.reason)
        if exact.winnable and exact.steps_exact:
            assert verdict.steps_lower <= exact.worst_case_steps <= verdict.steps_upper, (
                kind, name, verdict.steps_lower, exact.worst_case_steps, verdict.steps_upper)
            if verdict.steps_exact:
                assert verdict.worst_case_steps == exact.worst_case_steps


def test_a_forced_method_that_is_not_the_kinds_is_refused_with_a_typed_reason(capsys):
    from cases import get_world, paper_case

    w = get_world("paper-2d")
    with pytest.raises(MethodRefusedError) as refused:
        solve_case(w, paper_case("2a", w), method="most-vital")
    assert refused.value.refusal.method == "most-vital" and "not a method of case kind '2a'" in str(refused.value)
    assert main(["solve", "paper-2d", "--case", "2a", "--method", "outrun"]) == 2
    assert "outrun is not a method of case kind '2a'" in capsys.readouterr().err
    assert main(["solve", "paper-2d", "--case", "2a", "--schedule", "paper", "--method", "period-one"]) == 2
    assert "period-one handles the constant schedule" in capsys.readouterr().err


def test_otg_methods_lists_every_kind_and_method(capsys):
    assert main(["methods", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert {row["name"] for row in out["methods"]} == set(method_names())
    assert out["kinds"]["4"] == list(get_case_kind("4").methods)
    assert main(["methods"]) == 0
    text = capsys.readouterr().out
    assert "case 4: explicit -> outrun" in text and "bit-rows" in text

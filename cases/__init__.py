"""Worlds and the dynamic-environment cases of the paper.

* :func:`get_world` / :data:`WORLDS` — the built-in worlds ``paper-2d``,
  ``paper-3d-a``, ``paper-3d-b``; :func:`build_world` for your own;
  :func:`load_scenario` for TOML files.
* The case kinds — one class per kind (static, 1, 2a, 2b, 3, 4) in a
  registry (:mod:`cases.kinds`): :class:`CaseKind` is the contract,
  :func:`register_case_kind` adds your own, :func:`get_case_kind` and
  :func:`case_kind_names` look them up.
* :func:`paper_case` / :func:`build_case_spec` — a case with its
  parameters; :func:`build_case` pairs it with a world into a
  :class:`CaseModel` whose simulator face is ``reset`` / ``step``.
* :func:`game_face`, :func:`build_game`, :func:`estimate_game_size` — the
  game face and the product game; :func:`check_case` — the contract
  (simulator inside the game face) run over any case.
* :func:`read_map`, :func:`read_scenarios` — Moving AI benchmark files.

>>> import numpy as np
>>> model = build_case(get_world("paper-2d"), paper_case("1"))
>>> state = model.step(np.random.default_rng(1), model.reset(), [model.world.start_cell])
>>> int(model.occupancy(state).sum())
3
"""

from cases.builtin import WORLDS, get_world, list_worlds, paper_case
from cases.check import CaseContractError, check_case
from cases.env_state import EnvState
from cases.game import build_game, estimate_game_size
from cases.game_face import abstract_state, game_face
from cases.kinds import (
    CASE_KINDS, MOVER_RETRIES, CaseKind, ReplayStep, case_kind_names, get_case_kind, register_case_kind,
    unregister_case_kind,
)
from cases.models import CaseModel, build_case
from cases.movingai import MovingAIMap, MovingAIScenario, read_map, read_scenarios
from cases.parameters import build_case_spec
from cases.scenario import Scenario, load_scenario, parse_scenario, resolve_scenario
from cases.spec import SCHEDULES, CaseSpec, MoverSpec, change_times, next_period
from cases.world import World, build_world

__all__ = [
    "change_times",
    "next_period",
    "World",
    "build_world",
    "WORLDS",
    "get_world",
    "list_worlds",
    "paper_case",
    "CaseSpec",
    "MoverSpec",
    "build_case_spec",
    "CASE_KINDS",
    "SCHEDULES",
    "CaseKind",
    "ReplayStep",
    "register_case_kind",
    "unregister_case_kind",
    "get_case_kind",
    "case_kind_names",
    "CaseModel",
    "EnvState",
    "build_case",
    "MOVER_RETRIES",
    "Scenario",
    "load_scenario",
    "parse_scenario",
    "resolve_scenario",
    "MovingAIMap",
    "MovingAIScenario",
    "read_map",
    "read_scenarios",
    "game_face",
    "abstract_state",
    "build_game",
    "estimate_game_size",
    "check_case",
    "CaseContractError",
]

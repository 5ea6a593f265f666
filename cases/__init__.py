"""Worlds and the dynamic-environment cases of the paper.

* :func:`get_world` / :data:`WORLDS` — the built-in worlds ``paper-2d``,
  ``paper-3d-a``, ``paper-3d-b``; :func:`build_world` for your own;
  :func:`load_scenario` for TOML files.
* :func:`paper_case` / :func:`build_case_spec` — a case (static, 1, 2a,
  2b, 3, 4) with its parameters; :func:`build_case` pairs it with a world
  into a :class:`CaseModel` whose simulator face is ``reset`` / ``step``.

>>> import numpy as np
>>> model = build_case(get_world("paper-2d"), paper_case("1"))
>>> state = model.step(np.random.default_rng(1), model.reset(), [model.world.start_cell])
>>> int(model.occupancy(state).sum())
3
"""

from cases.builtin import WORLDS, get_world, list_worlds, paper_case
from cases.check import CaseContractError, check_case
from cases.game import build_game, estimate_game_size
from cases.game_face import abstract_state, game_face
from cases.models import MOVER_RETRIES, CaseModel, EnvState, build_case
from cases.pursuit import PursuitResult, build_pursuit_game, cell_walker, pursuit_world, pursuit_zone, solve_pursuit
from cases.movingai import MovingAIMap, MovingAIScenario, read_map, read_scenarios
from cases.scenario import Scenario, load_scenario, parse_scenario, resolve_scenario
from cases.spec import CASE_KINDS, SCHEDULES, CaseSpec, MoverSpec, build_case_spec
from cases.world import World, build_world

__all__ = [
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
    "build_pursuit_game",
    "pursuit_world",
    "cell_walker",
    "pursuit_zone",
    "solve_pursuit",
    "PursuitResult",
]

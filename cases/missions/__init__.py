"""Missions: temporal specifications over regions and events, solved as games on the scenario's product.

* :mod:`cases.missions.ltl` — the formula syntax;
* :mod:`cases.missions.spec` — a mission's atoms and patterns (``[mission]`` in TOML, :func:`build_mission`);
* :mod:`cases.missions.compile` — the translation into a deterministic monitor and a GR(1) / co-Büchi / parity
  condition (refusing exactly what it cannot translate);
* :mod:`cases.missions.product` — the product with the scenario's explicit game;
* :mod:`cases.missions.letters` — the atoms the monitor reads at every vertex;
* :mod:`cases.missions.conditions` — the condition's solver on the product (GR(1), co-Büchi, parity);
* :mod:`cases.missions.counterexample` — an unrealizable mission's play, checked and replayed;
* :mod:`cases.missions.long_periods` — the paper's schedule when the environment never settles: the finite
  games that bound it;
* :mod:`cases.missions.results` — the verdict, the strategy with memory, the counterexample;
* :mod:`cases.missions.solve` — :func:`solve_mission`: which game, which route.

>>> from cases import build_world, build_case, build_case_spec
>>> world = build_world(bounds=[[0, 1.2], [0, 0.8]], h=0.2, start=[0.1, 0.1], goal=[1.1, 0.7])
>>> m = build_mission(world, regions={"a": [[0, 0.4], [0, 0.4]]}, patrol=["a", "goal"])
>>> solve_mission(build_case(world, build_case_spec(world, "static")), m).realizable
True
"""

from cases.missions.compile import CompiledMission, compile_mission
from cases.missions.ltl import Formula, LTLSyntaxError, parse_ltl
from cases.missions.results import MissionCounterexample, MissionResult, MissionStrategy
from cases.missions.solve import solve_mission
from cases.missions.spec import Mission, MissionError, build_mission, parse_mission

__all__ = ["Formula", "parse_ltl", "LTLSyntaxError", "Mission", "MissionError", "build_mission", "parse_mission",
           "CompiledMission", "compile_mission", "MissionResult", "MissionStrategy", "MissionCounterexample",
           "solve_mission"]

"""otg-games: on-the-go path planning and repair, built on two-player games.

What users touch: the on-the-go loop (:func:`run_on_the_go`), which drives
any agent (:class:`GridAgent` with a planner — :class:`WavefrontPlanner`,
:class:`AStarPlanner`, :class:`GamePlanner` — or the drone,
:class:`DroneAgent`, and :class:`SynthesizedDroneAgent`, the drone with a
controller synthesized on its abstraction), traces, verdicts (:func:`solve_case`) and
counterexamples (:func:`find_counterexample`), missions (:func:`build_mission`,
:func:`solve_scenario_mission`, :func:`run_mission`: temporal objectives over
regions, solved as GR(1) / co-Büchi / parity games and played on the go), and
the ``otg`` command line.  Plotting lives in :mod:`otg_games.plotting`
(imported on demand: ``import otg_games`` does not import matplotlib).

>>> from otg_games import get_world, paper_case, run_on_the_go, solve_case
>>> run_on_the_go(get_world("paper-2d"), paper_case("3"), seed=1).outcome.value
'reached'
>>> solve_case(get_world("paper-2d"), paper_case("1", count=2)).worst_case_steps
47
"""

from abstraction import GameTooLargeError, Grid, InputError
from cases import CaseSpec, World, build_world, get_world, list_worlds, load_scenario, paper_case
from cases.missions import Mission, MissionResult, build_mission
from otg_games.agents import Agent, AgentStep, AgentView, GridAgent, PlanResult, Stop
from otg_games.drone.agent import DroneAgent
from otg_games.drone.synthesized import SynthesizedDroneAgent
from otg_games.loop import run_on_the_go, simulate
from otg_games.missions import counterexample_trace, run_mission, solve_scenario_mission
from otg_games.planners import AStarPlanner, Planner, WavefrontPlanner, get_planner, wavefront_labels
from otg_games.verdicts.counterexample import Counterexample, find_counterexample
from otg_games.verdicts.game_planner import GamePlanner
from otg_games.trace import FlightRecord, LassoRecord, Outcome, PlannerStats, Trace, load_trace
from otg_games.verdicts.verdict import Verdict, solve_case

__version__ = "0.1.0"

__all__ = [
    "Grid",
    "World",
    "CaseSpec",
    "build_world",
    "get_world",
    "list_worlds",
    "load_scenario",
    "paper_case",
    "run_on_the_go",
    "simulate",
    "Agent",
    "AgentView",
    "AgentStep",
    "PlanResult",
    "Stop",
    "GridAgent",
    "DroneAgent",
    "SynthesizedDroneAgent",
    "Planner",
    "WavefrontPlanner",
    "AStarPlanner",
    "get_planner",
    "wavefront_labels",
    "Trace",
    "Outcome",
    "FlightRecord",
    "LassoRecord",
    "PlannerStats",
    "load_trace",
    "solve_case",
    "Verdict",
    "find_counterexample",
    "Counterexample",
    "GamePlanner",
    "Mission",
    "MissionResult",
    "build_mission",
    "solve_scenario_mission",
    "run_mission",
    "counterexample_trace",
    "InputError",
    "GameTooLargeError",
]

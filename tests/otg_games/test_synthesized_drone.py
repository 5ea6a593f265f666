"""The drone flown on the go by a synthesized controller: the guarantee held, kept, renewed or lost as it should."""

import json

import numpy as np
import pytest

from abstraction import InputError
from cases import build_case_spec, build_world
from otg_games.agents import AgentView
from otg_games.cli import main
from otg_games.drone.model import DroneParams
from otg_games.drone.controller import cells_of
from otg_games.drone.lattice import GUARANTEED_LATTICE, DroneLattice
from otg_games.loop import run_on_the_go
from otg_games.drone.synthesized import SynthesizedDroneAgent
from otg_games.trace import Trace

ROOM = dict(bounds=[[0, 4], [0, 4], [0, 2.4]], h=0.2, start=[0.6, 0.6, 1.0], goal=[3.4, 3.4, 1.4], name="wall-room")
WALL = [[1.6, 2.0], [0.0, 2.4], [0.0, 2.4]]  # a wall with a 1.6 m gap at high y


def room(*extra):
    return build_world(**ROOM, obstacles=[WALL, *extra])


def check_flight(trace, world, blocked_at):
    """Every sampled state in a free cell of the occupancy in force, states and inputs within the paper's bounds."""
    p = DroneParams()
    states = np.asarray(trace.flight.states)
    cells, inside = cells_of(world.grid, states[:, :3])
    assert inside.all()
    for step, cell in enumerate(cells, start=1):
        assert not blocked_at(step)[cell]
    assert (np.abs(states[:, 3:]) <= np.array([p.psi_max, p.theta_max, p.v_max]) + 1e-9).all()
    assert (np.abs(np.asarray(trace.flight.inputs)) <= np.array([p.omega_max, p.alpha_max, p.a_max]) + 1e-9).all()


def test_static_run_holds_the_guarantee_to_the_goal_region_within_its_bound():
    world = room()
    trace = run_on_the_go(world, build_case_spec(world, "static"), SynthesizedDroneAgent(), seed=0)
    f = trace.flight
    assert trace.outcome.value == "reached"
    assert f.controller == "synthesized" and f.guarantee.startswith("held")
    assert 0 < f.guaranteed_intervals <= f.guarantee_bound
    assert f.guaranteed_intervals % GUARANTEED_LATTICE.intervals == 0  # whole manoeuvres
    check_flight(trace, world, lambda step: world.static_blocked)
    again = Trace.from_dict(json.loads(trace.to_json()))
    assert again.flight.guarantee == f.guarantee and trace.summary()["guarantee_bound"] == f.guarantee_bound


def agent_on(world):
    agent = SynthesizedDroneAgent()
    agent.start(world, None)
    view = lambda blocked, steps=0: AgentView(world.grid, world.goal_cell, blocked, None, None, [], steps)
    first = agent.plan(view(world.static_blocked))
    assert first.fresh and agent.guaranteed and first.path[-1] == agent.predicted[-1]
    return agent, view


def test_a_change_off_the_closed_loop_keeps_the_controller():
    world = room()
    agent, view = agent_on(world)
    controller = agent.controller
    far = world.static_blocked.copy()
    far[world.grid.point_to_flat(np.array([3.8, 0.2, 2.2]))] = True  # a corner the closed loop never sweeps
    plan = agent.plan(view(far))
    assert not plan.fresh and agent.controller is controller and agent.guaranteed


def test_a_change_on_the_predicted_flight_renews_the_controller_at_the_boundary():
    world = room()
    agent, view = agent_on(world)
    ahead = world.static_blocked.copy()
    ahead[agent.predicted[-8]] = True  # a cell the predicted flight passes, far ahead
    plan = agent.plan(view(ahead))
    assert plan.fresh and np.array_equal(agent.controller.blocked, agent.flight_abstraction.occupancy(ahead))
    assert agent.guaranteed or "outside the winning domain" in agent.flight.guarantee


def test_a_change_on_the_manoeuvre_under_way_ends_the_guarantee():
    world = room()
    agent, view = agent_on(world)
    agent.advance(view(world.static_blocked))  # one interval of the first manoeuvre
    assert agent.held is not None
    taken = world.static_blocked.copy()
    taken[agent.predicted[agent.lattice.intervals]] = True  # where this manoeuvre ends
    agent.plan(view(taken, 1))
    assert not agent.guaranteed and "manoeuvre under way" in agent.flight.guarantee


def test_a_closed_door_loses_the_guarantee_at_once_and_the_tracker_reports_blocked():
    world = build_world(**ROOM, obstacles=[[[1.6, 2.0], [0.0, 4.0], [0.0, 2.4]]])
    trace = run_on_the_go(world, build_case_spec(world, "static"), SynthesizedDroneAgent(), seed=0)
    assert trace.outcome.value == "blocked"
    assert trace.flight.guarantee_bound is None and "outside the winning domain" in trace.flight.guarantee
    assert trace.flight.guaranteed_intervals == 0


@pytest.mark.parametrize("seed, held", [(0, True), (1, False)])
def test_case_2a_runs_keep_every_sample_off_the_obstacles_in_force(seed, held):
    """Seed 0 keeps the guarantee through the changes.  In seed 1 a placement leaves the drone outside the new
    winning domain: the guarantee is lost, and the tracker, flying on, finds no input that keeps it safe."""
    world = room()
    spec = build_case_spec(world, "2a", period=4, region=[[2.4, 3.6], [2.4, 3.6], [0.4, 2.0]], count=3)
    trace = run_on_the_go(world, spec, SynthesizedDroneAgent(), seed=seed)
    assert trace.outcome.value == ("reached" if held else "blocked")
    assert trace.flight.guarantee.startswith("held") == held
    if not held:
        assert "outside the winning domain" in trace.flight.guarantee
    dynamic = lambda step: world.static_blocked | np.isin(np.arange(world.grid.n_cells), trace.obstacles_at(step))
    check_flight(trace, world, dynamic)


def test_bad_agent_arguments_and_flags_are_refused(capsys):
    with pytest.raises(InputError, match="other drone parameters"):
        SynthesizedDroneAgent(DroneParams(v_max=1.0), lattice=DroneLattice())
    assert main(["simulate", "paper-2d", "--drone-controller", "synthesized"]) == 2
    assert "needs --kinodynamic" in capsys.readouterr().err


def test_the_cli_flies_the_synthesized_controller(tmp_path, capsys):
    path = tmp_path / "room.toml"
    path.write_text('[world]\nbounds = [[0, 4], [0, 4], [0, 2.4]]\nh = 0.2\nstart = [0.6, 0.6, 1.0]\n'
                    'goal = [3.4, 3.4, 1.4]\nobstacles = [[[1.6, 2.0], [0.0, 2.4], [0.0, 2.4]]]\n')
    assert main(["simulate", str(path), "--kinodynamic", "--drone-controller", "synthesized", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["outcome"] == "reached" and summary["guarantee"].startswith("held")
    assert summary["guaranteed_intervals"] <= summary["guarantee_bound"]

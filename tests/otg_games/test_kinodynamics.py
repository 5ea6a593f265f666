"""The drone: integrators agree, bounds hold, trajectories stay clear, runs reach."""

import numpy as np
import pytest

from cases import build_case_spec, build_world, get_world, paper_case
from otg_games import Outcome
from otg_games.cli import main
from otg_games.drone.model import (
    RK4_TOLERANCE, DroneParams, admissible, input_grid, integrate_reference, integrate_rk4,
)
from abstraction import InputError, drone_moves
from otg_games import DroneAgent, run_on_the_go
from otg_games.drone.controller import cells_of

P = DroneParams()


def random_admissible(rng, n):
    x = np.column_stack([rng.uniform(0, 10, (n, 3)), rng.uniform(-P.psi_max, P.psi_max, n),
                         rng.uniform(-P.theta_max, P.theta_max, n), rng.uniform(-P.v_max, P.v_max, n)])
    u = rng.uniform([-P.omega_max, -P.alpha_max, -P.a_max], [P.omega_max, P.alpha_max, P.a_max], (n, 3))
    return x, u


def test_rk4_agrees_with_solve_ivp():
    rng = np.random.default_rng(0)
    x, u = random_admissible(rng, 40)
    batch = integrate_rk4(x, u)  # all at once
    for i in range(40):
        ref = integrate_reference(x[i], u[i])
        assert np.abs(batch[i] - ref).max() < RK4_TOLERANCE


def test_straight_flight_matches_the_closed_form():
    psi, theta, v = 0.3, -0.2, 0.4
    x0 = np.array([1.0, 2.0, 3.0, psi, theta, v])
    end = integrate_rk4(x0, np.zeros(3))[-1]
    t = P.tau
    expected = x0[:3] + v * t * np.array([np.cos(psi) * np.cos(theta), np.sin(psi) * np.cos(theta), np.sin(theta)])
    assert np.allclose(end[:3], expected, atol=1e-12) and np.allclose(end[3:], x0[3:])


def test_admissible_checks_the_linear_state_bounds():
    x0 = np.array([0, 0, 0, P.psi_max - 0.01, 0, 0.0])
    assert admissible(x0, np.array([0.0, 0, 0]))
    assert not admissible(x0, np.array([1.0, 0, 0]))        # yaw leaves its bound within the interval
    assert not admissible(x0, np.array([0.0, 0, 2.0]))      # acceleration over its bound
    assert admissible(x0, input_grid()).sum() > 0


def test_drone_moves_fit_the_yaw_and_pitch_cone():
    offsets, sweeps = drone_moves()
    for off in offsets[1:]:
        horizontal = np.hypot(off[0], off[1])
        assert abs(np.degrees(np.arctan2(abs(off[1]), abs(off[0])))) <= 30
        assert np.degrees(np.arctan2(abs(off[2]), horizontal)) <= 30
    assert all((s == 0).all(axis=1).any() for s in sweeps)  # every move sweeps its own start cell


def check_run(world, trace):
    grid = world.grid
    states = np.asarray([trace.flight.initial_state] + trace.flight.states)
    inputs = np.asarray(trace.flight.inputs).reshape(-1, 3)
    assert states.shape[0] == inputs.shape[0] + 1
    assert (np.abs(states[:, 3]) <= P.psi_max + 1e-9).all() and (np.abs(states[:, 4]) <= P.theta_max + 1e-9).all()
    assert (np.abs(states[:, 5]) <= P.v_max + 1e-9).all()
    assert (np.abs(inputs[:, :2]) <= P.omega_max + 1e-9).all() and (np.abs(inputs[:, 2]) <= P.a_max + 1e-9).all()
    # re-integrate every interval finely: never inside a blocked cell, and the record is the dynamics'
    for i in range(inputs.shape[0]):
        fine = integrate_rk4(states[i], inputs[i], substeps=24)
        assert np.allclose(fine[-1], states[i + 1], atol=1e-6)
        cells, inside = cells_of(grid, fine[:, :3])
        assert inside.all()
        blocked = world.static_blocked.copy()
        blocked[trace.obstacles[trace.env_index[i]]] = True
        assert not blocked[cells].any(), f"interval {i} enters an obstacle"
    if trace.outcome is Outcome.REACHED:
        assert trace.cells[-1] == world.goal_cell
        assert int(world.grid.point_to_flat(states[-1, :3])) == world.goal_cell
        # the lower bounds hold: the flight's travel along every axis, and its duration
        from otg_games.drone.route import axis_travel_lower_bound, flight_time_lower_bound

        fine = np.concatenate([integrate_rk4(states[i], inputs[i], substeps=24)[:-1, :3]
                               for i in range(inputs.shape[0])] + [states[-1:, :3]])
        travel = np.abs(np.diff(fine, axis=0)).sum(axis=0)
        for axis in range(3):
            assert travel[axis] >= axis_travel_lower_bound(grid, world.static_blocked, world.start_cell,
                                                           world.goal_cell, axis) - 1e-9
        assert inputs.shape[0] * P.tau >= flight_time_lower_bound(grid, world.static_blocked, world.start_cell,
                                                                  world.goal_cell, P)


@pytest.mark.parametrize("world", ["paper-3d-a", "paper-3d-b"])
@pytest.mark.parametrize("kind", ["1", "4"])
@pytest.mark.parametrize("seed", [0, 1])
def test_3d_cases_with_kinodynamics_reach_the_goal(world, kind, seed):
    w = get_world(world)
    trace = run_on_the_go(w, paper_case(kind, w), DroneAgent(), seed=seed)
    assert trace.outcome is Outcome.REACHED, trace.message
    check_run(w, trace)


def test_an_infeasible_world_is_reported_with_the_reason():
    # A corridor along y, one cell wide in x: the drone would need 90° of yaw.
    w = build_world([[0, 1.2], [0, 6.0], [0, 1.2]], 0.2, [0.6, 0.6, 0.6], [0.6, 5.4, 0.6],
                    [[[0, 0.4], [0, 6], [0, 1.2]], [[0.8, 1.2], [0, 6], [0, 1.2]]], name="y-corridor")
    trace = run_on_the_go(w, build_case_spec(w, "static"), DroneAgent())
    assert trace.outcome is Outcome.BLOCKED
    assert "no drone-feasible path" in trace.message


def test_cli_kinodynamic_trace_has_states_and_inputs(tmp_path, capsys):
    import json

    path = tmp_path / "k.json"
    assert main(["simulate", "paper-3d-b", "--case", "1", "--kinodynamic", "--trace", str(path), "--json"]) == 0
    data = json.loads(path.read_text())["flight"]
    assert len(data["states"]) == len(data["inputs"]) > 0
    assert len(data["states"][0]) == 6 and len(data["inputs"][0]) == 3


def test_kinodynamic_needs_a_3d_world(capsys):
    assert main(["simulate", "paper-2d", "--kinodynamic"]) == 2
    assert "3D world" in capsys.readouterr().err


def test_fly_to_cell_reaches_ahead_and_reports_what_it_cannot():
    from otg_games.drone.controller import fly_to_cell

    w = get_world("paper-3d-b")
    x0 = np.array([*w.start, 0.0, 0.0, 0.0])
    ahead = int(w.grid.point_to_flat(w.start + np.array([0.8, 0.0, 0.0])))
    flight = fly_to_cell(x0, ahead, w.grid, w.static_blocked)
    assert flight.reached and int(w.grid.point_to_flat(flight.states[-1, :3])) == ahead
    assert (admissible(flight.states[:-1], flight.inputs)).all()
    # a cell straight to the side needs 90° of yaw: not reachable in a few intervals
    side = int(w.grid.point_to_flat(w.start + np.array([0.0, 0.8, 0.0])))
    miss = fly_to_cell(x0, side, w.grid, w.static_blocked, max_intervals=4)
    assert not miss.reached and "not reached" in miss.reason


def test_kinodynamic_refuses_another_planner(capsys):
    assert main(["simulate", "paper-3d-b", "--kinodynamic", "--planner", "astar"]) == 2
    assert "cannot be combined" in capsys.readouterr().err


def _change_steps(trace):
    return [s for s in range(1, len(trace.env_index)) if trace.env_index[s] != trace.env_index[s - 1]]


def test_the_drone_follows_the_papers_schedule():
    """T <- T * i: the environment changes after steps 1, 2, 4, 10, 34 (the grid agent's schedule too)."""
    w = get_world("paper-3d-b")
    spec = paper_case("2b", w, schedule="paper")
    drone = run_on_the_go(w, spec, DroneAgent(), seed=0)
    grid = run_on_the_go(w, spec, "wavefront", seed=0)
    assert drone.schedule == "paper"
    expected = [s for s in (1, 2, 4, 10, 34, 154) if s < drone.steps]
    assert _change_steps(drone) == expected
    assert _change_steps(grid) == [s for s in (1, 2, 4, 10, 34, 154) if s < grid.steps]
    constant = run_on_the_go(w, paper_case("2b", w), DroneAgent(), seed=0)
    assert _change_steps(constant) == list(range(1, constant.steps))


def _closed_window_world():
    """paper-3d-b's wall with its window as the region of case 2a, which fills it."""
    from cases import build_case_spec

    w = get_world("paper-3d-b")
    return w, build_case_spec(w, "2a", period=3, region=[[4.6, 5.4], [3.0, 7.0], [3.0, 7.0]], count=400)


def test_the_drone_waits_in_cases_1_and_2_when_no_path_exists():
    w, spec = _closed_window_world()
    trace = run_on_the_go(w, spec, DroneAgent(), seed=0, max_wait=3)
    assert trace.outcome is Outcome.BLOCKED
    assert "waited 3 periods" in trace.message
    # the last 3 periods were spent in place: braking, so the speed falls to zero and the drone stays put
    tail = np.asarray(trace.flight.states[-9:])
    assert np.abs(tail[-1, 5]) < 1e-9
    assert np.abs(np.diff(tail[-6:, :3], axis=0)).max() < 1e-9
    grid = run_on_the_go(w, spec, "wavefront", seed=0, max_wait=3)
    assert grid.outcome is Outcome.BLOCKED and "waited 3 periods" in grid.message


def test_the_drone_does_not_wait_where_the_case_does_not():
    w = get_world("paper-3d-b")
    # case 4 with a mover that fills the window and never moves: blocked at once, no waiting
    spec = build_case_spec(w, "4", movers=[{"box": [[4.6, 5.4], [3.0, 7.0], [3.0, 7.0]], "step": [0, 0, 0]}])
    trace = run_on_the_go(w, spec, DroneAgent(), seed=0)
    assert trace.outcome is Outcome.BLOCKED and trace.steps == 0
    assert "waited" not in trace.message and "no drone-feasible path" in trace.message


def test_the_lower_bound_on_open_ground_is_the_straight_run():
    from cases import build_world
    from otg_games.drone.route import axis_travel_lower_bound, flight_time_lower_bound

    w = build_world([[0, 4.0], [0, 0.8], [0, 0.8]], 0.2, [0.2, 0.2, 0.2], [3.8, 0.6, 0.6], name="open")
    travel = [axis_travel_lower_bound(w.grid, w.static_blocked, w.start_cell, w.goal_cell, a) for a in range(3)]
    assert np.allclose(travel, [8 * 0.4, 0.0, 0.0])  # 9 rows apart in x: at least 8 widths; 1 row in y, z: 0
    assert np.isclose(flight_time_lower_bound(w.grid, w.static_blocked, w.start_cell, w.goal_cell, P),
                      3.2 / P.v_max + P.v_max / (2 * P.a_max))


def test_saturating_inputs_reach_the_bounds_exactly_and_stay_admissible():
    from otg_games.drone.model import admissible, input_grid, saturating_inputs

    rng = np.random.default_rng(4)
    bound = np.array([P.psi_max, P.theta_max, P.v_max])
    for _ in range(50):
        state = np.concatenate([rng.random(3), rng.uniform(-bound, bound)])
        u = saturating_inputs(state, input_grid(P), P)
        assert admissible(state, u, P).all()
        end = state[3:] + P.tau * u
        raw_end = state[3:] + P.tau * input_grid(P)
        over = np.abs(raw_end) > bound
        assert np.allclose(np.abs(end[over]), np.broadcast_to(bound, raw_end.shape)[over])
        assert np.allclose(u[~over], input_grid(P)[~over])


def test_the_drone_flies_at_full_speed_and_full_yaw():
    w = get_world("paper-3d-b")
    trace = run_on_the_go(w, paper_case("static", w), DroneAgent(), seed=0)
    states = np.asarray(trace.flight.states)
    assert np.isclose(np.abs(states[:, 5]).max(), P.v_max) and np.isclose(np.abs(states[:, 3]).max(), P.psi_max)


@pytest.mark.parametrize("world, kind, seed", [("paper-3d-b", "4", 6)])  # otg paper flies the other three
def test_the_papers_drone_mode_runs_the_wavefront_anew_every_period(world, kind, seed):
    """--drone-mode paper: Algorithm 1 as printed, the wavefront over the drone-feasible moves every period."""
    w = get_world(world)
    trace = run_on_the_go(w, paper_case(kind, w), DroneAgent(mode="paper"), seed=seed)
    assert trace.outcome is Outcome.REACHED, trace.message
    assert trace.flight.mode == "paper" and trace.planner == "paper-wavefront+drone"
    assert trace.replans == len(trace.flight.inputs)  # T = 1: one wavefront per control interval
    check_run(w, trace)
    fast = run_on_the_go(w, paper_case(kind, w), DroneAgent(), seed=seed)
    assert fast.flight.mode == "fast" and fast.replans < trace.replans


def test_the_wavefront_descent_steps_down_the_labels_over_drone_moves():
    from abstraction import Grid, drone_legal_moves
    from otg_games.drone.agent import wavefront_descent

    g = Grid([[0, 4.0], [0, 1.2], [0, 1.2]], 0.2)
    blocked = np.zeros(g.n_cells, dtype=bool)
    legal, offsets = drone_legal_moves(g, blocked)
    goal = int(g.point_to_flat([3.9, 0.6, 0.6]))
    path = wavefront_descent(g, legal, offsets, int(g.point_to_flat([0.1, 0.6, 0.6])), goal)
    assert path[-1] == goal and all(int(b - a) in set(offsets.tolist()) for a, b in zip(path, path[1:]))
    assert len(path) - 1 == 5  # 9 cells along x: four two-cell hops and one single step, the fewest moves
    walled = blocked.copy()
    walled[g.blocked_by_boxes([[[1.6, 2.0], [0, 1.2], [0, 1.2]]])] = True
    legal, offsets = drone_legal_moves(g, walled)
    assert wavefront_descent(g, legal, offsets, int(g.point_to_flat([0.1, 0.6, 0.6])), goal) is None
    with pytest.raises(InputError, match="mode"):
        DroneAgent(mode="slow")

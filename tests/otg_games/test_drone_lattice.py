"""The drone's manoeuvre abstraction: sound against the reference ODE, and its controllers fly as promised."""

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from abstraction import Grid, InputError
from cases import build_world
from otg_games.drone.model import DroneParams, integrate_reference
from otg_games.drone.controller import cells_of
from otg_games.drone.lattice import (
    GUARANTEED_LATTICE, DroneLattice, drone_abstraction, drone_manoeuvre_table, fly_lattice_controller, goal_region,
    refine_mask, refined_grid, route_corridor, synthesize_flight,
)

GRID = Grid([[0, 4]] * 3, 0.1)  # 20^3 abstraction cells of 0.2 m
LATTICE = GUARANTEED_LATTICE
TABLE = drone_manoeuvre_table(GRID, LATTICE)


def offsets(points, origin_cell):
    cells, inside = cells_of(GRID, points)
    assert inside.all()
    return GRID.unravel(cells) - GRID.unravel(origin_cell)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, TABLE.n_manoeuvres - 1), st.lists(st.floats(0.0, 0.9999), min_size=3, max_size=3))
def test_every_real_flight_ends_in_a_successor_and_stays_in_the_sweep(m, fraction):
    """Any point of the cell, flown by the reference integrator (solve_ivp), ends and passes where the table says."""
    p = LATTICE.params
    cell = int(GRID.ravel(np.array([8, 8, 8])))
    x = np.array([*(GRID.lo + (GRID.unravel(cell) + np.array(fraction)) * GRID.cell_width),
                  *LATTICE.modes[TABLE.mode_from[m]]])
    u = (LATTICE.modes[TABLE.mode_to[m]] - x[3:]) / LATTICE.seconds
    samples = [x[None, :]]
    for _ in range(LATTICE.intervals):
        traj = integrate_reference(x, u, p, samples=40)
        samples.append(traj[1:])
        x = traj[-1]
    samples = np.concatenate(samples)
    succ = {tuple(o) for o in TABLE.succ[TABLE.succ_ptr[m]:TABLE.succ_ptr[m + 1]].tolist()}
    sweep = {tuple(o) for o in TABLE.sweep[TABLE.sweep_ptr[m]:TABLE.sweep_ptr[m + 1]].tolist()}
    assert tuple(offsets(samples[-1:, :3], cell)[0].tolist()) in succ
    assert {tuple(o) for o in offsets(samples[:, :3], cell).tolist()} <= sweep
    assert succ <= sweep and (0, 0, 0) in sweep
    np.testing.assert_allclose(x[3:], LATTICE.modes[TABLE.mode_to[m]], atol=1e-9)


def test_an_axis_the_drone_does_not_move_along_gets_no_spread():
    """Level flight along x at ψ = 0 keeps y and z exactly; moving away from a wall never sweeps it."""
    modes = LATTICE.modes
    for m in range(TABLE.n_manoeuvres):
        a, b = modes[TABLE.mode_from[m]], modes[TABLE.mode_to[m]]
        if (a == b).all() and a[0] == 0 and a[1] == 0:
            sweep = TABLE.sweep[TABLE.sweep_ptr[m]:TABLE.sweep_ptr[m + 1]]
            assert (sweep[:, 1:] == 0).all()
            assert (np.sign(sweep[:, 0]) * np.sign(a[2]) >= 0).all()  # nothing behind the body


def small_world():
    """A low room cut by a wall with a 1.6 m gap at high y: the start sees no straight line to the goal."""
    return build_world(bounds=[[0, 4], [0, 4], [0, 2.4]], h=0.2, start=[0.6, 0.6, 1.0], goal=[3.4, 3.4, 1.4],
                       name="wall-room", obstacles=[[[1.6, 2.0], [0.0, 2.4], [0.0, 2.4]]])


def test_the_controller_flies_the_real_drone_into_the_goal_region_within_its_bound():
    world = small_world()
    synthesis = synthesize_flight(world)
    assert synthesis.start_value > 0
    abstraction = synthesis.flight.abstraction
    fine = abstraction.grid
    value = synthesis.controller.value.reshape(-1, LATTICE.n_modes)
    rest = LATTICE.mode_of(np.array([0, 0, 0, 0, 0, 0.0]))
    rng = np.random.default_rng(3)
    winning = np.flatnonzero(value[:, rest] > 0)
    start = int(fine.point_to_flat(np.array(world.start)))
    for cell in [start, *rng.choice(winning, size=6, replace=False)]:
        point = fine.lo + (fine.unravel(int(cell)) + rng.random(3)) * fine.cell_width
        flight = fly_lattice_controller(abstraction, synthesis.controller, LATTICE, np.array([*point, 0, 0, 0]))
        assert flight.reached and flight.monitor == ""
        assert 0 < flight.manoeuvres <= flight.bound == value[int(cell), rest]
        visited, inside = cells_of(world.grid, flight.states[:, :3])
        assert inside.all() and not world.static_blocked[visited].any()
        assert synthesis.flight.corridor[visited].all()
        assert synthesis.flight.region[visited[-1]]
        p = DroneParams()
        assert (np.abs(flight.inputs) <= np.array([p.omega_max, p.alpha_max, p.a_max]) + 1e-9).all()
        assert (np.abs(flight.states[:, 3:]) <= np.array([p.psi_max, p.theta_max, p.v_max]) + 1e-9).all()


def test_a_closed_door_leaves_the_start_outside_the_domain():
    world = build_world(bounds=[[0, 4], [0, 4], [0, 2.4]], h=0.2, start=[0.6, 0.6, 1.0], goal=[3.4, 3.4, 1.4],
                        name="closed", obstacles=[[[1.6, 2.0], [0.0, 4.0], [0.0, 2.4]]])
    synthesis = synthesize_flight(world)
    assert synthesis.start_value == -1
    flight = fly_lattice_controller(synthesis.flight.abstraction, synthesis.controller, LATTICE,
                                    np.array([*world.start, 0, 0, 0]))
    assert not flight.reached and "winning domain" in flight.message


def test_bad_lattices_and_inputs_are_refused():
    with pytest.raises(InputError, match="odd"):
        DroneLattice(yaw_levels=2)
    with pytest.raises(InputError, match="intervals"):
        DroneLattice(intervals=0)
    with pytest.raises(InputError, match="radius"):
        goal_region(small_world(), 0)
    with pytest.raises(InputError, match="3D"):
        drone_manoeuvre_table(Grid([[0, 4]] * 2, 0.2))
    flat = build_world(bounds=[[0, 4]] * 2, h=0.2, start=[0.6, 0.6], goal=[3.4, 3.4])
    with pytest.raises(InputError, match="3D"):
        synthesize_flight(flat)
    with pytest.raises(InputError, match="factor"):
        refined_grid(GRID, 0)
    a = drone_abstraction(GRID, LATTICE)
    c = a.synthesize(np.zeros(GRID.n_cells, bool), np.zeros(GRID.n_cells, bool))
    with pytest.raises(InputError, match="lattice mode"):
        fly_lattice_controller(a, c, LATTICE, np.array([1, 1, 1, 0.1, 0, 0]))


def test_the_refined_occupancy_and_the_corridor_cover_the_world_cells_exactly():
    world = small_world()
    fine = refined_grid(world.grid)
    centres = fine.flat_centre(np.arange(fine.n_cells))
    parent = world.grid.point_to_flat(centres)
    assert np.array_equal(refine_mask(world.static_blocked, world.grid), world.static_blocked[parent])
    near = route_corridor(world, 1)
    assert near[world.start_cell] and near[world.goal_cell] and not (near & world.static_blocked).any()
    assert route_corridor(world, 2).sum() > near.sum()

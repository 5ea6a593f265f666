"""Abstraction of continuous systems and controller synthesis, against naive references and SCOTS's counts."""

import math

import numpy as np
import pytest

from abstraction import InputError
from abstraction.continuous import UniformGrid, build_abstraction, rk4
from abstraction.synthesis import synthesize
from otg_games.drone.vehicle import (
    OBSTACLES, TAU, simulate_closed_loop, solve_vehicle, vehicle_dynamics, vehicle_growth_bound, vehicle_problem,
)

#: A corner of the vehicle's state space at SCOTS's resolution (567 cells x 49 inputs), with a short wall.
COARSE_STATES = UniformGrid([0, 0, -0.6], [1.6, 1.6, 0.6], [0.2, 0.2, 0.2])
COARSE_INPUTS = UniformGrid([-1, -1], [1, 1], [0.3, 0.3])
WALL = [[0.6, 0.8], [0.9, 1.6], [-9, 9]]
TARGET_BOX = [[1.0, 1.6], [0.0, 0.6], [-9, 9]]


def test_uniform_grids_follow_scots():
    states = UniformGrid([0, 0, -3.5], [10, 10, 3.5], [0.2, 0.2, 0.2])
    assert states.shape == (51, 51, 35) and states.n_cells == 91035
    assert np.allclose(states.centres([0])[0], [0, 0, -3.4]) and np.allclose(states.last, [10, 10, 3.4])
    inputs = UniformGrid([-1, -1], [1, 1], [0.3, 0.3])
    assert inputs.shape == (7, 7) and np.allclose(inputs.centres([0])[0], [-0.9, -0.9])
    assert states.ravel(states.index_of([0.6, 0.6, 0.0])) == states.ravel([3, 3, 17])
    assert states.index_of([-1.0, 0.0, 0.0]).tolist() == [-1, -1, -1]
    for bad, match in [(([0], [1], [0]), "eta must be positive"), (([0.01], [0.05], [0.1]), "no multiple"),
                       (([0, 0], [1], [0.1]), "one value per axis"), (([0], [np.inf], [0.1]), "finite")]:
        with pytest.raises(InputError, match=match):
            UniformGrid(*bad)


def _reference_successors(states, inputs, obstacle):
    """Pure-Python transitions: per cell and input, RK4 in floats, the post box, the touched cells."""
    eta = states.eta.tolist()
    first = states.first.tolist()
    last = states.last.tolist()
    shape = states.shape
    out, near_edge = {}, set()
    for cell in range(states.n_cells):
        if obstacle[cell]:
            continue
        x0 = states.centres([cell])[0].tolist()
        for j in range(inputs.n_cells):
            u = inputs.centres([j])[0].tolist()
            x = list(x0)
            h = TAU / 10
            for _ in range(10):
                def fx(y):
                    a = math.atan(math.tan(u[1]) / 2)
                    return [u[0] * math.cos(a + y[2]) / math.cos(a), u[0] * math.sin(a + y[2]) / math.cos(a),
                            u[0] * math.tan(u[1])]
                k1 = fx(x)
                k2 = fx([x[i] + h / 2 * k1[i] for i in range(3)])
                k3 = fx([x[i] + h / 2 * k2[i] for i in range(3)])
                k4 = fx([x[i] + h * k3[i] for i in range(3)])
                x = [x[i] + h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]) for i in range(3)]
            z = [e * 1e-10 for e in eta]
            c = abs(u[0]) * math.sqrt(math.tan(u[1]) ** 2 / 4 + 1)
            r = [eta[0] / 2 + z[0], eta[1] / 2 + z[1], eta[2] / 2 + z[2]]
            r = [r[0] + c * r[2] * TAU, r[1] + c * r[2] * TAU, r[2]]
            lo = [x[i] - r[i] - z[i] for i in range(3)]
            hi = [x[i] + r[i] + z[i] for i in range(3)]
            edges = [(lo[i] - first[i] + eta[i] / 2) / eta[i] for i in range(3)] + \
                    [(hi[i] - first[i] + eta[i] / 2) / eta[i] for i in range(3)]
            if any(abs(e - round(e)) < 1e-13 * max(1.0, abs(e)) for e in edges):
                near_edge.add((cell, j))  # a last-ulp difference of cos/sin could flip this one
            if not all(lo[i] > first[i] - eta[i] / 2 and hi[i] < last[i] + eta[i] / 2 for i in range(3)):
                continue
            ranges = [range(math.floor(edges[i]), math.floor(edges[3 + i]) + 1) for i in range(3)]
            out[(cell, j)] = {(a * shape[1] + b) * shape[2] + cc for a in ranges[0] for b in ranges[1] for cc in ranges[2]}
    return out, near_edge


def _as_dict(abstraction):
    succ = {}
    for p in range(abstraction.n_pairs):
        lo, hi = abstraction.succ_indptr[p], abstraction.succ_indptr[p + 1]
        succ[(int(abstraction.pair_cell[p]), int(abstraction.pair_input[p]))] = set(
            abstraction.succ_indices[lo:hi].tolist())
    return succ


@pytest.fixture(scope="module")
def coarse():
    obstacle = COARSE_STATES.cells_meeting(WALL)
    return obstacle, build_abstraction(vehicle_dynamics, vehicle_growth_bound, COARSE_STATES, COARSE_INPUTS, TAU,
                                       obstacle=obstacle, invariant_axes=(0, 1))


def test_transitions_equal_a_pure_python_reference(coarse):
    obstacle, abstraction = coarse
    reference, near_edge = _reference_successors(COARSE_STATES, COARSE_INPUTS, obstacle)
    got = _as_dict(abstraction)
    assert abstraction.n_pairs > 10_000 and len(near_edge) < 0.001 * COARSE_STATES.n_cells * COARSE_INPUTS.n_cells
    differ = {k for k in set(got) | set(reference) if got.get(k) != reference.get(k)}
    assert differ <= near_edge, sorted(differ - near_edge)[:5]
    assert not (set(abstraction.pair_cell.tolist()) & set(np.flatnonzero(obstacle).tolist()))


def test_invariant_axes_give_the_same_relation_as_integrating_every_cell(coarse):
    obstacle, fast = coarse
    slow = build_abstraction(vehicle_dynamics, vehicle_growth_bound, COARSE_STATES, COARSE_INPUTS, TAU,
                             obstacle=obstacle)
    for name in ("pair_cell", "pair_input", "succ_indptr", "succ_indices"):
        assert np.array_equal(getattr(fast, name), getattr(slow, name)), name


def _naive_values(abstraction, target):
    """Value iteration with sets: v(c) = min over inputs of 1 + max successor value, to a fixed point."""
    succ = _as_dict(abstraction)
    by_cell = {}
    for (cell, j), cells in succ.items():
        by_cell.setdefault(cell, []).append(cells)
    value = {int(c): 0 for c in np.flatnonzero(target)}
    changed = True
    while changed:
        changed = False
        for cell, options in by_cell.items():
            if target[cell]:
                continue
            best = min((1 + max(value[s] for s in cells) for cells in options if all(s in value for s in cells)),
                       default=None)
            if best is not None and value.get(cell) != best and (cell not in value or best < value[cell]):
                value[cell] = best
                changed = True
    out = np.full(abstraction.states.n_cells, -1)
    for cell, v in value.items():
        out[cell] = v
    return out


def test_reach_values_equal_naive_value_iteration(coarse):
    _, abstraction = coarse
    target = COARSE_STATES.cells_inside(TARGET_BOX)
    controller = synthesize(abstraction, reach=target)
    assert controller.domain_size > 50 and controller.value.max() >= 5
    assert controller.value.tolist() == _naive_values(abstraction, target).tolist()
    # every allowed input leads only into cells of strictly smaller value
    for p in range(abstraction.n_pairs):
        cell, j = int(abstraction.pair_cell[p]), int(abstraction.pair_input[p])
        if controller.allowed[cell, j]:
            succ = abstraction.succ_indices[abstraction.succ_indptr[p]:abstraction.succ_indptr[p + 1]]
            assert (controller.value[succ] >= 0).all() and controller.value[succ].max() < controller.value[cell]
    assert (controller.allowed.any(axis=1) == (controller.winning & ~target)).all()


def test_safety_and_reach_avoid_on_a_line():
    s = UniformGrid([0], [1], [0.1])
    u = UniformGrid([-1], [1], [1])
    a = build_abstraction(lambda t, x, u, p: 0.2 * u, lambda r, u, p: r, s, u, 1.0)
    safe = synthesize(a, safe=list(range(2, 9)))
    assert safe.winning.astype(int).tolist() == [0, 0, 1, 1, 1, 1, 1, 1, 1, 0, 0]
    avoid = synthesize(a, reach=[8, 9, 10], avoid=[4])
    assert avoid.winning[:5].sum() == 0 and avoid.value[5:8].tolist() == [3, 2, 1]
    with pytest.raises(InputError, match="exactly one objective"):
        synthesize(a)
    with pytest.raises(InputError, match="avoid goes with reach"):
        synthesize(a, safe=[1], avoid=[2])


def test_rk4_and_arguments():
    assert np.allclose(rk4(lambda t, x, u, p: -x, np.ones(1), np.zeros(1), 1.0, 50), math.exp(-1), atol=1e-9)
    s = UniformGrid([0], [1], [0.1])
    with pytest.raises(InputError, match="tau"):
        build_abstraction(lambda t, x, u, p: u, lambda r, u, p: r, s, s, -1.0)
    with pytest.raises(InputError, match="invariant_axes"):
        build_abstraction(lambda t, x, u, p: u, lambda r, u, p: r, s, s, 1.0, invariant_axes=(3,))


def test_the_scots_vehicle_rebuilt_exactly():
    """shared/BENCHMARKS.md section 3: the counts SCOTS v0.2 reports, and the closed loop on the real ODE."""
    problem = vehicle_problem()
    assert int(problem.obstacle.sum()) == 734 * 35 and int(problem.target.sum()) == 140
    abstraction, controller = solve_vehicle(problem)
    assert abstraction.n_transitions == 35_772_302
    assert abstraction.n_pairs == 2_868_648
    assert int(np.diff(abstraction.succ_indptr).max()) == 27
    assert controller.domain_size == 48_018 and int(controller.winning.sum()) == 48_158
    assert int(controller.value.max()) == 473
    start = controller.cell_of([0.6, 0.6, 0.0])
    assert int(controller.value[start]) == 462
    run = simulate_closed_loop(vehicle_dynamics, controller, [0.6, 0.6, 0.0])
    assert run.reached and len(run.inputs) <= 462
    cells = [controller.cell_of(x) for x in run.states]
    assert all(c >= 0 and controller.winning[c] and not problem.obstacle[c] for c in cells)
    # the drawn path never crosses a wall (sampled finely between the sampling times)
    walls = np.asarray(OBSTACLES)
    for x0, u in zip(run.states[:-1], run.inputs):
        fine = rk4(vehicle_dynamics, x0, u, TAU, 30)
        inside = np.all((walls[:, :, 0] <= fine[:2]) & (fine[:2] <= walls[:, :, 1]), axis=1)
        assert not inside.any()

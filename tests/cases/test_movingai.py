"""A* against the published optimal lengths of the Moving AI benchmarks."""

import numpy as np
import pytest

from cases import read_map, read_scenarios
from otg_games.planners import AStarPlanner

SMALL_MAPS = ["maze-32-32-2", "random-32-32-10"]
LARGE_MAPS = ["room-64-64-8", "den312d", "lak303d", "warehouse-10-20-10-2-1"]
SAMPLE = 60  # scenarios per large-map file, evenly spread over the buckets


def check_map(folder, name, sample=None):
    amap = read_map(folder / f"{name}.map")
    grid = amap.grid
    blocked = amap.blocked_flat
    planner = AStarPlanner()
    checked = 0
    for kind in ("even", "random"):
        scens = read_scenarios(folder / f"{name}-{kind}-1.scen")
        if sample is not None:
            scens = [scens[i] for i in np.linspace(0, len(scens) - 1, sample).astype(int)]
        for sc in scens:
            assert (sc.width, sc.height) == (amap.width, amap.height)
            start, goal = amap.flat(*sc.start), amap.flat(*sc.goal)
            if start == goal:
                assert sc.optimal_length == 0
                continue
            _, cost = planner.search(grid, blocked, start, goal)
            assert abs(cost - sc.optimal_length) <= 1e-6, (name, sc, cost)
            checked += 1
    return checked


@pytest.mark.parametrize("name", SMALL_MAPS)
def test_every_scenario_of_the_small_maps(shared_data, name):
    assert check_map(shared_data / "movingai", name) > 500


@pytest.mark.parametrize("name", LARGE_MAPS)
def test_a_sample_of_the_large_maps(shared_data, name):
    assert check_map(shared_data / "movingai", name, sample=SAMPLE) >= 2 * SAMPLE - 2


def test_map_reader_orientation(shared_data):
    amap = read_map(shared_data / "movingai" / "maze-32-32-2.map")
    # first row is all '@'; the second row starts '@..@'
    assert amap.blocked[:, 0].all()
    assert amap.blocked[:4, 1].tolist() == [True, False, False, True]

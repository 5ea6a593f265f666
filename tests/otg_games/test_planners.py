"""Wavefront and A* against independent networkx references, 2D and 3D."""

import networkx as nx
import numpy as np
import pytest

from abstraction import Grid, InputError, neighbour_table
from otg_games.planners import (
    LABEL_GOAL, LABEL_OBSTACLE, LABEL_UNREACHABLE, AStarPlanner, WavefrontPlanner, get_planner,
    wavefront_labels,
)


def move_graph(grid, blocked, corner_cutting=False):
    """The legal-move graph as networkx, from the neighbour table."""
    table = neighbour_table(grid, blocked, corner_cutting=corner_cutting)
    G = nx.Graph()
    G.add_nodes_from(np.flatnonzero(~blocked).tolist())
    for u in range(grid.n_cells):
        for v in table[u, 1:]:
            if v >= 0:
                w = float(np.linalg.norm(grid.flat_centre(u) - grid.flat_centre(v)))
                G.add_edge(u, int(v), weight=w)
    return G, table


def random_world(seed, ndim):
    rng = np.random.default_rng(seed)
    dims = [[0, float(rng.integers(4, 9)) * 0.4] for _ in range(ndim)]
    grid = Grid(dims, 0.2)
    blocked = rng.random(grid.n_cells) < (0.3 if ndim == 2 else 0.25)
    free = np.flatnonzero(~blocked)
    start, goal = (int(c) for c in rng.choice(free, 2, replace=False))
    return grid, blocked, start, goal


def assert_legal_path(path, table, blocked, start, goal):
    assert path[0] == start and path[-1] == goal
    assert not blocked[path].any()
    for a, b in zip(path[:-1], path[1:]):
        assert b in table[a, 1:], f"{a} -> {b} is not a legal move"


@pytest.mark.parametrize("ndim", [2, 3])
@pytest.mark.parametrize("seed", range(25))
def test_wavefront_labels_equal_networkx_bfs(ndim, seed):
    grid, blocked, start, goal = random_world(seed, ndim)
    G, table = move_graph(grid, blocked)
    labels = wavefront_labels(grid, blocked, goal)
    dist = nx.single_source_shortest_path_length(G, goal)
    expected = np.full(grid.n_cells, LABEL_UNREACHABLE)
    for v, d in dist.items():
        expected[v] = d + LABEL_GOAL
    expected[blocked] = LABEL_OBSTACLE
    assert labels.tolist() == expected.tolist()
    path = WavefrontPlanner().plan(grid, blocked, start, goal)
    if start in dist:
        assert_legal_path(path, table, blocked, start, goal)
        assert len(path) - 1 == dist[start]
    else:
        assert path is None


@pytest.mark.parametrize("seed", range(8))
def test_wavefront_with_corner_cutting_uses_the_literal_move_set(seed):
    grid, blocked, start, goal = random_world(100 + seed, 2)
    G, table = move_graph(grid, blocked, corner_cutting=True)
    path = WavefrontPlanner(corner_cutting=True).plan(grid, blocked, start, goal)
    if nx.has_path(G, start, goal):
        assert_legal_path(path, table, blocked, start, goal)
        assert len(path) - 1 == nx.shortest_path_length(G, start, goal)
    else:
        assert path is None


@pytest.mark.parametrize("ndim", [2, 3])
@pytest.mark.parametrize("seed", range(15))
def test_astar_is_optimal_against_dijkstra(ndim, seed):
    grid, blocked, start, goal = random_world(200 + seed, ndim)
    G, table = move_graph(grid, blocked)
    path, cost = AStarPlanner().search(grid, blocked, start, goal)
    if nx.has_path(G, start, goal):
        assert_legal_path(path, table, blocked, start, goal)
        expected = nx.dijkstra_path_length(G, start, goal)
        assert cost == pytest.approx(expected, abs=1e-9)
        walked = sum(np.linalg.norm(grid.flat_centre(a) - grid.flat_centre(b)) for a, b in zip(path, path[1:]))
        assert walked == pytest.approx(expected, abs=1e-9)
    else:
        assert path is None and cost == float("inf")


def test_tie_break_prefers_nearest_to_goal_then_lowest_index():
    grid = Grid([[0, 1.2], [0, 1.2]], 0.2)  # 3 x 3, goal at the far corner
    blocked = np.zeros(9, dtype=bool)
    # from (0, 1): both (1, 1) [label 3] and (1, 2)[label 3] lead down; (1, 2) is nearer to goal (2, 2)
    path = WavefrontPlanner().plan(grid, blocked, start=1, goal=8)
    assert path.tolist() == [1, 5, 8]


def test_planner_errors():
    grid = Grid([[0, 1.2], [0, 1.2]], 0.2)
    with pytest.raises(InputError, match="blocked must be a bool mask"):
        WavefrontPlanner().plan(grid, np.zeros(4, bool), 0, 8)
    with pytest.raises(InputError, match="goal cell 99"):
        AStarPlanner().plan(grid, np.zeros(9, bool), 0, 99)
    with pytest.raises(InputError, match="unknown planner 'rrt'"):
        get_planner("rrt")


@pytest.mark.parametrize("ndim", [2, 3])
@pytest.mark.parametrize("corner_cutting", [False, True])
@pytest.mark.parametrize("seed", range(15))
def test_the_path_descent_is_the_whole_grid_descent_followed(ndim, corner_cutting, seed):
    """descend (cells on the path only) = follow_successors(descent_successors(...)) (every cell): same ties."""
    from abstraction import legal_moves
    from otg_games.planners import descend, descent_successors, follow_successors

    grid, blocked, start, goal = random_world(500 + seed, ndim)
    legal = legal_moves(grid, blocked, corner_cutting=corner_cutting)
    labels = wavefront_labels(grid, blocked, goal, corner_cutting=corner_cutting, legal=legal)
    for cell in [start] + np.flatnonzero(~blocked)[:: max(1, grid.n_cells // 40)].tolist():
        whole = follow_successors(descent_successors(grid, labels, legal, goal), cell, goal)
        mine = descend(grid, labels, legal, cell, goal)
        assert (whole is None) == (mine is None)
        if whole is not None:
            assert whole.tolist() == mine.tolist()

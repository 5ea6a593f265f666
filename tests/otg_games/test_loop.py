"""The on-the-go loop: outcomes agree with the trace, and known answers."""

import json

import networkx as nx
import numpy as np
import pytest

from abstraction import InputError, neighbour_table
from cases import CASE_KINDS, build_case_spec, build_world, get_world, paper_case
from otg_games import Outcome, Trace, run_on_the_go
from otg_games.loop import next_period


def bfs_moves(world):
    table = neighbour_table(world.grid, world.static_blocked)
    G = nx.Graph()
    for u in range(world.grid.n_cells):
        for v in table[u, 1:]:
            if v >= 0:
                G.add_edge(u, int(v))
    return nx.shortest_path_length(G, world.start_cell, world.goal_cell), table


@pytest.mark.parametrize("world", ["paper-2d", "paper-3d-a", "paper-3d-b"])
def test_static_case_reaches_in_bfs_optimal_moves(world):
    w = get_world(world)
    trace = run_on_the_go(w, paper_case("static", w))
    optimal, _ = bfs_moves(w)
    assert trace.outcome is Outcome.REACHED
    assert trace.steps == optimal


def check_consistent(trace, world):
    grid = world.grid
    table = neighbour_table(grid, np.zeros(grid.n_cells, bool))
    assert len(trace.cells) == len(trace.positions) == len(trace.env_index)
    assert trace.cells[0] == world.start_cell
    for t, cell in enumerate(trace.cells):
        assert not world.static_blocked[cell]
        assert cell not in set(trace.obstacles_at(t)), f"step {t} stands on an obstacle"
        if t:
            prev = trace.cells[t - 1]
            assert cell == prev or cell in table[prev, 1:], "a move that is not a grid move"
    if trace.outcome is Outcome.REACHED:
        assert trace.cells[-1] == world.goal_cell
    else:
        assert world.goal_cell not in trace.cells


def no_path_on(world, obstacles, cell):
    """Independent check: no path from ``cell`` to the goal on this occupancy."""
    blocked = world.static_blocked.copy()
    blocked[obstacles] = True
    table = neighbour_table(world.grid, blocked)
    G = nx.Graph()
    G.add_nodes_from(np.flatnonzero(~blocked).tolist())
    G.add_edges_from((u, int(v)) for u in range(world.grid.n_cells) for v in table[u, 1:] if v >= 0)
    return not nx.has_path(G, cell, world.goal_cell)


@pytest.mark.parametrize("world, planner", [("paper-2d", "wavefront"), ("paper-2d", "astar"),
                                             ("paper-3d-a", "wavefront")])
@pytest.mark.parametrize("kind", CASE_KINDS)
@pytest.mark.parametrize("seed", range(3))
def test_outcome_consistent_with_trace(world, kind, planner, seed):
    w = get_world(world)
    trace = run_on_the_go(w, paper_case(kind, w), planner, seed=seed)
    check_consistent(trace, w)
    if trace.outcome is Outcome.BLOCKED:
        # only the accumulating cases can cut the corridor for good; check it really is cut
        assert kind in ("2b", "3"), trace.message
        assert no_path_on(w, trace.obstacles[-1], trace.cells[-1])
    else:
        assert trace.outcome is Outcome.REACHED


def test_blocked_world_reports_blocked_and_case_1_waits():
    # A wall with a one-cell doorway; case 2a's region is the doorway itself.
    w = build_world([[0, 2.0], [0, 1.2]], 0.2, [0.2, 0.2], [1.8, 0.2],
                    [[[0.8, 1.2], [0.4, 1.2]]], name="door")
    static = run_on_the_go(w, build_case_spec(w, "static"))
    assert static.outcome is Outcome.REACHED
    closed = build_world([[0, 2.0], [0, 1.2]], 0.2, [0.2, 0.2], [1.8, 0.2],
                         [[[0.8, 1.2], [0.0, 1.2]]], name="closed")
    trace = run_on_the_go(closed, build_case_spec(closed, "static"))
    assert trace.outcome is Outcome.BLOCKED and trace.message == "road blocked completely"
    spec = build_case_spec(w, "1", region=[[0.8, 1.2], [0.0, 0.4]], count=1)
    trace = run_on_the_go(w, spec, seed=0, max_wait=3)
    check_consistent(trace, w)
    # the doorway cell is taken at the first change and case 1 never changes again: stop at once
    assert trace.outcome is Outcome.BLOCKED and trace.message.endswith("case 1 changes only once")
    # before the change the robot waits (a 2a doorway clears at the next change)
    spec = build_case_spec(w, "2a", region=[[0.8, 1.2], [0.0, 0.4]], count=1)
    trace = run_on_the_go(w, spec, seed=0, max_wait=3)
    assert trace.outcome is not Outcome.BLOCKED or "waited" in trace.message


def test_step_limit():
    w = get_world("paper-2d")
    trace = run_on_the_go(w, paper_case("static", w), max_steps=5)
    assert trace.outcome is Outcome.STEP_LIMIT and trace.steps == 5


def test_paper_schedule_grows_the_period():
    assert [next_period(1, i, "paper") for i in (1, 2, 3)] == [1, 2, 3]
    w = get_world("paper-2d")
    trace = run_on_the_go(w, paper_case("2a", w, schedule="paper"), seed=0)
    changes_at = [t for t in range(1, len(trace.env_index)) if trace.env_index[t] != trace.env_index[t - 1]]
    gaps = np.diff([0] + changes_at).tolist()
    assert gaps[:4] == [1, 1, 2, 6]


def test_trace_is_json_round_trip(tmp_path):
    w = get_world("paper-2d")
    trace = run_on_the_go(w, paper_case("4", w), seed=5)
    text = trace.to_json(tmp_path / "t.json")
    data = json.loads(text)
    assert data["summary"]["outcome"] == "reached"
    back = Trace.from_dict(data)
    assert back.cells == trace.cells and back.outcome is trace.outcome
    assert back.path_length == pytest.approx(trace.path_length)


def test_bad_loop_arguments():
    w = get_world("paper-2d")
    with pytest.raises(InputError, match="max_steps"):
        run_on_the_go(w, paper_case("static", w), max_steps=0)


def test_case_2b_at_its_cap_reports_blocked_at_once():
    """Once max_total cells stand and the road is cut, nothing will change: no 10 periods of waiting."""
    w = build_world([[0, 2.0], [0, 1.2]], 0.2, [0.2, 0.2], [1.8, 0.2], [[[0.8, 1.2], [0.4, 1.2]]], name="door")
    spec = build_case_spec(w, "2b", region=[[0.8, 1.2], [0.0, 0.4]], count=1, max_total=1)
    trace = run_on_the_go(w, spec, seed=0)
    assert trace.outcome is Outcome.BLOCKED
    assert "max_total = 1" in trace.message and "waited" not in trace.message
    assert trace.steps <= 2


def test_case_2b_stops_at_once_when_the_robot_is_cut_off_before_the_cap():
    """Obstacles of 2b never vanish: a cut made before max_total is final, so the loop does not wait for it."""
    from cases import build_case_spec, build_world
    from otg_games.loop import run_on_the_go

    # a wall at x in [1.2, 1.6] with a one-cell gap at y in [0, 0.4]; R: the gap and the cells beside it
    w = build_world([[0, 4.0], [0, 2.4]], 0.2, [0.2, 1.8], [3.8, 1.8], [[[1.2, 1.6], [0.4, 2.4]]])
    spec = build_case_spec(w, "2b", region=[[0.8, 2.0], [0.0, 0.4]], count=1, max_total=3, period=1)
    cut = [t for t in (run_on_the_go(w, spec, seed=s) for s in range(40)) if "never vanish" in t.message]
    assert cut, "some seed places its first obstacle in the gap"
    for trace in cut:
        assert trace.outcome.value == "blocked" and "cut off from the goal" in trace.message
        assert len(trace.obstacles[trace.env_index[-1]]) < 3  # before the cap
        assert "waited" not in trace.message

"""Exact reachability probabilities of the random model against brute force over the simulator's draws."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from abstraction import InputError, UnsupportedParameterError, grid_distances, neighbour_table
from cases import build_case, build_case_spec, get_world, paper_case
from otg_games.planners import WavefrontPlanner
from otg_games.probability.exact import case_probability
from tests.cases.random_worlds import random_region, random_world


def case_1_reference(world, spec, first_cell):
    """Case 1, T = 1: the fraction of the simulator's equally likely placements that leave the cell joined to the goal."""
    model = build_case(world, spec)
    cands = [c for c in model.rules.placement_cells(model).tolist() if c != first_cell]
    size = min(spec.count, len(cands))
    ok = total = 0
    for placement in itertools.combinations(cands, size):
        blocked = world.static_blocked.copy()
        blocked[list(placement)] = True
        total += 1
        ok += grid_distances(world.grid, blocked, world.goal_cell)[first_cell] >= 0
    return ok / total


@pytest.mark.parametrize("seed", range(40))
def test_case_1_probabilities_match_the_average_over_placements(seed):
    rng = np.random.default_rng(40_000 + seed)
    world = None
    while world is None:
        world = random_world(rng, max_x=5, max_y=3)
    spec = build_case_spec(world, "1", region=random_region(rng, world), count=int(rng.integers(1, 3)))
    if world.start_cell == world.goal_cell:
        return
    d0 = grid_distances(world.grid, world.static_blocked, world.goal_cell)
    if d0[world.start_cell] <= 1:  # reached before the change
        assert case_probability(world, spec).probability == (1.0 if d0[world.start_cell] >= 0 else 0.0)
        return
    row = neighbour_table(world.grid, world.static_blocked)[world.start_cell]
    moves = [int(c) for c in row if c >= 0]
    best = max(case_1_reference(world, spec, c) for c in moves)
    exact = case_probability(world, spec)
    assert exact.lower <= best + 1e-9 and best <= exact.upper + 1e-9 and exact.upper - exact.lower <= 1e-8
    path = WavefrontPlanner().plan(world.grid, world.static_blocked, world.start_cell, world.goal_cell)
    first = world.start_cell if path is None else int(path[1])
    wave = case_probability(world, spec, planner="wavefront")
    assert abs(wave.probability - case_1_reference(world, spec, first)) <= 1e-8
    assert wave.probability <= exact.probability + 1e-9
    # within a horizon: never more than eventually, and exact
    h = case_probability(world, spec, horizon=2 * world.grid.n_cells)
    assert abs(h.probability - exact.probability) <= 1e-8


def test_the_paper_2d_case_2a_probability_is_bracketed_and_bounded_in_time():
    w = get_world("paper-2d")
    spec = paper_case("2a", w, count=1)
    r = case_probability(w, spec, eps=1e-6)
    assert 0.0 <= r.lower <= r.upper <= 1.0 and r.upper - r.lower <= 1e-6
    assert case_probability(w, spec, horizon=10).probability == 0.0    # 43 moves at least


def test_case_4_has_no_finite_markov_model_and_case_3_keeps_its_covered_path():
    w = get_world("paper-2d")
    with pytest.raises(UnsupportedParameterError, match="not a finite Markov model"):
        case_probability(w, paper_case("4", w), method="mdp")
    # case 3's model keeps the covered path on the explicit game (tests/otg_games/test_probability_explored.py)
    r = case_probability(w, paper_case("3", w, count=1, max_total=1), method="mdp")
    assert r.method == "explicit-mdp" and r.probability == 1.0 and r.states > 100_000
    with pytest.raises(InputError, match="11,740,764 sets"):  # the paper's count of 3 anywhere: refused by its size
        case_probability(w, paper_case("3", w), method="mdp")


def test_the_paper_schedule_goes_by_rounds():
    """The MDP models a constant period; the paper's growing periods are answered by rounds
    (tests/otg_games/test_probability_rounds.py checks them)."""
    w = get_world("paper-2d")
    r = case_probability(w, paper_case("2a", w, count=1, schedule="paper"), method="mdp", planner="wavefront")
    assert r.method == "rounds" and "periods as rounds" in r.reason and r.lower <= r.probability <= r.upper


def test_a_surely_winnable_case_has_probability_one_without_an_mdp():
    """Case 3 with one cell and 3D case 2b (no finite model here, or far too large): the verdict decides."""
    w = get_world("paper-2d")
    r = case_probability(w, paper_case("3", w, count=1, max_total=1))
    assert (r.method, r.lower, r.upper, r.states) == ("sure-win", 1.0, 1.0, 0)
    assert "always wins" in r.reason
    w3 = get_world("paper-3d-b")
    r3 = case_probability(w3, paper_case("2b", w3))
    assert (r3.method, r3.probability) == ("sure-win", 1.0)


@pytest.mark.parametrize("seed", range(25))
def test_the_sure_win_route_agrees_with_the_mdp(seed):
    """Small random case-1 and case-2a worlds: auto (verdict first) and the MDP give the same probability,
    eventually and within horizons below, at and above the worst-case steps."""
    rng = np.random.default_rng(70_000 + seed)
    world = None
    while world is None:
        world = random_world(rng, max_x=5, max_y=3)
    kind = "1" if seed % 2 else "2a"
    spec = build_case_spec(world, kind, region=random_region(rng, world), count=1)
    mdp = case_probability(world, spec, method="mdp")
    auto = case_probability(world, spec)
    assert abs(auto.probability - mdp.probability) <= 1e-8
    if auto.method == "sure-win":
        assert auto.probability == 1.0 and mdp.lower >= 1.0 - 1e-9
    from otg_games.verdicts.verdict import solve_case
    verdict = solve_case(world, spec)
    steps = verdict.worst_case_steps if verdict.winnable else None
    for horizon in {0, 1, 3, 6} | ({steps - 1, steps} if steps else set()):
        if horizon < 0:
            continue
        a = case_probability(world, spec, horizon=horizon)
        m = case_probability(world, spec, horizon=horizon, method="mdp")
        assert abs(a.probability - m.probability) <= 1e-9, (horizon, a, m)
        if steps is not None and horizon >= steps:
            assert a.method == "sure-win" and a.probability == 1.0


def test_the_wavefront_never_takes_the_sure_win_route():
    """paper-2d case 2a with one cell: no single cell cuts any cell off (the fewest: 3), so the wavefront's 1
    comes from never-blocked, and the MDP agrees; with the paper's three cells a cut exists: the MDP."""
    w = get_world("paper-2d")
    r = case_probability(w, paper_case("2a", w, count=1), planner="wavefront")
    assert (r.method, r.probability, r.states) == ("never-blocked", 1.0, 0)
    assert "the fewest that do: 3" in r.reason
    m = case_probability(w, paper_case("2a", w, count=1), planner="wavefront", method="mdp")
    assert m.method == "mdp" and m.states > 0 and m.lower >= 1.0 - 1e-9
    model = build_case(w, paper_case("2a", w))
    assert model.rules.never_blocked(model) == ""


@pytest.mark.parametrize("kind", ["1", "2a", "2b"])
def test_never_blocked_agrees_with_the_mdp_on_random_worlds(kind):
    """Wherever the kind shows that no placement cuts the robot off, the MDP of both planners (and of the
    wavefront that never gives up) says 1; where it does not, the MDP decides.  Both happen."""
    shown = other = 0
    for seed in range(40):
        rng = np.random.default_rng(90_000 + 100 * int(kind[0]) + seed)
        world = None
        while world is None or world.start_cell == world.goal_cell:
            world = random_world(rng, max_x=5, max_y=4)
        spec = build_case_spec(world, kind, region=random_region(rng, world), count=int(rng.integers(1, 3)),
                               max_total=int(rng.integers(1, 4)), period=int(rng.integers(1, 3)))
        model = build_case(world, spec)
        if grid_distances(world.grid, world.static_blocked, world.goal_cell)[world.start_cell] < 0:
            assert model.rules.never_blocked(model) == ""
            continue
        for planner, wait in (("wavefront", "loop"), ("wavefront", None), ("optimal", "loop")):
            auto = case_probability(world, spec, planner=planner, max_wait=wait)
            if auto.method != "never-blocked":
                continue
            mdp = case_probability(world, spec, planner=planner, max_wait=wait, method="mdp")
            assert auto.probability == auto.lower == 1.0
            assert mdp.lower >= 1.0 - 1e-9, (seed, planner, wait, mdp)
        if model.rules.never_blocked(model):
            shown += 1
        else:
            other += 1
    assert shown >= 4 and other >= 4, (shown, other)


def test_never_blocked_answers_3d_and_the_paper_schedule():
    """paper-3d-b case 2a: 3 * 10^7 environment states, no MDP; the fewest cells cutting any cell off is 5 > 3,
    and the argument holds under the paper's schedule too (the MDP refuses it)."""
    w = get_world("paper-3d-b")
    for schedule in ("constant", "paper"):
        r = case_probability(w, paper_case("2a", w, schedule=schedule), planner="wavefront")
        assert (r.method, r.probability, r.lower, r.upper) == ("never-blocked", 1.0, 1.0, 1.0)
        assert "the fewest that do: 5" in r.reason and "positive probability" in r.reason
    one = case_probability(w, paper_case("1", w), planner="wavefront")
    assert one.method == "never-blocked" and "changes end" in one.reason
    from abstraction import GameTooLargeError

    with pytest.raises(GameTooLargeError):  # within a horizon the argument says nothing: the MDP (too large)
        case_probability(w, paper_case("2a", w), planner="wavefront", horizon=40)


@pytest.mark.parametrize("seed", range(30))
def test_the_wavefront_with_a_longer_period_matches_case_1_exactly(seed):
    """T > 1: the wavefront walks T moves of its static path, then the one change decides (exact reference)."""
    rng = np.random.default_rng(41_000 + seed)
    world = None
    while world is None:
        world = random_world(rng, max_x=5, max_y=3)
    period = int(rng.integers(2, 4))
    spec = build_case_spec(world, "1", region=random_region(rng, world), count=int(rng.integers(1, 3)), period=period)
    if world.start_cell == world.goal_cell:
        return
    path = WavefrontPlanner().plan(world.grid, world.static_blocked, world.start_cell, world.goal_cell)
    wave = case_probability(world, spec, planner="wavefront")
    if path is None:
        assert wave.probability == 0.0
        return
    if len(path) - 1 <= period:  # the goal before the change
        assert wave.probability == 1.0
        return
    assert abs(wave.probability - case_1_reference(world, spec, int(path[period]))) <= 1e-8


@pytest.mark.parametrize("kind", ["2a", "2b"])
def test_the_wavefront_with_a_longer_period_matches_the_simulator(kind):
    """Cases 2a and 2b, T = 2: the chain's probability within a horizon against 600 simulated runs (5 sigma)."""
    from cases import build_world
    from otg_games import run_on_the_go

    world = build_world([[0, 4.0], [0, 1.2]], 0.2, [0.2, 0.6], [3.8, 0.6], name="corridor")
    spec = build_case_spec(world, kind, period=2, region=[[1.6, 2.4], [0.0, 1.2]], count=1, max_total=2)
    horizon = 9  # the shortest path's length: a detour or a wait costs the goal (p = 0.8 and 0.75)
    exact = case_probability(world, spec, planner="wavefront", horizon=horizon).probability
    assert 0.5 < exact < 0.99
    runs = 600
    reached = sum(run_on_the_go(world, spec, "wavefront", seed=s, max_steps=horizon, max_wait=horizon).outcome.value
                  == "reached" for s in range(runs))
    p = min(max(exact, 0.0), 1.0)
    sigma = max(np.sqrt(p * (1 - p) / runs), 1e-3)
    assert abs(reached / runs - exact) <= 5 * sigma, (reached / runs, exact)


def test_a_corridor_with_a_fractional_probability_takes_the_mdp_either_way():
    """10 x 2 corridor, case 1, two of the four cells of columns 4-5 placed: 4 of the 6 placements cut it
    (a column, or a diagonal pair: no corner cutting), so the robot gets through with probability 1/3."""
    from cases import build_world

    world = build_world([[0, 4.0], [0, 0.8]], 0.2, [0.2, 0.2], [3.8, 0.2], [])  # cells of 2h = 0.4 m
    spec = build_case_spec(world, "1", region=[[1.6, 2.4], [0.0, 0.8]], count=2)
    auto, mdp = case_probability(world, spec), case_probability(world, spec, method="mdp")
    assert auto.method == mdp.method == "mdp"
    assert abs(auto.probability - 1 / 3) <= 1e-9 and abs(mdp.probability - 1 / 3) <= 1e-9
    assert case_probability(world, spec, horizon=8).method == "sure-win"  # 9 moves at least: probability 0
    assert case_probability(world, spec, horizon=8).probability == 0.0
    assert abs(case_probability(world, spec, horizon=9).probability - 1 / 3) <= 1e-9


@pytest.mark.parametrize("period, max_wait", [(1, 0), (1, 2), (2, 5)])
def test_the_wavefront_gives_up_after_max_wait_as_the_loop_does(period, max_wait):
    """The corridor of 10 x 2 cells, case 2a with two of four cells placed every period: the robot is often
    cut off and waits; the chain with the count of waits in its state matches 500 simulated runs."""
    from cases import build_world
    from otg_games.loop import run_on_the_go

    world = build_world([[0, 4.0], [0, 0.8]], 0.2, [0.2, 0.2], [3.8, 0.2], [])
    spec = build_case_spec(world, "2a", region=[[1.6, 2.4], [0.0, 0.8]], count=2, period=period)
    exact = case_probability(world, spec, planner="wavefront", max_wait=max_wait).probability
    runs = 500
    hits = sum(run_on_the_go(world, spec, "wavefront", seed=s, max_wait=max_wait).outcome.value == "reached"
               for s in range(runs))
    sd = max((exact * (1 - exact) / runs) ** 0.5, 1e-3)
    assert abs(hits / runs - exact) <= 4.5 * sd, (hits / runs, exact)
    forever = case_probability(world, spec, planner="wavefront", max_wait=None).probability
    longer = case_probability(world, spec, planner="wavefront", max_wait=max_wait + 1).probability
    assert exact <= longer + 1e-12 <= forever + 2e-12


def test_max_wait_is_refused_for_the_optimal_planner():
    from abstraction import InputError

    w = get_world("paper-2d")
    with pytest.raises(InputError, match="the optimal planner has none"):
        case_probability(w, paper_case("static"), max_wait=3)
    with pytest.raises(InputError, match="whole number"):
        case_probability(w, paper_case("static"), planner="wavefront", max_wait=-1)


@pytest.mark.parametrize("seed", range(12))
def test_the_batched_wavefront_moves_are_the_planners_own(seed):
    """The chain's wavefront moves, computed for all environment states at once, against the planner's own
    labels and descent run state by state (2D random worlds and a small 3D room, with and without corners cut)."""
    from abstraction import build_product_game, legal_moves
    from cases import build_world
    from otg_games.planners import descent_successors, wavefront_labels
    from otg_games.probability.exact import _wavefront_moves

    rng = np.random.default_rng(4200 + seed)
    if seed % 3 == 2:
        world = build_world([[0, 1.6], [0, 1.2], [0, 1.2]], 0.2, [0.2, 0.2, 0.2], [1.4, 1.0, 1.0],
                            [[[0.4, 0.8], [0.0, 0.8], [0.0, 1.2]]], name="room", corner_cutting=bool(seed % 2))
    else:
        world = random_world(rng)
        if world is None:
            pytest.skip("the draw left fewer than two free cells")
    region = [[0.8, 1.6], [0.0, 1.2], [0.0, 1.2]] if world.ndim == 3 else random_region(rng, world)
    spec = build_case_spec(world, "2a", region=region, count=int(rng.integers(1, 3)),
                           period=int(rng.integers(1, 3)))
    model = build_case(world, spec)
    env = model.rules.game_face(model)
    _, enc = build_product_game(env, world.grid, world.static_blocked, world.start_cell, world.goal_cell, spec.period)
    got = _wavefront_moves(world, enc, env)
    occupancy = env.occupancy(np.arange(env.n_states))
    for s in range(env.n_states):
        blocked = world.static_blocked | occupancy[s]
        legal = legal_moves(world.grid, blocked)
        succ = descent_successors(world.grid, wavefront_labels(world.grid, blocked, world.goal_cell), legal,
                                  world.goal_cell)
        want = np.where(succ[enc.free_cells] >= 0, succ[enc.free_cells], enc.free_cells)
        for c in range(int(enc.planner_slots[s])):
            first = int(enc.planner_offset[s]) + c * enc.n_free
            assert np.array_equal(got[first:first + enc.n_free], want)


@pytest.mark.parametrize("seed", range(16))
def test_the_game_mdp_read_by_blocks_is_the_edge_list_mdp(seed):
    """The optimal planner's MDP, read off the game's CSR block by block, against the edge-list assembly."""
    from abstraction import build_product_game
    from otg_games.probability.exact import _environment_draws, _game_mdp, _product_mdp

    rng = np.random.default_rng(5100 + seed)
    world = random_world(rng)
    if world is None:
        pytest.skip("the draw left fewer than two free cells")
    kind = ("1", "2a", "2b")[seed % 3]
    options = dict(count=int(rng.integers(1, 3)), period=int(rng.integers(1, 3)))
    if kind == "2b":
        options["max_total"] = options["count"] + 1
    spec = build_case_spec(world, kind, region=random_region(rng, world), **options)
    model = build_case(world, spec)
    env = model.rules.game_face(model)
    game, enc = build_product_game(env, world.grid, world.static_blocked, world.start_cell, world.goal_cell,
                                   spec.period)
    lo, hi, env_prob = _environment_draws(game, enc, model, env)
    by_blocks = _game_mdp(game, lo, hi, env_prob)
    src = np.repeat(np.arange(game.n_vertices), game.out_degree)
    is_env = (src >= lo) & (src < hi)
    prob = np.ones(src.shape[0])
    prob[is_env] = env_prob
    by_edges = _product_mdp(game.n_vertices, src, game.indices.astype(np.int64), prob, is_env)
    assert np.array_equal(by_blocks.choice_state, by_edges.choice_state)
    a, b = by_blocks.probabilities, by_edges.probabilities
    assert np.array_equal(a.indptr, b.indptr) and np.array_equal(a.indices, b.indices)
    assert np.array_equal(a.data, b.data)


def test_a_huge_horizon_stops_at_the_fixed_point_and_answers_as_a_long_one():
    """--horizon 99999999999 (issue 26): the values settle exactly long before; the answer is that of any longer run."""
    from cases import get_world, paper_case
    from otg_games.probability.exact import case_probability

    w = get_world("paper-2d")
    spec = paper_case("2a", w, count=1)
    huge = case_probability(w, spec, planner="wavefront", horizon=99_999_999_999)
    long = case_probability(w, spec, planner="wavefront", horizon=20_000)
    assert huge.probability == long.probability and huge.lower == huge.upper

"""Reachability, safety, reach-avoid, Büchi, co-Büchi: references, witnesses, dualities."""

import numpy as np
import pytest

from solvers import (
    Buchi, CoBuchi, ReachAvoid, Reachability, Safety, attractor, solve_buchi, solve_cobuchi,
    solve_reach_avoid, solve_reachability, solve_safety, verify_solution,
)

from tests.solvers.games import random_edges, saved_on_failure, to_game
from tests.solvers.reference import adjacency, buchi_priorities, naive_attractor, naive_parity

SEEDS = range(30)


def _random(seed, n=None):
    rng = np.random.default_rng(seed)
    n = n or int(rng.integers(5, 150))
    owner, edges = random_edges(rng, n, max_out=3, dead_fraction=0.1)
    return rng, n, owner, edges, to_game(owner, edges)


@pytest.mark.parametrize("seed", SEEDS)
def test_reachability_and_safety_are_dual(seed):
    rng, n, owner, edges, game = _random(seed)
    target = rng.random(n) < 0.1
    succ = adjacency(owner, edges)
    with saved_on_failure("reach-safety", seed, owner, edges):
        for player in (0, 1):
            reach = solve_reachability(game, target, player)
            verify_solution(game, Reachability(target, player), reach)
            ref = naive_attractor(owner, succ, set(np.flatnonzero(target).tolist()), player)
            assert set(np.flatnonzero(reach.region(player)).tolist()) == set(ref)
            # Safety for the opponent in ~target is the complement of the attractor.
            safe = solve_safety(game, ~target, 1 - player)
            verify_solution(game, Safety(~target, 1 - player), safe)
            assert (safe.winner == reach.winner).all()
            assert (safe.rank == reach.rank).all()


@pytest.mark.parametrize("seed", SEEDS)
def test_reach_avoid_matches_attractor_inside_the_allowed_set(seed):
    rng, n, owner, edges, game = _random(100 + seed)
    target = rng.random(n) < 0.1
    avoid = rng.random(n) < 0.15
    succ = adjacency(owner, edges)
    with saved_on_failure("reach-avoid", seed, owner, edges):
        for player in (0, 1):
            sol = solve_reach_avoid(game, target, avoid, player)
            verify_solution(game, ReachAvoid(target, avoid, player), sol)
            ref = naive_attractor(owner, succ, set(np.flatnonzero(target).tolist()), player,
                                  forbidden=set(np.flatnonzero(avoid).tolist()))
            assert set(np.flatnonzero(sol.region(player)).tolist()) == set(ref)


@pytest.mark.parametrize("seed", SEEDS)
def test_buchi_and_cobuchi_match_naive_parity(seed):
    rng, n, owner, edges, game = _random(200 + seed, n=int(np.random.default_rng(seed).integers(5, 80)))
    accepting = rng.random(n) < 0.2
    succ = adjacency(owner, edges)
    with saved_on_failure("buchi", seed, owner, edges):
        for player in (0, 1):
            sol = solve_buchi(game, accepting, player)
            verify_solution(game, Buchi(accepting, player), sol)
            w0, _ = naive_parity(owner, succ, buchi_priorities(accepting.tolist(), player))
            assert set(np.flatnonzero(sol.region0).tolist()) == w0
            co = solve_cobuchi(game, accepting, 1 - player)
            verify_solution(game, CoBuchi(accepting, 1 - player), co)
            assert (co.winner == sol.winner).all()


def test_buchi_accepting_dead_end_of_the_player_is_lost():
    # Vertex 0 is accepting but a planner dead end: reaching it loses.
    game = to_game(owner=[0, 0], edges=[(1, 0)])
    sol = solve_buchi(game, [True, False])
    verify_solution(game, Buchi(np.array([True, False])), sol)
    assert sol.winner.tolist() == [1, 1]


def test_buchi_environment_dead_end_is_won():
    game = to_game(owner=[1, 0], edges=[(1, 0)])
    sol = solve_buchi(game, [False, False])
    assert sol.winner.tolist() == [0, 0]


def test_cobuchi_hand_checked():
    # 0 <-> 1 cycle through rejecting 1 (planner can leave to the safe loop 2).
    game = to_game(owner=[0, 1, 0], edges=[(0, 1), (1, 0), (0, 2), (2, 2)])
    sol = solve_cobuchi(game, [False, True, False])
    verify_solution(game, CoBuchi(np.array([False, True, False])), sol)
    assert sol.winner.tolist() == [0, 0, 0]
    assert sol.strategy[0][0] == 2


def test_safety_rank_is_opponent_attractor_rank():
    rng, n, owner, edges, game = _random(7)
    safe = rng.random(n) < 0.8
    sol = solve_safety(game, safe, 0)
    assert (sol.rank == attractor(game, ~safe, 1).rank).all()

"""Attractor: hand-checked games, a naive reference, dualities."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from solvers import NO_MOVE, GameGraph, InvalidGameError, attractor

from tests.solvers.games import random_edges, saved_on_failure, to_game
from tests.solvers.reference import adjacency, naive_attractor

# Environment vertex 1 has an escape to 3 (a planner loop): not attracted.
ESCAPE = dict(owner=[0, 1, 0, 0], edges=[(0, 1), (0, 2), (1, 2), (1, 3), (3, 3)])


def test_environment_escape_is_not_attracted():
    game = to_game(**ESCAPE)
    attr = attractor(game, [2], player=0)
    assert attr.region.tolist() == [True, False, True, False]
    assert attr.rank.tolist() == [1, -1, 0, -1]
    assert attr.strategy.tolist() == [2, NO_MOVE, NO_MOVE, NO_MOVE]


def test_environment_attracted_when_all_moves_lead_in():
    game = to_game(owner=[0, 1, 0], edges=[(0, 1), (1, 2), (1, 0), (2, 2)])
    attr = attractor(game, [2], player=0)
    # 1 is not attracted at layer 1 (it can go to 0); 0 needs 1 first: neither joins.
    assert attr.region.tolist() == [False, False, True]
    game = to_game(owner=[0, 1, 0], edges=[(0, 1), (1, 2), (2, 2)])
    attr = attractor(game, [2], player=0)
    assert attr.rank.tolist() == [2, 1, 0]
    assert attr.strategy.tolist() == [1, NO_MOVE, NO_MOVE]


def test_self_loop_target_and_unreachable_island():
    game = to_game(owner=[0, 0, 0, 1], edges=[(0, 0), (1, 0), (2, 3), (3, 2)])
    attr = attractor(game, [0], player=0)
    assert attr.region.tolist() == [True, True, False, False]
    assert attr.rank.tolist() == [0, 1, -1, -1]


def test_dead_ends_of_each_player():
    # 0: opponent dead end (joins at layer 1); 1: planner dead end (never joins);
    # 2: planner vertex that can reach the opponent dead end.
    game = to_game(owner=[1, 0, 0], edges=[(2, 0), (2, 1)])
    attr = attractor(game, [], player=0)
    assert attr.region.tolist() == [True, False, True]
    assert attr.rank.tolist() == [1, -1, 2]
    assert attr.strategy.tolist() == [NO_MOVE, NO_MOVE, 0]
    # For player 1 vertex 1 is the opponent's dead end; vertex 2 (the
    # opponent's) escapes to 0, which is player 1's own dead end.
    attr1 = attractor(game, [], player=1)
    assert attr1.region.tolist() == [False, True, False]
    assert attr1.rank.tolist() == [-1, 1, -1]


def test_dead_end_in_target_has_rank_zero():
    game = to_game(owner=[1, 0], edges=[(1, 0)])
    attr = attractor(game, [0], player=0)
    assert attr.rank.tolist() == [0, 1]


def test_rejects_bad_arguments():
    game = to_game(**ESCAPE)
    with pytest.raises(InvalidGameError, match="player must be 0 or 1"):
        attractor(game, [2], player=2)
    with pytest.raises(InvalidGameError, match="target must be a bool mask of shape"):
        attractor(game, np.zeros(3, dtype=bool), player=0)
    with pytest.raises(InvalidGameError, match="within"):
        attractor(game, [2], player=0, within=np.zeros(2, dtype=bool))


def _check_against_reference(seed, n, player, with_within):
    rng = np.random.default_rng(seed)
    owner, edges = random_edges(rng, n, max_out=3, dead_fraction=0.15)
    game = to_game(owner, edges)
    succ = adjacency(owner, edges)
    target = rng.random(n) < 0.1
    within = rng.random(n) < 0.8 if with_within else None
    attr = attractor(game, target, player, within=within)
    ref = naive_attractor(owner, succ, set(np.flatnonzero(target).tolist()), player,
                          None if within is None else set(np.flatnonzero(within).tolist()))
    with saved_on_failure("attractor", seed, owner, edges, player=player):
        expected_rank = np.full(n, -1)
        for v, r in ref.items():
            expected_rank[v] = r
        assert attr.rank.tolist() == expected_rank.tolist()
        assert attr.region.tolist() == (expected_rank >= 0).tolist()
        # Strategy: an edge to a strictly smaller rank, inside `within`.
        movers = np.flatnonzero(attr.region & (game.owner == player) & ~(target if within is None else target & within))
        for v in movers:
            w = attr.strategy[v]
            assert w in succ[v]
            assert 0 <= attr.rank[w] < attr.rank[v]
        others = np.setdiff1d(np.arange(n), movers)
        assert (attr.strategy[others] == NO_MOVE).all()


@pytest.mark.parametrize("seed", range(40))
def test_matches_naive_reference_on_random_games(seed):
    _check_against_reference(seed, n=int(20 + 7 * seed), player=seed % 2, with_within=seed % 3 == 0)


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(1, 60), player=st.integers(0, 1), with_within=st.booleans())
def test_matches_naive_reference_hypothesis(seed, n, player, with_within):
    _check_against_reference(seed, n, player, with_within)


@pytest.mark.parametrize("seed", range(10))
def test_within_equals_the_induced_subgame(seed):
    rng = np.random.default_rng(1000 + seed)
    n = 80
    owner, edges = random_edges(rng, n, max_out=3)
    game = to_game(owner, edges)
    within = rng.random(n) < 0.7
    target = (rng.random(n) < 0.1) & within
    keep = np.flatnonzero(within)
    new_id = -np.ones(n, dtype=np.int64)
    new_id[keep] = np.arange(keep.size)
    sub_edges = [(int(new_id[u]), int(new_id[v])) for u, v in edges if within[u] and within[v]]
    sub = GameGraph.from_edges(np.array(owner)[keep], [e[0] for e in sub_edges], [e[1] for e in sub_edges])
    for player in (0, 1):
        full = attractor(game, target, player, within=within)
        part = attractor(sub, target[keep], player)
        assert full.rank[keep].tolist() == part.rank.tolist()
        assert not full.region[~within].any()


@pytest.mark.parametrize("seed", range(10))
def test_monotone_in_the_target(seed):
    rng = np.random.default_rng(2000 + seed)
    owner, edges = random_edges(rng, 120)
    game = to_game(owner, edges)
    small = rng.random(120) < 0.05
    big = small | (rng.random(120) < 0.05)
    for player in (0, 1):
        a, b = attractor(game, small, player), attractor(game, big, player)
        assert not (a.region & ~b.region).any()
        assert (b.rank[a.region] <= a.rank[a.region]).all()


@pytest.mark.parametrize("seed", range(15))
def test_strategy_depth_is_the_worst_case_over_plays(seed):
    from functools import lru_cache

    from solvers import strategy_depth

    rng = np.random.default_rng(3000 + seed)
    n = 60
    owner, edges = random_edges(rng, n, max_out=3, dead_fraction=0.1)
    game = to_game(owner, edges)
    succ = adjacency(owner, edges)
    target = rng.random(n) < 0.1
    attr = attractor(game, target, 0)
    depth = strategy_depth(game, attr)

    @lru_cache(maxsize=None)
    def worst(v):  # naive: recursion over every play the strategy allows
        if target[v]:
            return 0
        if owner[v] == 0:
            return 1 + worst(int(attr.strategy[v]))
        return max((worst(w) for w in succ[v]), default=0)

    for v in np.flatnonzero(attr.region):
        assert depth[v] == worst(int(v))
    assert (depth[~attr.region] == -1).all()

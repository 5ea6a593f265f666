"""minimax_moves against a naive bounded-horizon reference and by playing its strategy."""

from __future__ import annotations

import numpy as np
import pytest

from solvers import GameGraph, attractor, minimax_moves
from tests.solvers.games import random_edges, saved_on_failure, to_game
from tests.solvers.reference import adjacency, naive_minimax_moves


@pytest.mark.parametrize("seed", range(300))
def test_values_match_the_naive_reference(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 14))
    owner, edges = random_edges(rng, n, max_out=3)
    target = set(rng.choice(n, size=min(n, int(rng.integers(0, 3))), replace=False).tolist())
    counted_arr = rng.random(n) < 0.6
    counted = set(np.flatnonzero(counted_arr).tolist())
    with saved_on_failure("minimax", seed, owner, edges, target=sorted(target)):
        game = to_game(owner, edges)
        mm = minimax_moves(game, sorted(target), 0, counted=counted_arr)
        ref = naive_minimax_moves(owner, adjacency(owner, edges), target, 0, counted)
        got = {v: int(x) for v, x in enumerate(mm.value) if x >= 0}
        assert got == ref
        # the region is the attractor's
        assert np.array_equal(mm.region, attractor(game, sorted(target), 0).region)


@pytest.mark.parametrize("seed", range(200))
def test_target_values_match_the_naive_reference(seed):
    """Targets worth different amounts (an on-the-fly solver's unexplored vertices with a lower bound)."""
    rng = np.random.default_rng(5000 + seed)
    n = int(rng.integers(1, 14))
    owner, edges = random_edges(rng, n, max_out=3)
    target = sorted(rng.choice(n, size=min(n, int(rng.integers(0, 4))), replace=False).tolist())
    worth = rng.integers(0, 5, size=n)
    counted_arr = rng.random(n) < 0.6
    with saved_on_failure("minimax-target-value", seed, owner, edges, target=target):
        game = to_game(owner, edges)
        mm = minimax_moves(game, target, 0, counted=counted_arr, target_value=worth)
        ref = naive_minimax_moves(owner, adjacency(owner, edges), set(target), 0,
                                  set(np.flatnonzero(counted_arr).tolist()), {v: int(worth[v]) for v in target})
        assert {v: int(x) for v, x in enumerate(mm.value) if x >= 0} == ref


def test_a_negative_target_value_is_refused():
    game = GameGraph.from_edges([0, 0], [0], [1])
    with pytest.raises(ValueError, match="target_value"):
        minimax_moves(game, [1], target_value=np.array([0, -1]))


@pytest.mark.parametrize("seed", range(100))
def test_strategy_achieves_the_value_against_every_opponent(seed):
    """Follow the strategy; the opponent explores every choice: never more than value counted moves."""
    rng = np.random.default_rng(1000 + seed)
    n = int(rng.integers(2, 12))
    owner, edges = random_edges(rng, n, max_out=3)
    target = {int(rng.integers(0, n))}
    game = to_game(owner, edges)
    mm = minimax_moves(game, sorted(target), 0)
    succ = adjacency(owner, edges)

    def worst(v, depth):  # most counted moves the opponent can force under the strategy
        if v in target:
            return 0
        assert depth < 4 * n, "the strategy loops"
        if owner[v] == 0:
            w = int(mm.strategy[v])
            assert w in succ[v]
            return 1 + worst(w, depth + 1)
        return max((worst(w, depth + 1) for w in succ[v]), default=0)

    for v in np.flatnonzero(mm.value >= 0):
        assert worst(int(v), 0) <= mm.value[v]


def test_opponent_moves_are_free_and_planner_moves_cost_one():
    # 0 (player) -> 1 (opponent) -> 2 (opponent) -> 3 target: one counted move
    game = GameGraph.from_edges([0, 1, 1, 0], [0, 1, 2], [1, 2, 3])
    assert minimax_moves(game, [3]).value.tolist() == [1, 0, 0, 0]
    # the attractor's rank counts all three moves
    assert attractor(game, [3], 0).rank.tolist() == [3, 2, 1, 0]


def test_an_opponent_zero_cost_cycle_keeps_the_target_away():
    game = GameGraph.from_edges([0, 1, 1, 0], [0, 1, 1, 2], [1, 2, 3, 1])
    assert minimax_moves(game, [3]).value.tolist() == [-1, -1, -1, 0]

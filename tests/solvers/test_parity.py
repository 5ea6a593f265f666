"""Zielonka against an independent naive Zielonka on Python sets."""

import numpy as np
import pytest

from solvers import InvalidGameError, Parity, solve_parity, verify_solution
from solvers.parity import compress_priorities

from tests.solvers.games import random_edges, saved_on_failure, to_game
from tests.solvers.reference import adjacency, naive_parity


@pytest.mark.parametrize("seed", range(60))
def test_matches_naive_zielonka(seed):
    rng = np.random.default_rng(500 + seed)
    n = int(rng.integers(2, 90))
    owner, edges = random_edges(rng, n, max_out=3, dead_fraction=0.08)
    game = to_game(owner, edges)
    priority = rng.integers(0, 1 + int(rng.integers(1, 12)), size=n)
    with saved_on_failure("parity", seed, owner, edges, priority=priority.tolist()):
        sol = solve_parity(game, priority)
        verify_solution(game, Parity(priority), sol)
        w0, w1 = naive_parity(owner, adjacency(owner, edges), priority.tolist())
        assert set(np.flatnonzero(sol.winner == 0).tolist()) == w0
        assert set(np.flatnonzero(sol.winner == 1).tolist()) == w1


def test_hand_checked_parity():
    # 0 (planner) chooses between a loop of priority 3 at 1 and a loop of 4 at 2.
    game = to_game(owner=[0, 1, 1], edges=[(0, 1), (0, 2), (1, 1), (2, 2)])
    sol = solve_parity(game, [0, 3, 4])
    assert sol.winner.tolist() == [0, 1, 0]
    assert sol.strategy[0][0] == 2


def test_compress_priorities_keeps_parity_and_order():
    prio = np.array([0, 2, 4, 7, 9, 10, 13])
    comp = compress_priorities(prio)
    assert (comp % 2 == prio % 2).all()
    assert comp.tolist() == [0, 0, 0, 1, 1, 2, 3]


def test_rejects_bad_priorities():
    game = to_game(owner=[0, 1], edges=[(0, 1), (1, 0)])
    with pytest.raises(InvalidGameError, match="shape"):
        solve_parity(game, [1])
    with pytest.raises(InvalidGameError, match="non-negative"):
        solve_parity(game, [1, -2])


def test_five_thousand_distinct_priorities_need_no_deep_python_recursion():
    """A chain i -> i-1 with priority i: Zielonka's recursion is 5,000 levels deep (RecursionError before)."""
    import numpy as np

    from solvers import GameGraph, solve_parity

    n = 5000
    game = GameGraph.from_edges(np.zeros(n, dtype=int), np.arange(n), np.maximum(np.arange(n) - 1, 0))
    sol = solve_parity(game, np.arange(n))
    assert (sol.winner == 0).all()  # every play ends in vertex 0's loop, priority 0
    assert (sol.strategy[0] == np.maximum(np.arange(n) - 1, 0)).all()

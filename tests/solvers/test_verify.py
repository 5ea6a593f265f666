"""verify_solution rejects each kind of defect."""

import dataclasses

import numpy as np
import pytest

from solvers import (
    Buchi, Parity, Reachability, Safety, Solution, VerificationError, solve_buchi, solve_parity,
    solve_reachability, solve_safety, verify_solution,
)

from tests.solvers.games import to_game

# A corridor 0 -> 1 -> 2 (target) with a planner loop at 3 and an
# environment vertex 4 that may go to 2 or 3.
CORRIDOR = dict(owner=[0, 0, 0, 0, 1], edges=[(0, 1), (1, 2), (2, 2), (3, 3), (0, 3), (4, 2), (4, 3), (1, 4)])
TARGET = np.array([False, False, True, False, False])


def _reach():
    game = to_game(**CORRIDOR)
    return game, solve_reachability(game, TARGET)


def _with(sol, **changes):
    return dataclasses.replace(sol, **changes)


def test_correct_solution_passes():
    game, sol = _reach()
    verify_solution(game, Reachability(TARGET), sol)


def test_rejects_a_move_that_is_not_an_edge():
    game, sol = _reach()
    s0 = sol.strategy[0].copy()
    s0[0] = 2  # 0 -> 2 is not an edge
    with pytest.raises(VerificationError, match="vertex 0 is not an edge") as info:
        verify_solution(game, Reachability(TARGET), _with(sol, strategy=(s0, sol.strategy[1])))
    assert info.value.vertex == 0


def test_rejects_a_move_out_of_the_region():
    game, sol = _reach()
    s0 = sol.strategy[0].copy()
    s0[0] = 3  # an edge, but into player 1's region
    with pytest.raises(VerificationError, match="vertex 0 leaves its winning region"):
        verify_solution(game, Reachability(TARGET), _with(sol, strategy=(s0, sol.strategy[1])))


def test_rejects_an_opponent_escape():
    game, sol = _reach()
    winner = sol.winner.copy()
    winner[4] = 0  # claim 4 for player 0, but 4 may escape to 3
    with pytest.raises(VerificationError, match="can leave its winning region from vertex 4"):
        verify_solution(game, Reachability(TARGET), _with(sol, winner=winner))


def test_rejects_rank_that_does_not_decrease():
    game, sol = _reach()
    rank = sol.rank.copy()
    rank[0] = 1  # equal to rank of its successor 1
    with pytest.raises(VerificationError, match="rank does not decrease from vertex 0"):
        verify_solution(game, Reachability(TARGET), _with(sol, rank=rank))


def test_rejects_a_cycle_claimed_as_reaching():
    # A planner loop 0 <-> 1 claimed to reach 2 with a cyclic "rank".
    game = to_game(owner=[0, 0, 0], edges=[(0, 1), (1, 0), (2, 2)])
    target = np.array([False, False, True])
    bogus = Solution(
        objective=Reachability(target), winner=np.zeros(3, np.int8),
        strategy=(np.array([1, 0, -1], np.int32), np.full(3, -1, np.int32)),
        rank=np.array([2, 1, 0], np.int32),
    )
    with pytest.raises(VerificationError, match="rank does not decrease"):
        verify_solution(game, Reachability(target), bogus)


def test_rejects_unsafe_safety_region():
    game = to_game(owner=[0, 0], edges=[(0, 0), (1, 1)])
    safe = np.array([True, False])
    sol = solve_safety(game, safe)
    verify_solution(game, Safety(safe), sol)
    bogus = _with(sol, winner=np.zeros(2, np.int8), strategy=(np.array([0, 1], np.int32), sol.strategy[1]))
    with pytest.raises(VerificationError, match="vertex 1 of player 0's safe region is unsafe"):
        verify_solution(game, Safety(safe), bogus)


def test_rejects_buchi_strategy_that_avoids_accepting():
    # 0 may loop on itself or go through accepting 1.
    game = to_game(owner=[0, 0], edges=[(0, 0), (0, 1), (1, 0)])
    acc = np.array([False, True])
    sol = solve_buchi(game, acc)
    verify_solution(game, Buchi(acc), sol)
    s0 = sol.strategy[0].copy()
    s0[0] = 0
    with pytest.raises(VerificationError, match="cycle through vertex 0"):
        verify_solution(game, Buchi(acc), _with(sol, strategy=(s0, sol.strategy[1])))


def test_rejects_wrong_parity_winner():
    game = to_game(owner=[1], edges=[(0, 0)])
    sol = solve_parity(game, [1])
    assert sol.winner.tolist() == [1]
    bogus = _with(sol, winner=np.array([0], np.int8))
    with pytest.raises(VerificationError, match="priority 1"):
        verify_solution(game, Parity(np.array([1])), bogus)


def test_rejects_malformed_winner():
    game, sol = _reach()
    with pytest.raises(VerificationError, match="neither 0 nor 1"):
        verify_solution(game, Reachability(TARGET), _with(sol, winner=np.full(5, 2, np.int8)))

"""Contracting player 0's stays in a region: the winner equals a brute force of "parity, and leave the region
infinitely often" on small random games."""

from __future__ import annotations

import itertools

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from solvers import GameGraph, InvalidGameError, solve_parity
from solvers.contraction import ContractionBudgetExceeded, contract_player0_regions


def _player0_wins_alone(succ, owner, pr, region, start) -> bool:
    """One player left: a reachable dead end of player 1, or a reachable cycle with an even maximum that leaves
    the region."""
    n = len(succ)
    g = nx.DiGraph()
    g.add_nodes_from(range(n))
    g.add_edges_from((u, w) for u in range(n) for w in succ[u])
    reach = nx.descendants(g, start) | {start}
    if any(owner[v] == 1 and not succ[v] for v in reach):
        return True
    for p in sorted(set(pr)):
        if p % 2:
            continue
        h = g.subgraph([v for v in reach if pr[v] <= p])
        for comp in nx.strongly_connected_components(h):
            cyclic = len(comp) > 1 or any(h.has_edge(v, v) for v in comp)
            if cyclic and any(pr[v] == p for v in comp) and any(not region[v] for v in comp):
                return True
    return False


def brute_force_winner(succ, owner, pr, region, start) -> int:
    """Player 1 (a Rabin player here) wins with a positional strategy iff it wins: try them all."""
    env = [v for v in range(len(succ)) if owner[v] == 1 and succ[v]]
    for choice in itertools.product(*[succ[v] for v in env]):
        fixed = [list(s) for s in succ]
        for v, w in zip(env, choice):
            fixed[v] = [w]
        if not _player0_wins_alone(fixed, owner, pr, region, start):
            return 1
    return 0


@st.composite
def games(draw):
    n = draw(st.integers(2, 8))
    owner = draw(st.lists(st.integers(0, 1), min_size=n, max_size=n))
    pr = draw(st.lists(st.integers(0, 3), min_size=n, max_size=n))
    succ = []
    for v in range(n):
        k = draw(st.integers(0 if v else 1, 2 if owner[v] else 3))
        succ.append(sorted(set(draw(st.lists(st.integers(0, n - 1), min_size=k, max_size=k)))))
    region = [bool(owner[v] == 0 and draw(st.booleans())) for v in range(n)]
    return succ, owner, pr, region


@settings(max_examples=300, deadline=None)
@given(games())
def test_the_contracted_winner_is_the_brute_forces(drawn):
    succ, owner, pr, region = drawn
    src = [u for u in range(len(succ)) for _ in succ[u]]
    dst = [w for u in range(len(succ)) for w in succ[u]]
    game = GameGraph.from_edges(owner, src, dst)
    c = contract_player0_regions(game, pr, region, sources=[0])
    win = solve_parity(c.game, c.priority).winner
    assert int(win[c.vertex_of_original[0]]) == brute_force_winner(succ, owner, pr, region, 0)


def test_a_stay_is_reconstructed_with_its_level():
    # 0 -> 1 -> 2 (region 0..2, priorities 0, 3, 0) -> 3 outside; 0 -> 3 directly
    game = GameGraph.from_edges([0, 0, 0, 1], [0, 1, 2, 0, 3], [1, 2, 3, 3, 0])
    c = contract_player0_regions(game, [0, 3, 0, 0], [True, True, True, False])
    assert c.stay(0, 3, 3) == [0, 1, 2]
    assert c.stay(0, 0, 3) == [0]
    with pytest.raises(ValueError):
        c.stay(0, 2, 3)
    levels = sorted(int(c.level[w]) for w in c.game.successors(int(c.vertex_of_original[0])))
    assert levels == [0, 3]


def test_a_stay_that_cannot_leave_is_a_loss():
    game = GameGraph.from_edges([0, 0], [0, 1], [1, 1])  # 1 loops for ever in the region, priority 0
    c = contract_player0_regions(game, [0, 0], [False, True])
    assert int(solve_parity(c.game, c.priority).winner[c.vertex_of_original[0]]) == 1
    # without the region the loop is won
    assert int(solve_parity(game, np.array([0, 0])).winner[0]) == 0


def test_bad_regions_are_refused_and_the_budget_counts_work():
    game = GameGraph.from_edges([0, 1], [0, 1], [1, 0])
    with pytest.raises(InvalidGameError, match="player 1"):
        contract_player0_regions(game, [0, 0], [True, True])
    line = GameGraph.from_edges([0] * 30 + [1], list(range(30)) + [30], list(range(1, 31)) + [0])
    with pytest.raises(ContractionBudgetExceeded):
        contract_player0_regions(line, [0] * 31, [True] * 30 + [False], max_work=10)

"""GR(1): the PPS fixpoint against the counter-product parity game, and its strategy checked on every play."""

from __future__ import annotations

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from solvers import GameGraph, solve_parity
from solvers.gr1 import controllable_predecessor, gr1_parity_game, solve_gr1


def random_game(rng: np.random.Generator, n: int) -> GameGraph:
    owner = rng.integers(0, 2, n)
    src, dst = [], []
    for v in range(n):
        k = int(rng.integers(0, 4)) if rng.random() < 0.9 else 0
        for w in rng.choice(n, size=min(k, n), replace=False):
            src.append(v)
            dst.append(int(w))
    return GameGraph.from_edges(owner, np.array(src, dtype=np.int64), np.array(dst, dtype=np.int64))


def strategy_wins(game: GameGraph, sol, assume, guarantee, start: int) -> bool:
    """Every play from ``start`` with player 0 on its counter strategy satisfies the condition."""
    assume = assume or [np.ones(game.n_vertices, dtype=bool)]
    graph = nx.DiGraph()
    first = (start, 0)
    todo, seen = [first], {first}
    stuck = False
    while todo:
        v, j = todo.pop()
        graph.add_node((v, j))
        j2 = sol.next_counter(v, j)
        succ = game.successors(v).tolist()
        if game.owner[v] == 0:
            if not succ:
                stuck = True
                continue
            m = int(sol.move[j, v])
            assert m in succ, "the strategy's move is a move of the game"
            succ = [m]
        for w in succ:
            graph.add_edge((v, j), (w, j2))
            if (w, j2) not in seen:
                seen.add((w, j2))
                todo.append((w, j2))
    if stuck:
        return False
    for comp in nx.strongly_connected_components(graph):
        nodes = list(comp)
        if len(nodes) == 1 and not graph.has_edge(nodes[0], nodes[0]):
            continue
        advances = any(sol.advance[j, v] for v, j in nodes)
        all_assumed = all(any(a[v] for v, _ in nodes) for a in assume)
        if all_assumed and not advances:
            return False
    return True


@pytest.mark.parametrize("seed", range(60))
def test_gr1_matches_the_parity_route_and_its_strategy_wins(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 14))
    game = random_game(rng, n)
    assume = [rng.random(n) < 0.4 for _ in range(int(rng.integers(0, 3)))]
    guarantee = [rng.random(n) < 0.4 for _ in range(int(rng.integers(0, 3)))]
    sol = solve_gr1(game, assume, guarantee)
    pg = gr1_parity_game(game, assume, guarantee)
    par = solve_parity(pg.game, pg.priority)
    reference = np.array([par.winner[pg.entry(v)] == 0 for v in range(n)])
    assert sol.region0.tolist() == reference.tolist()
    for v in np.flatnonzero(sol.region0):
        assert strategy_wins(game, sol, assume, guarantee, int(v))


def test_controllable_predecessor_counts_environment_dead_ends_in():
    game = GameGraph.from_edges([1, 0], [0], [1])
    assert controllable_predecessor(game, np.array([False, False])).tolist() == [False, False]
    assert controllable_predecessor(game, np.array([False, True])).tolist() == [True, False]
    lone = GameGraph.from_edges([1], [], [])
    assert controllable_predecessor(lone, np.array([False])).tolist() == [True]


def test_a_justice_assumption_can_make_a_patrol_realizable():
    # 0 (planner) -> 1 (env); env 1 -> 0 or stays in 1; the planner must see 0 infinitely often
    game = GameGraph.from_edges([0, 1], [0, 1, 1], [1, 0, 1])
    g = [np.array([True, False])]
    assert solve_gr1(game, [], g).region0.tolist() == [False, False]
    assert solve_gr1(game, [np.array([True, False])], g).region0.tolist() == [True, True]


def _streett_player0_alone(succ, owner, a, g, r, start) -> bool:
    """One player left: a reachable dead end of player 1, or a reachable cycle that misses the assumption, or
    meets the guarantee and misses the persistence's failures."""
    n = len(succ)
    graph = nx.DiGraph()
    graph.add_nodes_from(range(n))
    graph.add_edges_from((u, w) for u in range(n) for w in succ[u])
    reach = nx.descendants(graph, start) | {start}
    if any(owner[v] == 1 and not succ[v] for v in reach):
        return True
    for keep, need in (([v for v in reach if not a[v]], None), ([v for v in reach if not r[v]], g)):
        sub = graph.subgraph(keep)
        for comp in nx.strongly_connected_components(sub):
            cyclic = len(comp) > 1 or any(sub.has_edge(v, v) for v in comp)
            if cyclic and (need is None or any(need[v] for v in comp)):
                return True
    return False


def _with_player1_memory(succ, owner, a, g, r):
    """The game times player 1's two memory states: which of its two aims it is working on.

    Player 1 wins G F a & (F G !g | G F r).  Its Zielonka tree has two
    children at the root ({a, g} and {g, r}, both player 0's), so it needs
    two memory states (Dziembowski, Jurdzinski, Walukiewicz 1997), and their
    memory is the child it aims to leave: state 0 waits for an r (which
    leaves {a, g}), state 1 for an a (which leaves {g, r}); the state
    changes when a vertex shows what it waits for.  Positional strategies
    of the product are then all player 1 needs (G F a & G F r alone already
    needs the alternation: the failing example of the positional reference).
    Vertex ``2 v + m`` is ``v`` in memory state ``m``.
    """
    def after(m, v):
        return 1 if (m == 0 and r[v]) else 0 if (m == 1 and a[v]) else m

    n = len(succ)
    psucc = [[2 * w + after(m, v) for w in succ[v]] for v in range(n) for m in (0, 1)]
    twice = lambda x: [x[v] for v in range(n) for _ in (0, 1)]  # noqa: E731
    return psucc, twice(owner), twice(a), twice(g), twice(r)


@settings(max_examples=200, deadline=None)
@given(st.data())
def test_the_persistence_parity_game_matches_a_brute_force(data):
    """G F a -> (G F g & F G !r): the nested counter products' winner equals trying every strategy of player 1
    with the two memory states its objective needs (positional in the product with them)."""
    import itertools

    from solvers import gr1_persistence_parity_game

    n = data.draw(st.integers(2, 7))
    owner = data.draw(st.lists(st.integers(0, 1), min_size=n, max_size=n))
    succ = []
    for v in range(n):
        k = data.draw(st.integers(0 if v else 1, 2))
        succ.append(sorted(set(data.draw(st.lists(st.integers(0, n - 1), min_size=k, max_size=k)))))
    a, g, r = (data.draw(st.lists(st.booleans(), min_size=n, max_size=n)) for _ in range(3))
    game = GameGraph.from_edges(owner, [u for u in range(n) for _ in succ[u]], [w for u in range(n) for w in succ[u]])
    pp = gr1_persistence_parity_game(game, [a], [g], r)
    won = int(solve_parity(pp.game, pp.priority).winner[pp.entry(0)]) == 0
    psucc, powner, pa, pg, pr = _with_player1_memory(succ, owner, a, g, r)
    env = [v for v in range(2 * n) if powner[v] == 1 and psucc[v]]
    expected = True
    for choice in itertools.product(*[psucc[v] for v in env]):
        fixed = [list(s_) for s_ in psucc]
        for v, w in zip(env, choice):
            fixed[v] = [w]
        # player 1 also picks its first memory state
        if not all(_streett_player0_alone(fixed, powner, pa, pg, pr, start) for start in (0, 1)):
            expected = False
            break
    assert won == expected


def test_player_1_needs_its_memory_to_alternate_between_a_and_r():
    """The example hypothesis found: from vertex 0 player 1 goes to 3 (a, g) or 5 (r), both back to 0.  Each
    positional choice loses for it; alternating wins (G F a & G F r), and the solver says so."""
    from solvers import gr1_persistence_parity_game

    owner = [1, 0, 0, 0, 0, 0]
    succ = [[3, 5], [], [], [0], [], [0]]
    a = g = [False, False, False, True, False, False]
    r = [False, False, False, False, False, True]
    game = GameGraph.from_edges(owner, [u for u in range(6) for _ in succ[u]], [w for u in range(6) for w in succ[u]])
    pp = gr1_persistence_parity_game(game, [a], [g], r)
    assert int(solve_parity(pp.game, pp.priority).winner[pp.entry(0)]) == 1

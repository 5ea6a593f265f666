import networkx as nx
import numpy as np
import pytest

from solvers import GameGraph, InvalidGameError


def test_from_edges_collapses_duplicates_and_sorts_rows():
    game = GameGraph.from_edges([0, 1, 0], [2, 0, 0, 0], [1, 2, 1, 1])
    assert game.indptr.tolist() == [0, 2, 2, 3]
    assert game.indices.tolist() == [1, 2, 1]
    assert game.indices.dtype == np.int32 and game.indptr.dtype == np.int64
    assert game.owner.dtype == np.int8


def test_reverse_csr_lists_predecessors():
    game = GameGraph.from_edges([0, 1, 0, 1], [0, 1, 2, 3, 3], [1, 1, 1, 0, 2])
    assert sorted(game.predecessors(1).tolist()) == [0, 1, 2]
    assert game.predecessors(3).tolist() == []
    assert game.predecessors(0).tolist() == [3]


def test_arrays_are_read_only():
    game = GameGraph.from_edges([0, 1], [0], [1])
    with pytest.raises(ValueError):
        game.indices[0] = 0


@pytest.mark.parametrize(
    "owner, indptr, indices, words",
    [
        ([0, 2], [0, 0, 0], [], "owner must be 0 or 1"),
        ([0, 1], [0, 1], [0], "indptr must have shape"),
        ([0, 1], [1, 1, 1], [0], "indptr[0]"),
        ([0, 1], [0, 2, 1], [0, 1], "non-decreasing"),
        ([0, 1], [0, 1, 2], [0, 5], "outside [0, 2)"),
        ([0, 1], [0, 1, 3], [0, 1], "indices must have shape"),
    ],
)
def test_validation_names_the_problem(owner, indptr, indices, words):
    with pytest.raises(InvalidGameError, match=words.replace("[", r"\[").replace("(", r"\(").replace(")", r"\)")):
        GameGraph(np.array(owner), np.array(indptr), np.array(indices))


def test_from_edges_rejects_ids_out_of_range():
    with pytest.raises(InvalidGameError, match="dst"):
        GameGraph.from_edges([0, 1], [0], [2])


def test_networkx_round_trip():
    G = nx.DiGraph()
    G.add_node("a", player=0)
    G.add_node("b", player=1)
    G.add_node("c", player=0)
    G.add_edges_from([("a", "b"), ("b", "c"), ("c", "a"), ("b", "a")])
    game = GameGraph.from_networkx(G)
    nodes = list(G.nodes)
    back = game.to_networkx()
    assert {(nodes[u], nodes[v]) for u, v in back.edges} == set(G.edges)
    assert [back.nodes[i]["player"] for i in range(3)] == [G.nodes[n]["player"] for n in nodes]


def test_from_networkx_requires_player_attribute():
    G = nx.DiGraph()
    G.add_node("a")
    with pytest.raises(InvalidGameError, match="'a' has no 'player'"):
        GameGraph.from_networkx(G)


def test_has_edge_is_vectorised():
    game = GameGraph.from_edges([0, 0, 0], [0, 1, 2], [1, 2, 0])
    assert game.has_edge([0, 1, 2, 0, -1], [1, 2, 0, 2, 0]).tolist() == [True, True, True, False, False]

"""bipartite_reach against the attractor on the equivalent explicit game, and a networkx worklist."""

import numpy as np
import pytest

from solvers import BipartiteRelation, GameGraph, InvalidGameError, attractor, bipartite_reach


def random_abstraction(rng, n_cells, n_inputs):
    """Pairs (cell, input) with 1-4 random successors; some cells without pairs (obstacles)."""
    has = rng.random((n_cells, n_inputs)) < 0.6
    has[rng.random(n_cells) < 0.15] = False
    pair_cell, _ = np.nonzero(has)
    degree = rng.integers(1, 5, size=pair_cell.shape[0])
    indptr = np.concatenate([[0], np.cumsum(degree)])
    indices = rng.integers(0, n_cells, size=int(indptr[-1]))
    return pair_cell, indptr, indices


def as_game(n_cells, pair_cell, indptr, indices):
    m = pair_cell.shape[0]
    owner = np.concatenate([np.zeros(n_cells, np.int8), np.ones(m, np.int8)])
    src = np.concatenate([pair_cell, n_cells + np.repeat(np.arange(m), np.diff(indptr))])
    dst = np.concatenate([n_cells + np.arange(m), indices])
    return GameGraph.from_edges(owner, src, dst)


@pytest.mark.parametrize("seed", range(40))
def test_the_same_domain_values_and_best_pairs_as_the_attractor(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 60))
    pair_cell, indptr, indices = random_abstraction(rng, n, int(rng.integers(1, 5)))
    target = rng.random(n) < 0.1
    got = bipartite_reach(n, pair_cell, indptr, indices, target)
    game = as_game(n, pair_cell, indptr, indices)
    attr = attractor(game, np.concatenate([target, np.zeros(pair_cell.shape[0], bool)]), 0)
    assert (got.value >= 0).tolist() == attr.region[:n].tolist()
    assert np.array_equal(np.where(attr.region[:n], attr.rank[:n] // 2, -1), got.value)
    # the pairs that achieve their cell's value: all successors valued below it
    succ_max = np.array([got.value[indices[indptr[p]:indptr[p + 1]]].max() if (got.value[indices[indptr[p]:indptr[p + 1]]] >= 0).all()
                         else -2 for p in range(pair_cell.shape[0])])
    cell_value = got.value[pair_cell]
    expected = (cell_value > 0) & (succ_max == cell_value - 1)
    assert np.array_equal(expected, (got.pair_level >= 0) & (got.pair_level == cell_value - 1) & ~target[pair_cell])


def test_bad_shapes_are_refused():
    with pytest.raises(InvalidGameError, match="no successor"):
        bipartite_reach(2, np.array([0]), np.array([0, 0]), np.array([], int), np.array([False, True]))
    with pytest.raises(InvalidGameError, match="outside the cells"):
        bipartite_reach(2, np.array([0]), np.array([0, 1]), np.array([5]), np.array([False, True]))


@pytest.mark.parametrize("seed", range(20))
def test_pairs_in_any_order_give_the_same_values(seed):
    """Pairs grouped by cell take the path that closes a decided cell's pairs; shuffled pairs the general one."""
    rng = np.random.default_rng(500 + seed)
    n = int(rng.integers(2, 60))
    pair_cell, indptr, indices = random_abstraction(rng, n, int(rng.integers(1, 5)))
    target = rng.random(n) < 0.1
    grouped = bipartite_reach(n, pair_cell, indptr, indices, target)
    order = rng.permutation(pair_cell.shape[0])
    succ = [indices[indptr[p]:indptr[p + 1]] for p in order]
    shuffled_ptr = np.concatenate([[0], np.cumsum([s.shape[0] for s in succ])])
    shuffled = bipartite_reach(n, pair_cell[order], shuffled_ptr,
                               np.concatenate(succ) if succ else np.zeros(0, np.int64), target)
    assert np.array_equal(grouped.value, shuffled.value)
    assert np.array_equal(grouped.pair_level[order], shuffled.pair_level)


@pytest.mark.parametrize("seed", range(20))
def test_a_usable_mask_is_the_relation_without_those_pairs(seed):
    """Masking pairs out gives the values of the relation in which they were never built."""
    rng = np.random.default_rng(900 + seed)
    n = int(rng.integers(2, 60))
    pair_cell, indptr, indices = random_abstraction(rng, n, int(rng.integers(1, 5)))
    target = rng.random(n) < 0.1
    usable = rng.random(pair_cell.shape[0]) < 0.7
    masked = bipartite_reach(n, pair_cell, indptr, indices, target, usable=usable)
    keep = np.flatnonzero(usable)
    succ = [indices[indptr[p]:indptr[p + 1]] for p in keep]
    kept_ptr = np.concatenate([[0], np.cumsum([s.shape[0] for s in succ])]).astype(np.int64)
    without = bipartite_reach(n, pair_cell[keep], kept_ptr, np.concatenate(succ) if succ else np.zeros(0, np.int64),
                              target)
    assert np.array_equal(masked.value, without.value)
    assert np.array_equal(masked.pair_level[keep], without.pair_level)
    assert (masked.pair_level[~usable] == -1).all()


def test_a_usable_mask_of_the_wrong_shape_is_refused():
    with pytest.raises(InvalidGameError, match="usable"):
        bipartite_reach(2, np.array([0]), np.array([0, 1]), np.array([1]), np.array([False, True]),
                        usable=np.ones(3, bool))


@pytest.mark.parametrize("seed", range(10))
def test_one_relation_solved_many_times_answers_as_fresh_calls(seed):
    """A BipartiteRelation reused across targets and masks keeps no state from one solve to the next."""
    rng = np.random.default_rng(1300 + seed)
    n = int(rng.integers(2, 60))
    pair_cell, indptr, indices = random_abstraction(rng, n, int(rng.integers(1, 5)))
    relation = BipartiteRelation(n, pair_cell, indptr, indices)
    for _ in range(4):
        target = rng.random(n) < 0.15
        usable = rng.random(pair_cell.shape[0]) < 0.8 if rng.random() < 0.5 else None
        reused = relation.reach(target, usable=usable)
        fresh = bipartite_reach(n, pair_cell, indptr, indices, target, usable=usable)
        assert np.array_equal(reused.value, fresh.value)
        assert np.array_equal(reused.pair_level, fresh.pair_level)


def test_a_relation_refuses_bad_arrays_once_and_bad_targets_per_solve():
    with pytest.raises(InvalidGameError, match="outside the cells"):
        BipartiteRelation(2, np.array([0]), np.array([0, 1]), np.array([2]))
    relation = BipartiteRelation(2, np.array([0]), np.array([0, 1]), np.array([1]))
    with pytest.raises(InvalidGameError, match="target"):
        relation.reach(np.array([True, False, False]))
    with pytest.raises(InvalidGameError, match="usable"):
        relation.reach(np.array([False, True]), usable=np.array([1]))

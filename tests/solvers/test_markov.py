"""Reachability in MDPs and Markov chains against brute force over every deterministic policy."""

from __future__ import annotations

import itertools

import numpy as np
import scipy.sparse as sp
import pytest

from solvers.errors import InvalidGameError
from solvers.markov import MDP, prob0, prob1, reach_probability


def random_mdp(rng, n):
    choice_state, rows = [], []
    for s in range(n):
        for _ in range(int(rng.integers(1, 3))):
            row = np.zeros(n)
            succ = rng.choice(n, size=int(rng.integers(1, 3)), replace=False)
            weights = rng.integers(1, 4, size=succ.shape[0]).astype(float)
            row[succ] = weights / weights.sum()
            choice_state.append(s)
            rows.append(row)
    return MDP(n, np.array(choice_state), np.array(rows))


def chain_value(P, target):
    """Exact reachability of a Markov chain: graph for zero, a linear solve for the rest."""
    n = P.shape[0]
    reach = target.copy()
    while True:
        new = reach | ((P > 0) @ reach.astype(int) > 0)
        if np.array_equal(new, reach):
            break
        reach = new
    x = np.zeros(n)
    x[target] = 1.0
    u = reach & ~target
    if u.any():
        A = np.eye(int(u.sum())) - P[np.ix_(u, u)]
        b = P[np.ix_(u, target)].sum(axis=1)
        x[u] = np.linalg.solve(A, b)
    return x


def brute_force(mdp, target, maximise):
    dense = mdp.probabilities.toarray()
    options = [np.flatnonzero(mdp.choice_state == s) for s in range(mdp.n_states)]
    best = None
    for policy in itertools.product(*options):
        v = chain_value(dense[list(policy)], target)
        best = v if best is None else (np.maximum(best, v) if maximise else np.minimum(best, v))
    return best


@pytest.mark.parametrize("maximise", [True, False])
@pytest.mark.parametrize("seed", range(120))
def test_interval_iteration_brackets_the_brute_force_optimum(seed, maximise):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 7))
    mdp = random_mdp(rng, n)
    target = np.zeros(n, dtype=bool)
    target[rng.choice(n, size=int(rng.integers(1, 3)), replace=False)] = True
    exact = brute_force(mdp, target, maximise)
    bounds = reach_probability(mdp, target, maximise=maximise, eps=1e-10)
    assert np.all(bounds.lower <= exact + 1e-9) and np.all(exact <= bounds.upper + 1e-9)
    assert np.all(bounds.upper - bounds.lower <= 1e-9)
    # the graph algorithms are exact
    assert np.array_equal(prob0(mdp, target, maximise=maximise), exact <= 1e-12)
    assert np.array_equal(prob1(mdp, target, maximise=maximise), exact >= 1 - 1e-12)


def test_an_end_component_does_not_hold_the_upper_bound_at_one():
    # state 0 may loop for ever (choice 0) or leave to the target 1 or the sink 2 with 1/2 each
    mdp = MDP(3, np.array([0, 0, 1, 2]), [[1, 0, 0], [0, 0.5, 0.5], [0, 1, 0], [0, 0, 1]])
    bounds = reach_probability(mdp, [1], eps=1e-12)
    assert abs(bounds.upper[0] - 0.5) < 1e-12 and abs(bounds.lower[0] - 0.5) < 1e-12


def test_a_horizon_gives_the_exact_bounded_probability():
    chain = MDP.from_chain([[0.5, 0.5], [0, 1]])
    b = reach_probability(chain, [1], horizon=3)
    assert b.lower[0] == b.upper[0] == 1 - 0.5**3


def test_bad_models_are_refused():
    with pytest.raises(InvalidGameError, match="sum to 1"):
        MDP.from_chain([[0.5, 0.4], [0, 1]])
    with pytest.raises(InvalidGameError, match="at least one choice"):
        MDP(2, np.array([0]), [[1.0, 0.0]])
    with pytest.raises(InvalidGameError, match="at least one choice"):  # state 1 skipped
        MDP(3, np.array([0, 2]), [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    with pytest.raises(InvalidGameError, match="at least one choice"):  # the last state has none
        MDP(2, np.array([0, 0]), [[1.0, 0.0], [0.0, 1.0]])
    with pytest.raises(InvalidGameError, match="sum to 1"):  # a choice without any successor
        MDP(1, np.array([0]), sp.csr_matrix((1, 1)))


@pytest.mark.parametrize("seed", range(20))
def test_the_bellman_operator_is_the_best_choice_per_state(seed):
    """Padded (choices nearly uniform per state) or segmented (one state with many): the same values."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 30))
    counts = np.full(n, 3)
    counts[rng.integers(0, n)] = 2  # nearly uniform: padded
    if seed % 2:
        counts[0] = 40  # padding would double the rows: the segmented path is taken
    state = np.repeat(np.arange(n), counts)
    dense = rng.random((state.shape[0], n)) * (rng.random((state.shape[0], n)) < 0.4)
    dense[np.arange(state.shape[0]), rng.integers(0, n, state.shape[0])] += 0.1
    mdp = MDP(n, state, dense / dense.sum(axis=1, keepdims=True))
    assert (mdp._padded is None) == bool(seed % 2)
    values = rng.random(n)
    choice = mdp.probabilities @ values
    for maximise, reduce in ((True, np.max), (False, np.min)):
        expected = [reduce(choice[state == s]) for s in range(n)]
        np.testing.assert_allclose(mdp.bellman(values, maximise=maximise), expected, rtol=0, atol=1e-15)


@pytest.mark.parametrize("seed", range(30))
def test_prob1_started_from_the_complement_of_prob0_is_prob1(seed):
    rng = np.random.default_rng(seed)
    mdp = random_mdp(rng, int(rng.integers(2, 12)))
    target = rng.random(mdp.n_states) < 0.3
    assert (prob1(mdp, target, positive=~prob0(mdp, target)) == prob1(mdp, target)).all()


def test_prob1_refuses_a_prob0_answer_for_the_minimum():
    mdp = random_mdp(np.random.default_rng(1), 4)
    with pytest.raises(InvalidGameError, match="maximum only"):
        prob1(mdp, [0], maximise=False, positive=np.ones(4, bool))

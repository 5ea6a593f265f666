"""Reachability in Markov chains and Markov decision processes, with sound bounds.

An :class:`MDP` stores its choices as the rows of a sparse matrix: choice
r belongs to state ``choice_state[r]`` and moves to state s with
probability ``probabilities[r, s]``.  A Markov chain is an MDP with one
choice per state (:meth:`MDP.from_chain`).

* :func:`prob0` and :func:`prob1` -- the states of probability exactly 0 and
  exactly 1 (maximal or minimal over the policies), by graph algorithms
  alone: no floating point (Baier & Katoen, *Principles of Model
  Checking*, 2008, algorithms 45-48).
* :func:`reach_probability` -- the maximal (or minimal) probability of
  reaching the target, by *interval iteration*: a lower value from 0 and an
  upper value from 1 that both converge to the answer, iterated until they
  are ``eps`` apart, so the answer comes with a proof of its precision
  (Haddad & Monmege, TCS 2018; Baier et al., CAV 2017).  For the maximum
  the upper iteration is deflated on the maximal end components (Kelmendi
  et al., CAV 2018): inside one, the value is at most the best way out.
  ``horizon=N`` gives the exact probability of reaching the target within
  N steps instead.

Every step is a sparse matrix-vector product and the best choice of each
state (:meth:`MDP.bellman`: a maximum over one axis of a padded layout,
or a segment maximum where padding would cost too much); the loops run
over iterations, never over states.  The interval iteration runs on the
undecided states only, the decided ones merged into two absorbing states.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import breadth_first_order, connected_components

from solvers._kernels import expand_ranges
from solvers.errors import InvalidGameError

__all__ = ["MDP", "Bounds", "prob0", "prob1", "reach_probability", "maximal_end_components"]

#: Choices checked at a time when an MDP is validated (bounds the temporaries of the check).
_CHECK_CHUNK = 1 << 22


@dataclass(frozen=True, eq=False)
class MDP:
    """A finite MDP: choices as rows (see the module docstring).

    Attributes
    ----------
    n_states : int
    choice_state : int64[n_choices]
        The state of each choice, nondecreasing, every state with one at least.
    probabilities : scipy.sparse.csr_matrix
        (n_choices x n_states), every row summing to 1.
    """

    n_states: int
    choice_state: np.ndarray
    probabilities: sp.csr_matrix

    def __post_init__(self) -> None:
        cs = np.asarray(self.choice_state, dtype=np.int64)
        p = sp.csr_matrix(self.probabilities, dtype=float)
        if p.shape != (cs.shape[0], self.n_states):
            raise InvalidGameError(f"probabilities must be {cs.shape[0]} x {self.n_states}, got {p.shape}")
        # checked in pieces of _CHECK_CHUNK choices: no whole-model temporaries
        steps = [np.diff(cs[i:i + _CHECK_CHUNK + 1]) for i in range(0, max(cs.shape[0] - 1, 0), _CHECK_CHUNK)]
        if cs.shape[0] and (any(np.any(d < 0) for d in steps) or cs[0] < 0 or cs[-1] >= self.n_states):
            raise InvalidGameError("choice_state must be nondecreasing state ids")
        # nondecreasing: every state has a choice exactly when the ids start at 0, end at n - 1 and never skip one
        if cs.shape[0] == 0 or cs[0] != 0 or cs[-1] != self.n_states - 1 or any(np.any(d > 1) for d in steps):
            raise InvalidGameError("every state needs at least one choice")
        if p.data.size and p.data.min() < 0:
            raise InvalidGameError("every choice's probabilities must be non-negative and sum to 1")
        ones = np.ones(self.n_states)
        for i in range(0, cs.shape[0], _CHECK_CHUNK):
            if not np.allclose(p[i:i + _CHECK_CHUNK] @ ones, 1.0):
                raise InvalidGameError("every choice's probabilities must be non-negative and sum to 1")
        object.__setattr__(self, "choice_state", cs)
        object.__setattr__(self, "probabilities", p)

    @classmethod
    def from_chain(cls, matrix: Any) -> "MDP":
        """A Markov chain (one choice per state) from its transition matrix.

        Parameters
        ----------
        matrix : array-like or sparse (n x n)
            Row-stochastic transition probabilities.

        Returns
        -------
        MDP

        Examples
        --------
        >>> MDP.from_chain([[0.5, 0.5], [0.0, 1.0]]).n_states
        2
        """
        m = sp.csr_matrix(matrix, dtype=float)
        return cls(n_states=m.shape[0], choice_state=np.arange(m.shape[0]), probabilities=m)

    @cached_property
    def first_choice(self) -> np.ndarray:
        """int64[n_states]: the first choice row of each state."""
        return np.searchsorted(self.choice_state, np.arange(self.n_states))

    @cached_property
    def _padded(self) -> tuple[sp.csr_matrix, int] | None:
        """The choices laid out as ``k`` rows per state (a state's last choice repeated), or None.

        With that layout (slot-major) the best choice of every state is a
        ``max`` over the first axis of a ``(k, n_states)`` view, several times faster than a
        segment reduction; used only where padding adds at most a quarter
        of the rows (a few states with many choices would make it costly).
        """
        counts = np.diff(np.append(self.first_choice, self.choice_state.shape[0]))
        k = int(counts.max())
        if self.n_states * k > 1.25 * self.choice_state.shape[0]:
            return None
        slot = np.minimum(np.arange(k)[:, None], counts[None, :] - 1)  # slot-major: a slot's rows are contiguous
        rows = (self.first_choice[None, :] + slot).ravel()
        return self.probabilities[rows], k

    def bellman(self, values: np.ndarray, *, maximise: bool = True) -> np.ndarray:
        """Per state, the best (or worst) choice's expected ``values``: ``state_max(P @ values)``.

        Parameters
        ----------
        values : float64[n_states]
            The current value of each state.
        maximise : bool
            The best choice (True) or the worst (False).

        Returns
        -------
        float64[n_states]

        Examples
        --------
        >>> mdp = MDP(2, np.array([0, 0, 1]), sp.csr_matrix([[1.0, 0], [0, 1.0], [0, 1.0]]))
        >>> mdp.bellman(np.array([0.0, 1.0])).tolist(), mdp.bellman(np.array([0.0, 1.0]), maximise=False).tolist()
        ([1.0, 1.0], [0.0, 1.0])
        """
        padded = self._padded
        if padded is None:
            choice_values = self.probabilities @ values
            return self.state_max(choice_values) if maximise else self.state_min(choice_values)
        matrix, k = padded
        choice_values = (matrix @ values).reshape(k, self.n_states)
        return choice_values.max(axis=0) if maximise else choice_values.min(axis=0)

    def state_max(self, choice_values: np.ndarray) -> np.ndarray:
        """Per state, the maximum over its choices.

        Parameters
        ----------
        choice_values : float64[n_choices]
            A value per choice (state-action pair).

        Returns
        -------
        float64[n_states]
        """
        return np.maximum.reduceat(choice_values, self.first_choice)

    def state_min(self, choice_values: np.ndarray) -> np.ndarray:
        """Per state, the minimum over its choices.

        Parameters
        ----------
        choice_values : float64[n_choices]
            A value per choice (state-action pair).

        Returns
        -------
        float64[n_states]
        """
        return np.minimum.reduceat(choice_values, self.first_choice)


@dataclass(frozen=True)
class Bounds:
    """A reachability probability per state, with a sound interval.

    Attributes
    ----------
    lower, upper : float64[n_states]
        The true value lies in [lower, upper]; ``upper - lower <= eps``
        where the iteration converged (exact 0 and 1 where the graph
        algorithms decided).
    iterations : int
    """

    lower: np.ndarray
    upper: np.ndarray
    iterations: int

    @property
    def value(self) -> np.ndarray:
        """The interval's midpoint."""
        return (self.lower + self.upper) / 2


def _mask(mdp: MDP, target: Any) -> np.ndarray:
    t = np.asarray(target)
    if t.dtype == bool:
        if t.shape != (mdp.n_states,):
            raise InvalidGameError(f"target mask must have shape ({mdp.n_states},)")
        return t.copy()
    out = np.zeros(mdp.n_states, dtype=bool)
    out[t.astype(np.int64)] = True
    return out


def _support(mdp: MDP) -> sp.csr_matrix:
    """The 0/1 pattern of the positive entries (int8), built once per MDP."""
    cached = mdp.__dict__.get("_support")
    if cached is None:
        cached = mdp.probabilities.copy()
        cached.data = (cached.data > 0).astype(np.int8)
        cached.eliminate_zeros()
        mdp.__dict__["_support"] = cached
    return cached


def _support_by_successor(mdp: MDP) -> sp.csr_matrix:
    """The support transposed (state -> the choices that may lead to it), built once per MDP."""
    cached = mdp.__dict__.get("_support_t")
    if cached is None:
        cached = _support(mdp).T.tocsr()
        mdp.__dict__["_support_t"] = cached
    return cached


def _pre_state_graph(mdp: MDP) -> tuple[np.ndarray, np.ndarray]:
    """(indptr, states): for every state, the states of the choices that may lead to it (int32), built once."""
    cached = mdp.__dict__.get("_pre_states")
    if cached is None:
        by_succ = _support_by_successor(mdp)
        owner = mdp.choice_state.astype(np.int32 if mdp.n_states < 2**31 - 1 else np.int64)
        cached = (by_succ.indptr, owner[by_succ.indices])
        mdp.__dict__["_pre_states"] = cached
    return cached


def _exists_pre_closure(mdp: MDP, start: np.ndarray, allowed_choice: np.ndarray) -> np.ndarray:
    """States that reach ``start`` through allowed choices with positive probability (backward closure).

    One breadth-first search (scipy's, compiled) over the state graph
    "a choice of s may lead to t", reversed, from a virtual vertex joined to
    every start state.  Forbidden choices are filtered out of the entries
    first (one pass); with every choice allowed the reversed graph is
    built once per MDP.
    """
    n = mdp.n_states
    indptr, pre_states = _pre_state_graph(mdp)
    if not allowed_choice.all():
        by_succ = _support_by_successor(mdp)
        keep = allowed_choice[by_succ.indices]
        kept = np.zeros(keep.shape[0] + 1, dtype=np.int32 if keep.shape[0] < 2**31 - 1 else np.int64)
        np.cumsum(keep, out=kept[1:])
        indptr, pre_states = kept[indptr], pre_states[keep]
    sources = np.flatnonzero(start)
    reached = start.copy()
    if sources.shape[0] == 0:
        return reached
    # the virtual vertex n: its row lists every start state
    graph = sp.csr_matrix((np.ones(pre_states.shape[0] + sources.shape[0]),  # float64: what csgraph takes
                           np.concatenate([pre_states, sources.astype(pre_states.dtype)]),
                           np.append(indptr, indptr[-1] + sources.shape[0])), shape=(n + 1, n + 1))
    order = breadth_first_order(graph, n, directed=True, return_predecessors=False)
    reached[order[order < n]] = True
    return reached


def prob0(mdp: MDP, target: Any, *, maximise: bool = True) -> np.ndarray:
    """bool[n_states]: where the (maximal or minimal) probability of reaching ``target`` is exactly 0.

    Parameters
    ----------
    mdp : MDP
        The Markov decision process.
    target : bool mask or state ids
        The states to reach.
    maximise : bool
        True: no policy reaches the target; False: some policy avoids it surely.

    Returns
    -------
    bool[n_states]

    Examples
    --------
    >>> chain = MDP.from_chain([[1, 0, 0], [0.5, 0, 0.5], [0, 0, 1]])
    >>> prob0(chain, [2]).tolist()
    [True, False, False]
    """
    t = _mask(mdp, target)
    if maximise:
        return ~_exists_pre_closure(mdp, t, np.ones(mdp.choice_state.shape[0], dtype=bool))
    support = _support(mdp)
    # greatest fixpoint: non-target states with a choice staying inside
    inside = ~t
    while True:
        leaving = (support @ (~inside).astype(np.int8)) > 0
        stay = np.zeros(mdp.n_states, dtype=bool)
        stay[mdp.choice_state[~leaving]] = True
        nxt = inside & stay
        if np.array_equal(nxt, inside):
            return inside
        inside = nxt


def prob1(mdp: MDP, target: Any, *, maximise: bool = True, positive: np.ndarray | None = None) -> np.ndarray:
    """bool[n_states]: where the (maximal or minimal) probability of reaching ``target`` is exactly 1.

    Parameters
    ----------
    mdp : MDP
        The Markov decision process.
    target : bool mask or state ids
        The states to reach.
    maximise : bool
        True: some policy reaches it almost surely; False: every policy does.
    positive : bool[n_states], optional
        With ``maximise``: the complement of :func:`prob0`, when already
        known (the fixpoint starts there and skips its first closure,
        which would compute it again).

    Returns
    -------
    bool[n_states]

    Raises
    ------
    InvalidGameError
        For ``positive`` with ``maximise=False``.

    Examples
    --------
    >>> chain = MDP.from_chain([[1, 0, 0], [0.5, 0, 0.5], [0, 0, 1]])
    >>> prob1(chain, [2]).tolist()
    [False, False, True]
    """
    t = _mask(mdp, target)
    support = _support(mdp)
    if positive is not None and not maximise:
        raise InvalidGameError("positive (prob0's complement) applies to the maximum only")
    if not maximise:
        # every policy reaches the target surely-eventually unless some policy can get into prob0(min) avoiding it
        avoid = prob0(mdp, t, maximise=False)
        allowed = ~t[mdp.choice_state]
        return ~_exists_pre_closure(mdp, avoid & ~t, allowed) | t
    u = np.ones(mdp.n_states, dtype=bool) if positive is None else np.asarray(positive, dtype=bool).copy()
    while True:
        stays = (support @ (~u).astype(np.int8)) == 0  # choices whose successors all lie in u
        r = _exists_pre_closure(mdp, t, stays & u[mdp.choice_state])
        r &= u
        if np.array_equal(r, u):
            return u
        u = r


def _entries(mdp: MDP) -> tuple[sp.csr_matrix, np.ndarray, np.ndarray]:
    """The support, and the (choice row, successor state) of every positive entry."""
    support = _support(mdp)
    rows = np.repeat(np.arange(mdp.choice_state.shape[0]), np.diff(support.indptr))
    return support, rows, support.indices.astype(np.int64)


def _row_any(n_rows: int, rows: np.ndarray, flags: np.ndarray) -> np.ndarray:
    out = np.zeros(n_rows, dtype=bool)
    out[rows[flags]] = True
    return out


def maximal_end_components(mdp: MDP, within: np.ndarray) -> np.ndarray:
    """int64[n_states]: the maximal end component of each state inside ``within`` (-1 outside any).

    Repeatedly: strongly connected components of the graph of the choices
    still kept, then drop every choice that can leave its state's component
    (or the set), until nothing changes.

    Parameters
    ----------
    mdp : MDP
        The Markov decision process.
    within : bool[n_states]
        The sub-MDP to decompose.

    Returns
    -------
    int64[n_states]

    Examples
    --------
    >>> mdp = MDP(3, np.array([0, 0, 1, 2]), [[0, 1, 0], [0, 0, 1], [1, 0, 0], [0, 0, 1]])
    >>> maximal_end_components(mdp, np.array([True, True, True])).tolist()   # {0, 1} and {2}
    [0, 0, 1]
    """
    _, rows, cols = _entries(mdp)
    n, n_choices = mdp.n_states, mdp.choice_state.shape[0]
    own = mdp.choice_state[rows]
    alive = np.asarray(within, dtype=bool)[mdp.choice_state] & ~_row_any(n_choices, rows, ~within[cols])
    while True:
        keep = alive[rows]
        graph = sp.csr_matrix((np.ones(int(keep.sum()), dtype=np.int8), (own[keep], cols[keep])), shape=(n, n))
        _, label = connected_components(graph, directed=True, connection="strong")
        states = np.zeros(n, dtype=bool)
        states[mdp.choice_state[alive]] = True
        leaves = (label[cols] != label[own]) | ~states[cols]
        nxt = alive & ~_row_any(n_choices, rows, leaves)
        if np.array_equal(nxt, alive):
            break
        alive = nxt
    out = np.full(n, -1, dtype=np.int64)
    members = np.zeros(n, dtype=bool)
    members[mdp.choice_state[alive]] = True
    if members.any():
        _, comp = np.unique(label[members], return_inverse=True)
        out[members] = comp
    return out


def reach_probability(mdp: MDP, target: Any, *, maximise: bool = True, eps: float = 1e-9,
                      horizon: int | None = None, max_iterations: int = 1_000_000) -> Bounds:
    """The maximal (or minimal) probability of reaching ``target``, with sound bounds.

    Parameters
    ----------
    mdp : MDP
        The Markov decision process.
    target : bool mask or state ids
        The states to reach.
    maximise : bool
        The best choice (True) or the worst (False).
    eps : float
        Stop when ``upper - lower <= eps`` everywhere.
    horizon : int, optional
        Reach within this many steps: exact after ``horizon`` iterations
        (lower = upper).
    max_iterations : int
        Give up (the bounds then stay apart, still sound).

    Returns
    -------
    Bounds

    Examples
    --------
    A fair coin, repeated until heads (state 1) or tails twice in a row:

    >>> chain = MDP.from_chain([[0, 0.5, 0.5, 0], [0, 1, 0, 0], [0, 0.5, 0, 0.5], [0, 0, 0, 1]])
    >>> b = reach_probability(chain, [1])
    >>> round(float(b.lower[0]), 6), round(float(b.upper[0]), 6)
    (0.75, 0.75)
    """
    t = _mask(mdp, target)
    if horizon is not None:
        v = t.astype(float)
        for _ in range(int(horizon)):
            v = mdp.bellman(v, maximise=maximise)
            v[t] = 1.0
        return Bounds(lower=v, upper=v.copy(), iterations=int(horizon))
    zero = prob0(mdp, t, maximise=maximise)
    one = prob1(mdp, t, maximise=maximise, positive=~zero if maximise else None)
    unknown = ~(zero | one)
    lower, upper = one.astype(float), (~zero).astype(float)
    if not unknown.any():
        return Bounds(lower=lower, upper=upper, iterations=0)
    sub, inside = _undecided_part(mdp, unknown, one)
    sub_lower, sub_upper, it = _interval_iteration(sub, maximise, eps, max_iterations)
    lower[inside] = sub_lower[: inside.shape[0]]
    upper[inside] = sub_upper[: inside.shape[0]]
    return Bounds(lower=lower, upper=upper, iterations=it)


def _undecided_part(mdp: MDP, unknown: np.ndarray, one: np.ndarray) -> tuple[MDP, np.ndarray]:
    """The MDP restricted to the undecided states, every decided state merged into ONE (value 1) or ZERO.

    Returns the sub-MDP (states: the undecided ones in order, then ONE, then
    ZERO, both absorbing) and the ids of the undecided states.  Iterating
    on it costs what the undecided part costs, however large the rest.
    """
    inside = np.flatnonzero(unknown)
    k = inside.shape[0]
    column = np.where(one, k, k + 1)
    column[inside] = np.arange(k)
    rows, lengths = expand_ranges(np.append(mdp.first_choice, mdp.choice_state.shape[0]), inside)
    part = mdp.probabilities[rows]
    part = sp.csr_matrix((part.data, column[part.indices], part.indptr), shape=(rows.shape[0], k + 2))
    part.sum_duplicates()
    loops = sp.csr_matrix((np.ones(2), ([0, 1], [k, k + 1])), shape=(2, k + 2))
    sub = MDP(n_states=k + 2, choice_state=np.concatenate([np.repeat(np.arange(k), lengths), [k, k + 1]]),
              probabilities=sp.vstack([part, loops], format="csr"))
    return sub, inside


def _interval_iteration(mdp: MDP, maximise: bool, eps: float, max_iterations: int
                        ) -> tuple[np.ndarray, np.ndarray, int]:
    """Interval iteration on an undecided part (:func:`_undecided_part`): its states but ONE and ZERO."""
    n = mdp.n_states
    unknown = np.ones(n, dtype=bool)
    unknown[n - 2:] = False
    lower = np.zeros(n)
    upper = np.ones(n)
    lower[n - 2], upper[n - 1] = 1.0, 0.0
    pick = mdp.state_max if maximise else mdp.state_min
    p = mdp.probabilities
    mec = maximal_end_components(mdp, unknown) if maximise else np.full(n, -1)
    has_mec = mec >= 0
    leaving = None
    if has_mec.any():
        _, rows, cols = _entries(mdp)
        out_of_mec = mec[cols] != mec[mdp.choice_state[rows]]
        leaving = _row_any(mdp.choice_state.shape[0], rows, out_of_mec) & has_mec[mdp.choice_state]
        exit_rows = np.flatnonzero(leaving)
        exit_mec = mec[mdp.choice_state[exit_rows]]
    it = 0
    while it < max_iterations:
        it += 1
        lower = np.where(unknown, mdp.bellman(lower, maximise=maximise), lower)
        if leaving is None:
            upper = np.where(unknown, mdp.bellman(upper, maximise=maximise), upper)
        else:
            choice_up = p @ upper
            upper = np.where(unknown, pick(choice_up), upper)
            # deflate: inside an end component the value is at most its best way out
            best_exit = np.zeros(int(mec.max()) + 1)
            np.maximum.at(best_exit, exit_mec, choice_up[exit_rows])
            upper = np.where(has_mec, np.minimum(upper, best_exit[np.maximum(mec, 0)]), upper)
        if float(np.max(upper - lower)) <= eps:
            break
    return lower, upper, it

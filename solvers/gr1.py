"""GR(1) games on explicit graphs: the Piterman–Pnueli–Sa'ar fixpoint and its strategy of counters.

A GR(1) condition over a game graph is an implication between two
conjunctions of "infinitely often" (justice) conditions::

    (GF A_0 & ... & GF A_{m-1})  ->  (GF G_0 & ... & GF G_{n-1})

``A_i`` (the environment's assumptions) and ``G_j`` (the planner's
guarantees) are vertex sets.  Player 0 wins a play that visits every
``G_j`` infinitely often, or that visits some ``A_i`` only finitely often;
a player who cannot move loses (so safety on both sides lives in the graph:
a move that breaks a safety rule is no move).  The strict-implication
semantics of slugs ("the robot must not violate a guarantee before the
environment violates an assumption") is the graph's: a robot that breaks a
safety guarantee has no move and loses at once, whatever the environment
does later.

:func:`solve_gr1` computes player 0's winning region by the triple fixpoint

    Z = nu Z. /\\_j mu Y. \\/_i nu X. (G_j & Cpre Z) | Cpre Y | (!A_i & Cpre X)

where ``Cpre S`` is the set of vertices from which player 0 forces the next
vertex into ``S`` (its own vertices with a successor in ``S``, the
environment's with every successor in ``S``).  The innermost greatest
fixpoint is the complement of an environment attractor (to ``A_i`` outside
the vertices already good, never through them), so every level is
O(|V| + |E|) numpy work.  Its strategy keeps one counter ``j`` (the
guarantee it is heading for): it descends the ranks of ``mu Y`` for ``j``
(within one rank, the index ``i`` of the ``nu X`` it stays in never grows,
so a play that stops descending stays out of ``A_i`` forever) and, on a
vertex of ``G_j`` from which it can stay in ``Z``, moves into ``Z`` and
turns to ``j + 1``.

:func:`gr1_parity_game` is the independent route: the product of the graph
with two round-robin counters (one over the assumptions, one over the
guarantees) is a parity game with priorities 0 / 1 / 2, solved by
:func:`solvers.solve_parity`; its environment strategy (positional on the
product, so a strategy with counters on the graph) is the counter-strategy
of an unrealizable condition.

References
----------
N. Piterman, A. Pnueli, Y. Sa'ar, "Synthesis of Reactive(1) Designs",
VMCAI 2006; R. Bloem et al., "Synthesis of Reactive(1) designs", JCSS 78
(2012).

Examples
--------
A planner vertex 0 may loop or go to 1; vertex 1 (the environment's) goes
back to 0 or to 2 (a loop).  "Visit 0 infinitely often" is lost from 1
(the environment parks in 2) unless the environment must visit 1
infinitely often:

>>> from solvers import GameGraph
>>> game = GameGraph.from_edges([0, 1, 0], [0, 0, 1, 1, 2], [0, 1, 0, 2, 2])
>>> g0 = np.array([True, False, False])
>>> solve_gr1(game, [], [g0]).region0.tolist()
[True, False, False]
>>> solve_gr1(game, [np.array([False, True, False])], [g0]).region0.tolist()
[True, True, True]
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from solvers._kernels import attractor_kernel, expand_ranges
from solvers.constants import NO_MOVE
from solvers.errors import InvalidGameError
from solvers.graph import GameGraph, check_mask

__all__ = ["GR1Solution", "solve_gr1", "gr1_parity_game", "gr1_parity_game_bytes", "GR1ParityGame",
           "controllable_predecessor", "gr1_persistence_parity_game", "PersistenceParityGame"]

_NO_RANK = np.iinfo(np.int32).max


@dataclass(frozen=True, eq=False)
class GR1Solution:
    """Player 0's winning region of a GR(1) condition and its strategy with one counter.

    Attributes
    ----------
    region0 : bool[n]
        Where player 0 wins (the fixpoint ``Z``).
    rank : int32[n_guarantees, n]
        For each guarantee ``j``: the ``mu Y`` layer of every vertex
        (``int32`` max where the vertex is in no layer).
    stay : int32[n_guarantees, n]
        For each ``j``: the smallest ``i`` whose ``nu X`` holds the vertex at its layer.
    advance : bool[n_guarantees, n]
        The counter turns from ``j`` to ``j + 1`` on these vertices (``G_j`` from which the play stays in ``Z``).
    move : int32[n_guarantees, n]
        Player 0's move at its vertices for each counter value (``NO_MOVE`` where none is owed).
    n_assumptions : int
        The assumptions solved for (an empty list is one that always holds).
    """

    region0: np.ndarray = field(repr=False)
    rank: np.ndarray = field(repr=False)
    stay: np.ndarray = field(repr=False)
    advance: np.ndarray = field(repr=False)
    move: np.ndarray = field(repr=False)
    n_assumptions: int

    @property
    def n_guarantees(self) -> int:
        """The counter's range (at least 1)."""
        return int(self.move.shape[0])

    def next_counter(self, vertex: int, counter: int) -> int:
        """The counter after visiting ``vertex`` with ``counter``.

        Parameters
        ----------
        vertex : int
            The vertex just reached.
        counter : int
            The guarantee the strategy was heading for.

        Returns
        -------
        int
        """
        return (counter + 1) % self.n_guarantees if self.advance[counter, vertex] else counter


def controllable_predecessor(game: GameGraph, target: np.ndarray, *, source: np.ndarray | None = None) -> np.ndarray:
    """``Cpre``: the vertices from which player 0 forces the next vertex into ``target``.

    Player 0's vertices with a successor in ``target``; the environment's
    with every successor in it (an environment dead end is in).

    Parameters
    ----------
    game : GameGraph
        The game.
    target : bool[n]
        The set.
    source : int64[n_edges], optional
        The source of every edge (computed when not given).

    Returns
    -------
    bool[n]

    Examples
    --------
    >>> from solvers import GameGraph
    >>> game = GameGraph.from_edges([0, 1, 0], [0, 1, 1], [2, 0, 2])
    >>> controllable_predecessor(game, np.array([False, False, True])).tolist()
    [True, False, False]
    """
    n = game.n_vertices
    if source is None:
        source = np.repeat(np.arange(n, dtype=np.int64), np.diff(game.indptr))
    hits = np.bincount(source, weights=target[game.indices], minlength=n)
    degree = np.diff(game.indptr)
    return np.where(game.owner == 0, hits > 0, hits == degree)


def _masks(game: GameGraph, sets: Sequence[Any], name: str) -> list[np.ndarray]:
    return [check_mask(game, s, f"{name}[{k}]") for k, s in enumerate(sets)]


def solve_gr1(game: GameGraph, assumptions: Sequence[Any], guarantees: Sequence[Any]) -> GR1Solution:
    """Solve the GR(1) condition ``/\\ GF assumptions -> /\\ GF guarantees`` for player 0.

    Parameters
    ----------
    game : GameGraph
        The game graph (a player who cannot move loses).
    assumptions : sequence of bool[n]
        The environment's justice sets (empty: "true", always met).
    guarantees : sequence of bool[n]
        Player 0's justice sets (empty: only "never stuck", a safety game).

    Returns
    -------
    GR1Solution

    Raises
    ------
    InvalidGameError
        For a set of the wrong shape.

    Notes
    -----
    See the module docstring.  O(n_g * n_a * r * (|V| + |E|)) per round of
    the outer fixpoint, r the number of ``mu Y`` layers.

    Examples
    --------
    >>> from solvers import GameGraph
    >>> game = GameGraph.from_edges([0, 0], [0, 0, 1], [0, 1, 0])
    >>> sol = solve_gr1(game, [], [[True, False], [False, True]])
    >>> sol.region0.tolist(), sol.move[1, 0].item(), sol.move[0, 1].item()
    ([True, True], 1, 0)
    """
    n = game.n_vertices
    assume = _masks(game, assumptions, "assumptions") or [np.ones(n, dtype=bool)]
    guarantee = _masks(game, guarantees, "guarantees") or [np.ones(n, dtype=bool)]
    source = np.repeat(np.arange(n, dtype=np.int64), np.diff(game.indptr))
    rindptr, rindices = game.reverse
    owner, indptr, indices = game.owner, game.indptr, game.indices
    # Z starts inside the complement of the environment's attractor of player 0's dead ends: from there the
    # environment forces a finite play that player 0 loses, whatever the justice sets (a valid upper bound)
    stuck = (owner == 0) & (np.diff(indptr) == 0)
    doomed, _, _ = attractor_kernel(owner, indptr, indices, rindptr, rindices, stuck, 1, None)
    z = ~doomed
    n_g, n_a = len(guarantee), len(assume)
    rank = np.full((n_g, n), _NO_RANK, dtype=np.int32)
    stay = np.zeros((n_g, n), dtype=np.int32)

    def layers(j: int, z: np.ndarray) -> np.ndarray:
        # mu Y for guarantee j against the current Z; records the layer and the X index of each vertex
        rank[j] = _NO_RANK
        stay[j] = 0
        good = guarantee[j] & controllable_predecessor(game, z, source=source)
        y = np.zeros(n, dtype=bool)
        k = 0
        while True:
            b = good | controllable_predecessor(game, y, source=source)
            new_y = np.zeros(n, dtype=bool)
            for i in range(n_a - 1, -1, -1):  # the smallest i written last
                bad = assume[i] & ~b
                attracted, _, _ = attractor_kernel(owner, indptr, indices, rindptr, rindices, bad, 1, None, b)
                x = ~attracted
                fresh = x & ~y
                stay[j, fresh] = i
                new_y |= x
            fresh = new_y & ~y
            rank[j, fresh] = k
            if not fresh.any():
                return y
            y = new_y
            k += 1

    changed = True
    while changed:
        changed = False
        for j in range(n_g):
            y = layers(j, z)
            new_z = z & y
            if (new_z != z).any():
                changed = True
                z = new_z
    cpre_z = controllable_predecessor(game, z, source=source)
    advance = np.stack([g & cpre_z for g in guarantee])
    move = _moves(game, z, rank, stay, advance, n_a)
    return GR1Solution(region0=z, rank=rank, stay=stay, advance=advance, move=move, n_assumptions=len(assumptions))


def _moves(game: GameGraph, z: np.ndarray, rank: np.ndarray, stay: np.ndarray, advance: np.ndarray,
           n_a: int) -> np.ndarray:
    """Player 0's move per counter: into Z where the counter advances, else the successor of least (rank, stay)."""
    n = game.n_vertices
    n_g = rank.shape[0]
    move = np.full((n_g, n), NO_MOVE, dtype=np.int32)
    degree = np.diff(game.indptr)
    mine = (game.owner == 0) & (degree > 0)
    rows = np.flatnonzero(mine)
    if not rows.shape[0]:
        return move
    positions, lengths = expand_ranges(game.indptr, rows)
    source = np.repeat(rows, lengths)
    succ = game.indices[positions]
    for j in range(n_g):
        key = np.where(rank[j, succ] == _NO_RANK, np.iinfo(np.int64).max,
                       rank[j, succ].astype(np.int64) * (n_a + 1) + stay[j, succ])
        # where the counter advances, any successor in Z will do: rank it first
        next_j = (j + 1) % n_g
        in_z = z[succ]
        adv = advance[j, source]
        key_adv = np.where(in_z, rank[next_j, succ].astype(np.int64) * (n_a + 1) + stay[next_j, succ],
                           np.iinfo(np.int64).max)
        key = np.where(adv, key_adv, key)
        order = np.lexsort((key, source))
        first = np.ones(order.shape[0], dtype=bool)
        first[1:] = source[order][1:] != source[order][:-1]
        best = order[first]
        ok = key[best] < np.iinfo(np.int64).max
        move[j, source[best[ok]]] = succ[best[ok]]
    return move


@dataclass(frozen=True, eq=False)
class GR1ParityGame:
    """The product of a graph with the two round-robin counters, as a parity game.

    Attributes
    ----------
    game : GameGraph
        Product vertices ``(v, a, g, flag)`` in the order of :meth:`vertex`.
    priority : int64[N]
        2 where a round of the guarantees just completed, else 1 where a round
        of the assumptions did, else 0 (max-parity: player 0 wins on even).
    vertex_of : int64[N]
        The graph vertex of every product vertex.
    assume, guarantee : bool[n_assumptions, n], bool[n_guarantees, n]
        The justice sets (one "true" set where none was given).
    """

    game: GameGraph
    priority: np.ndarray = field(repr=False)
    vertex_of: np.ndarray = field(repr=False)
    assume: np.ndarray = field(repr=False)
    guarantee: np.ndarray = field(repr=False)

    @property
    def n_assumptions(self) -> int:
        """The assumption counter's range."""
        return int(self.assume.shape[0])

    @property
    def n_guarantees(self) -> int:
        """The guarantee counter's range."""
        return int(self.guarantee.shape[0])

    def vertex(self, v: np.ndarray | int, a: np.ndarray | int, g: np.ndarray | int,
               flag: np.ndarray | int) -> np.ndarray | int:
        """The product vertex id.

        Parameters
        ----------
        v : int or int array
            Graph vertex.
        a, g : int or int array
            Counter values after reading ``v``.
        flag : int or int array
            0, 1 (an assumption round ended at ``v``) or 2 (a guarantee round did).

        Returns
        -------
        int or int64 array
        """
        return _product_id(v, a, g, flag, self.n_assumptions, self.n_guarantees)

    def after(self, v: int, a: int, g: int) -> int:
        """The product vertex of entering graph vertex ``v`` with counters ``a`` and ``g`` (before reading it).

        Parameters
        ----------
        v : int
            Graph vertex.
        a, g : int
            The counters before.

        Returns
        -------
        int
        """
        a2, g2, flag = _read(self.assume, self.guarantee, np.array([v]), np.array([a]), np.array([g]))
        return int(self.vertex(v, a2[0], g2[0], flag[0]))

    def counters(self, p: int) -> tuple[int, int, int]:
        """``(a, g, flag)`` of product vertex ``p``.

        Parameters
        ----------
        p : int
            Product vertex.

        Returns
        -------
        tuple of int
        """
        flag = p % 3
        rest = p // 3
        return (rest // self.n_guarantees) % self.n_assumptions, rest % self.n_guarantees, flag

    def start_memory(self, v: int) -> tuple[int, int, int]:
        """The counters of a play that starts at graph vertex ``v`` (a strategy's memory there).

        Parameters
        ----------
        v : int
            Graph vertex.

        Returns
        -------
        tuple of int
        """
        return self.counters(self.entry(v))

    def locate(self, v: int, memory: tuple[int, int, int]) -> int:
        """The product vertex of graph vertex ``v`` under the counters ``memory``.

        Parameters
        ----------
        v : int
            Graph vertex.
        memory : tuple of int
            ``(a, g, flag)``.

        Returns
        -------
        int
        """
        return int(self.vertex(v, *memory))

    def read_memory(self, v: int, memory: tuple[int, int, int]) -> tuple[int, int, int]:
        """The counters after entering graph vertex ``v`` from ``memory``.

        Parameters
        ----------
        v : int
            Graph vertex entered.
        memory : tuple of int
            ``(a, g, flag)`` before.

        Returns
        -------
        tuple of int
        """
        return self.counters(self.after(v, memory[0], memory[1]))

    def entry(self, v: int) -> int:
        """The product vertex of a play that starts at graph vertex ``v`` (counters 0, read ``v``).

        Parameters
        ----------
        v : int
            Graph vertex.

        Returns
        -------
        int
        """
        return self.after(v, 0, 0)


def _product_id(v, a, g, flag, n_a: int, n_g: int):
    return ((np.asarray(v, dtype=np.int64) * n_a + a) * n_g + g) * 3 + flag


def _read(assume: np.ndarray, guarantee: np.ndarray, w: np.ndarray, a: np.ndarray, g: np.ndarray):
    """The counters after entering ``w`` (one step of each round-robin counter) and the flag."""
    n_a, n_g = assume.shape[0], guarantee.shape[0]
    a_hit = assume[a, w]
    g_hit = guarantee[g, w]
    a2 = np.where(a_hit, a + 1, a)
    g2 = np.where(g_hit, g + 1, g)
    a_wrap = a2 == n_a
    g_wrap = g2 == n_g
    a2[a_wrap] = 0
    g2[g_wrap] = 0
    flag = np.where(g_wrap, 2, np.where(a_wrap, 1, 0))
    return a2, g2, flag


def gr1_parity_game(game: GameGraph, assumptions: Sequence[Any], guarantees: Sequence[Any]) -> GR1ParityGame:
    """The GR(1) condition as a parity game on the product with two counters (the independent route).

    Parameters
    ----------
    game : GameGraph
        The game graph.
    assumptions, guarantees : sequence of bool[n]
        As for :func:`solve_gr1`.

    Returns
    -------
    GR1ParityGame

    Raises
    ------
    InvalidGameError
        For a set of the wrong shape, or a product past 2**31 - 1 vertices.

    Notes
    -----
    ``|V| * n_a * n_g * 3`` vertices, built by index arithmetic over the
    edges (no loop over vertices).  A play wins for player 0 iff its highest
    priority seen infinitely often is even: 2 infinitely often is every
    guarantee infinitely often; otherwise 1 infinitely often is every
    assumption infinitely often.

    Examples
    --------
    >>> from solvers import GameGraph, solve_parity
    >>> game = GameGraph.from_edges([0, 1, 0], [0, 0, 1, 1, 2], [0, 1, 0, 2, 2])
    >>> pg = gr1_parity_game(game, [], [[True, False, False]])
    >>> win = solve_parity(pg.game, pg.priority).winner
    >>> [int(win[pg.entry(v)]) for v in range(3)]
    [0, 1, 1]
    """
    n = game.n_vertices
    assume = np.stack(_masks(game, assumptions, "assumptions") or [np.ones(n, dtype=bool)])
    guarantee = np.stack(_masks(game, guarantees, "guarantees") or [np.ones(n, dtype=bool)])
    n_a, n_g = assume.shape[0], guarantee.shape[0]
    if n * n_a * n_g * 3 >= np.iinfo(np.int32).max:
        raise InvalidGameError(f"the counter product would have {n * n_a * n_g * 3:,} vertices, over 2**31 - 1")
    k = n_a * n_g * 3
    deg = np.diff(game.indptr)
    # the product's rows in order (v, a, g, flag), each with v's edges in order: its CSR built directly, a slice of
    # the graph's vertices at a time (the successors do not depend on the flag; rows come out sorted)
    indptr = np.zeros(n * k + 1, dtype=np.int64)
    np.cumsum(np.repeat(deg, k), out=indptr[1:])
    indices = np.empty(int(indptr[-1]), dtype=np.int32)
    per_vertex = deg * k
    ends = np.cumsum(per_vertex)
    chunk = 1 << 22
    v0 = 0
    while v0 < n:
        base = int(ends[v0 - 1]) if v0 else 0
        v1 = int(np.searchsorted(ends, base + chunk, side="right"))
        v1 = max(v1, v0 + 1)
        vs = np.arange(v0, v1, dtype=np.int64)
        lengths = per_vertex[v0:v1]
        total = int(lengths.sum())
        if total:
            row_v = np.repeat(vs, lengths)
            j = np.arange(total, dtype=np.int64) - np.repeat(np.cumsum(lengths) - lengths, lengths)
            d = deg[row_v]
            c = j // d
            w = game.indices[game.indptr[row_v] + j % d].astype(np.int64)
            a, g = c // (3 * n_g), (c // 3) % n_g
            a2, g2, flag = _read(assume, guarantee, w, a, g)
            indices[base: base + total] = _product_id(w, a2, g2, flag, n_a, n_g)
        v0 = v1
    owner = np.repeat(game.owner, k)
    product = GameGraph(owner=owner, indptr=indptr, indices=indices)
    priority = np.tile(np.array([0, 1, 2], dtype=np.int64), n * n_a * n_g)
    return GR1ParityGame(product, priority, np.repeat(np.arange(n, dtype=np.int64), k), assume, guarantee)


def gr1_parity_game_bytes(game: GameGraph, n_assumptions: int, n_guarantees: int, *, solved: bool = True) -> int:
    """An upper bound of the peak bytes of :func:`gr1_parity_game` (and of solving it by
    :func:`solvers.solve_parity`, ``solved``), from the sizes alone.

    Parameters
    ----------
    game : GameGraph
        The game graph.
    n_assumptions, n_guarantees : int
        Justice sets on each side (0 counts as 1).
    solved : bool
        Include the parity solver's arrays (its reverse edges and per-vertex work).

    Returns
    -------
    int

    Examples
    --------
    >>> game = GameGraph.from_edges([0, 1], [0, 1], [1, 0])
    >>> gr1_parity_game_bytes(game, 0, 1) > 0
    True
    """
    k = max(1, int(n_assumptions)) * max(1, int(n_guarantees)) * 3
    edges, vertices = int(game.n_edges) * k, int(game.n_vertices) * k
    built = 2 * 4 * edges + 2 * 8 * vertices + 2 * vertices + 8 * vertices * 2 + 8 * 8 * (1 << 22)
    if not solved:
        return built
    # Zielonka's recursion keeps sub-games, attractors and the reverse edges: about 6.5 times the game's arrays
    # measured (a 212-million-edge product: 6.5 GB), so 7 times is the bound
    return built + 7 * (4 * edges + 17 * vertices)


@dataclass(frozen=True, eq=False)
class PersistenceParityGame:
    """GR(1) with a persistence guarantee, as a parity game on two nested counter products
    (:func:`gr1_persistence_parity_game`).

    Attributes
    ----------
    inner : GR1ParityGame
        The graph times a round-robin counter over the assumptions and the persistence's failures (its
        rounds: the environment's generalized Büchi condition "every assumption and a failure, again and again").
    outer : GR1ParityGame
        ``inner``'s game times the GR(1) counters (assumptions, guarantees).
    priority : int64[m]
        3 where an inner round ends, else the GR(1) priority (2 a guarantee round, 1 an assumption round, 0).
    """

    inner: GR1ParityGame
    outer: GR1ParityGame
    priority: np.ndarray = field(repr=False)

    @property
    def game(self) -> GameGraph:
        """The parity game."""
        return self.outer.game

    @property
    def vertex_of(self) -> np.ndarray:
        """The graph vertex of every parity-game vertex."""
        return self.inner.vertex_of[self.outer.vertex_of]

    def entry(self, v: int) -> int:
        """The parity-game vertex of a play that starts at graph vertex ``v``.

        Parameters
        ----------
        v : int
            Graph vertex.

        Returns
        -------
        int
        """
        return self.outer.entry(self.inner.entry(v))

    def start_memory(self, v: int) -> tuple:
        """Both products' counters at the start ``v``.

        Parameters
        ----------
        v : int
            Graph vertex.

        Returns
        -------
        tuple
        """
        i = self.inner.entry(v)
        return self.inner.counters(i), self.outer.counters(self.outer.entry(i))

    def locate(self, v: int, memory: tuple) -> int:
        """The parity-game vertex of graph vertex ``v`` under ``memory``.

        Parameters
        ----------
        v : int
            Graph vertex.
        memory : tuple
            Both products' counters.

        Returns
        -------
        int
        """
        return self.outer.locate(self.inner.locate(v, memory[0]), memory[1])

    def read_memory(self, v: int, memory: tuple) -> tuple:
        """Both products' counters after entering graph vertex ``v``.

        Parameters
        ----------
        v : int
            Graph vertex entered.
        memory : tuple
            The counters before.

        Returns
        -------
        tuple
        """
        inner_mem = self.inner.read_memory(v, memory[0])
        i = self.inner.locate(v, inner_mem)
        return inner_mem, self.outer.read_memory(i, memory[1])


def gr1_persistence_parity_game(game: GameGraph, assumptions: Sequence[Any], guarantees: Sequence[Any],
                                rejecting: Any) -> PersistenceParityGame:
    """``(G F A_1 & ... & G F A_m) -> (G F G_1 & ... & G F G_n & F G !R)`` as a parity game (player 0's condition).

    Player 0 wins iff the environment does not meet every assumption and
    ``R`` infinitely often (its generalized Büchi condition, the inner
    counter: priority 3 where its round ends), and the GR(1) implication
    holds (the outer counters: 2, 1, 0).  A Streett condition with two
    pairs, made a parity condition by the two counters.

    Parameters
    ----------
    game : GameGraph
        The game graph.
    assumptions, guarantees : sequence of bool[n]
        Justice sets.
    rejecting : bool[n]
        Where the persistence fails.

    Returns
    -------
    PersistenceParityGame

    Examples
    --------
    >>> from solvers import solve_parity
    >>> game = GameGraph.from_edges([0, 0], [0, 0, 1], [0, 1, 1])   # stay at 0, or go to 1 for ever
    >>> pp = gr1_persistence_parity_game(game, [[True, True]], [[True, True]], [True, False])
    >>> int(solve_parity(pp.game, pp.priority).winner[pp.entry(0)])   # go to 1: it never fails there
    0
    """
    assume = _masks(game, assumptions, "assumptions")
    guarantee = _masks(game, guarantees, "guarantees")
    rejecting = _masks(game, [rejecting], "rejecting")[0]
    inner = gr1_parity_game(game, [], [*assume, rejecting])
    lift = inner.vertex_of
    outer = gr1_parity_game(inner.game, [a[lift] for a in assume], [g[lift] for g in guarantee])
    ends = inner.priority[outer.vertex_of] == 2
    priority = np.where(ends, 3, outer.priority).astype(np.int64)
    return PersistenceParityGame(inner, outer, priority)

"""Explicit two-player game graphs stored as CSR arrays.

A game is a directed graph whose vertices are split between player 0 (the
planner, existential) and player 1 (the environment, universal)::

    vertex  owner  successors          indptr  = [0, 2, 3, 3]
      0       0     1, 2               indices = [1, 2, 0]
      1       1     0                  owner   = [0, 1, 0]
      2       0     (none: dead end)

The successors of vertex ``v`` are ``indices[indptr[v]:indptr[v + 1]]``.
A player who has to move from a dead end loses the play.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING, Any

import numpy as np
import scipy.sparse as sp

from solvers.errors import InvalidGameError

if TYPE_CHECKING:  # pragma: no cover
    import networkx as nx

__all__ = ["GameGraph"]



def _readonly(array: np.ndarray) -> np.ndarray:
    array.flags.writeable = False
    return array


@dataclass(frozen=True, eq=False)
class GameGraph:
    """A finite two-player game graph in CSR form.

    Parameters
    ----------
    owner : int8 array of shape (n,)
        ``owner[v]`` is 0 (planner / existential) or 1 (environment /
        universal).
    indptr : int64 array of shape (n + 1,)
        Row pointers: monotone, ``indptr[0] == 0``, ``indptr[-1] == n_edges``.
    indices : int32 array of shape (n_edges,)
        Successor ids, each in ``[0, n)``.  Within a row they need not be
        sorted but must be distinct (use :meth:`from_edges` to collapse).

    Notes
    -----
    The arrays are validated once, copied to the canonical dtypes and made
    read-only.  The predecessor CSR (:attr:`reverse`) is computed on first use
    in O(|V| + |E|) and cached.

    Examples
    --------
    >>> game = GameGraph.from_edges([0, 1, 0], [0, 0, 1], [1, 2, 0])
    >>> game.n_vertices, game.n_edges
    (3, 3)
    >>> game.successors(0).tolist()
    [1, 2]
    >>> game.predecessors(0).tolist()
    [1]
    """

    owner: np.ndarray
    indptr: np.ndarray
    indices: np.ndarray

    def __post_init__(self) -> None:
        owner = np.asarray(self.owner)
        indptr = np.asarray(self.indptr)
        indices = np.asarray(self.indices)
        if owner.ndim != 1:
            raise InvalidGameError(f"owner must be one-dimensional, got shape {owner.shape}")
        n = owner.shape[0]
        if n >= np.iinfo(np.int32).max:
            raise InvalidGameError(f"a game has at most 2**31 - 2 vertices, got {n}")
        if owner.size and not np.isin(owner, (0, 1)).all():
            bad = int(np.flatnonzero(~np.isin(owner, (0, 1)))[0])
            raise InvalidGameError(f"owner must be 0 or 1; vertex {bad} has owner {owner[bad]!r}")
        if indptr.ndim != 1 or indptr.shape[0] != n + 1:
            raise InvalidGameError(
                f"indptr must have shape ({n + 1},) for {n} vertices, got {indptr.shape}"
            )
        if indptr[0] != 0:
            raise InvalidGameError(f"indptr[0] must be 0, got {indptr[0]}")
        if np.any(np.diff(indptr) < 0):
            bad = int(np.flatnonzero(np.diff(indptr) < 0)[0])
            raise InvalidGameError(f"indptr must be non-decreasing; it falls after vertex {bad}")
        if indices.ndim != 1 or indices.shape[0] != indptr[-1]:
            raise InvalidGameError(
                f"indices must have shape ({int(indptr[-1])},) = (indptr[-1],), got {indices.shape}"
            )
        if indices.size and (indices.min() < 0 or indices.max() >= n):
            bad = int(np.flatnonzero((indices < 0) | (indices >= n))[0])
            raise InvalidGameError(f"edge {bad} points to vertex {indices[bad]}, outside [0, {n})")
        object.__setattr__(self, "owner", _readonly(owner.astype(np.int8, copy=True)))
        object.__setattr__(self, "indptr", _readonly(indptr.astype(np.int64, copy=True)))
        object.__setattr__(self, "indices", _readonly(indices.astype(np.int32, copy=True)))

    # ------------------------------------------------------------------ sizes
    @property
    def n_vertices(self) -> int:
        """Number of vertices."""
        return int(self.owner.shape[0])

    @property
    def n_edges(self) -> int:
        """Number of edges."""
        return int(self.indices.shape[0])

    @property
    def nbytes(self) -> int:
        """Bytes held by the forward arrays (and the reverse ones once built)."""
        total = self.owner.nbytes + self.indptr.nbytes + self.indices.nbytes
        if "reverse" in self.__dict__:
            total += self.reverse[0].nbytes + self.reverse[1].nbytes
        return total

    @cached_property
    def out_degree(self) -> np.ndarray:
        """``int64[n]``: number of successors of every vertex."""
        return _readonly(np.diff(self.indptr))

    @cached_property
    def sources(self) -> np.ndarray:
        """``int32[n_edges]``: the source vertex of every edge (CSR order)."""
        return _readonly(
            np.repeat(np.arange(self.n_vertices, dtype=np.int32), self.out_degree)
        )

    @cached_property
    def reverse(self) -> tuple[np.ndarray, np.ndarray]:
        """Predecessor CSR ``(rindptr int64[n+1], rindices int32[n_edges])``.

        Built once by a counting sort (scipy's CSR -> CSC conversion).
        """
        n = self.n_vertices
        if self.n_edges == 0:
            return (_readonly(np.zeros(n + 1, dtype=np.int64)), _readonly(np.zeros(0, np.int32)))
        data = np.ones(self.n_edges, dtype=np.int8)
        csc = sp.csr_matrix((data, self.indices, self.indptr), shape=(n, n)).tocsc()
        return (
            _readonly(csc.indptr.astype(np.int64, copy=False)),
            _readonly(csc.indices.astype(np.int32, copy=False)),
        )

    # -------------------------------------------------------------- accessors
    def successors(self, vertex: int) -> np.ndarray:
        """Successor ids of ``vertex``.

        Parameters
        ----------
        vertex : int
            A vertex.

        Returns
        -------
        int32[k]
        """
        return self.indices[self.indptr[vertex] : self.indptr[vertex + 1]]

    def predecessors(self, vertex: int) -> np.ndarray:
        """Predecessor ids of ``vertex``.

        Parameters
        ----------
        vertex : int
            A vertex.

        Returns
        -------
        int32[k]
        """
        rindptr, rindices = self.reverse
        return rindices[rindptr[vertex] : rindptr[vertex + 1]]

    def has_edge(self, source: np.ndarray | int, target: np.ndarray | int) -> np.ndarray:
        """Vectorised edge test.

        Parameters
        ----------
        source, target : int or int array
            Broadcast against each other.

        Returns
        -------
        bool array
            True where ``source -> target`` is an edge.
        """
        source = np.asarray(source, dtype=np.int64)
        target = np.asarray(target, dtype=np.int64)
        n = self.n_vertices
        ok = (source >= 0) & (source < n) & (target >= 0) & (target < n)
        keys = self._sorted_edge_keys
        wanted = np.where(ok, source * n + target, -1)
        pos = np.searchsorted(keys, wanted)
        pos = np.minimum(pos, max(keys.shape[0] - 1, 0))
        found = keys[pos] == wanted if keys.shape[0] else np.zeros(wanted.shape, bool)
        return ok & found

    @cached_property
    def _sorted_edge_keys(self) -> np.ndarray:
        keys = self.sources.astype(np.int64) * self.n_vertices + self.indices
        return np.sort(keys)

    # ----------------------------------------------------------- constructors
    @classmethod
    def from_edges(cls, owner: Any, src: Any, dst: Any) -> "GameGraph":
        """Build a game from an owner array and parallel edge lists.

        Duplicate edges collapse to one; rows come out sorted.

        Parameters
        ----------
        owner : int array (n,)
            0 (planner) or 1 (environment) per vertex.
        src, dst : int arrays (m,)
            Edge sources and targets.

        Returns
        -------
        GameGraph

        Raises
        ------
        InvalidGameError
            For mismatched lengths, non-integer ids or ids out of range.

        Examples
        --------
        >>> g = GameGraph.from_edges([0, 1], [0, 0, 1], [1, 1, 1])
        >>> g.indices.tolist()
        [1, 1]
        """
        owner = np.asarray(owner)
        src = np.asarray(src)
        dst = np.asarray(dst)
        n = owner.shape[0] if owner.ndim == 1 else -1
        if src.shape != dst.shape or src.ndim != 1:
            raise InvalidGameError(
                f"src and dst must be one-dimensional and of equal length, got {src.shape} and {dst.shape}"
            )
        for name, arr in (("src", src), ("dst", dst)):
            if arr.size and not np.issubdtype(arr.dtype, np.integer):
                raise InvalidGameError(f"{name} must hold integer vertex ids, got dtype {arr.dtype}")
            if arr.size and (arr.min() < 0 or arr.max() >= max(n, 0)):
                bad = int(np.flatnonzero((arr < 0) | (arr >= max(n, 0)))[0])
                raise InvalidGameError(f"{name}[{bad}] = {arr[bad]} is outside [0, {max(n, 0)})")
        if n < 0:
            raise InvalidGameError(f"owner must be one-dimensional, got shape {owner.shape}")
        # sort + drop repeats: much faster than np.unique on large int64 keys
        keys = src.astype(np.int64) * n + dst.astype(np.int64)
        src_u, dst_u = src.astype(np.int64, copy=False), dst.astype(np.int64, copy=False)
        if keys.shape[0] > 1:
            step = np.diff(keys)
            changed = bool((step < 0).any())
            if changed:  # files and builders often list edges in order already
                keys.sort()
                step = np.diff(keys)
            if not step.all():
                keys = keys[np.concatenate([[True], step != 0])]
                changed = True
            if changed:  # only then are the edges read back from the keys (a division is slow)
                src_u = keys // max(n, 1)
                dst_u = keys % max(n, 1)
        indptr = np.zeros(n + 1, dtype=np.int64)
        np.cumsum(np.bincount(src_u, minlength=n), out=indptr[1:])
        return cls(owner, indptr, dst_u.astype(np.int32))

    @classmethod
    def from_networkx(cls, graph: "nx.DiGraph", player: str = "player") -> "GameGraph":
        """Build a game from a networkx ``DiGraph`` whose nodes carry ``player``.

        Vertex ``v`` of the game is ``list(graph.nodes)[v]`` (networkx's
        node order).

        Parameters
        ----------
        graph : networkx.DiGraph
            Nodes with an ``owner`` attribute (0 or 1); its edges are the moves.
        player : str
            The node attribute holding the owner (0 or 1).

        Returns
        -------
        GameGraph

        Raises
        ------
        InvalidGameError
            When a node has no owner attribute.

        Examples
        --------
        >>> import networkx as nx
        >>> G = nx.DiGraph()
        >>> G.add_node("a", player=0); G.add_node("b", player=1)
        >>> G.add_edge("a", "b")
        >>> game = GameGraph.from_networkx(G)
        >>> game.n_edges, game.owner.tolist(), list(G.nodes)
        (1, [0, 1], ['a', 'b'])
        """
        nodes = list(graph.nodes)
        index = {node: i for i, node in enumerate(nodes)}
        owner = []
        for node in nodes:
            data = graph.nodes[node]
            if player not in data:
                raise InvalidGameError(f"node {node!r} has no {player!r} attribute")
            owner.append(data[player])
        src = np.fromiter((index[u] for u, _ in graph.edges), dtype=np.int64, count=graph.number_of_edges())
        dst = np.fromiter((index[v] for _, v in graph.edges), dtype=np.int64, count=graph.number_of_edges())
        return cls.from_edges(np.asarray(owner), src, dst)

    def to_networkx(self, player: str = "player") -> "nx.DiGraph":
        """The game as a networkx ``DiGraph`` with node attribute ``player``.

        Parameters
        ----------
        player : str
            The node attribute to write the owner to.

        Returns
        -------
        networkx.DiGraph
        """
        import networkx as nx

        graph = nx.DiGraph()
        graph.add_nodes_from((v, {player: int(o)}) for v, o in enumerate(self.owner))
        graph.add_edges_from(zip(self.sources.tolist(), self.indices.tolist()))
        return graph


def check_mask(game: GameGraph, mask: Any, name: str) -> np.ndarray:
    """Validate a vertex set given as a bool mask (or an array of vertex ids)."""
    arr = np.asarray(mask)
    n = game.n_vertices
    if arr.dtype == bool:
        if arr.shape != (n,):
            raise InvalidGameError(f"{name} must be a bool mask of shape ({n},), got {arr.shape}")
        return arr
    if arr.size and not np.issubdtype(arr.dtype, np.integer):
        raise InvalidGameError(f"{name} must be a bool mask or integer vertex ids, got dtype {arr.dtype}")
    arr = arr.reshape(-1).astype(np.int64)
    if arr.size and (arr.min() < 0 or arr.max() >= n):
        raise InvalidGameError(f"{name} names a vertex outside [0, {n})")
    out = np.zeros(n, dtype=bool)
    out[arr] = True
    return out


def check_player(player: Any) -> int:
    """Validate a player id (0 or 1)."""
    if player not in (0, 1) or isinstance(player, bool):
        raise InvalidGameError(f"player must be 0 or 1, got {player!r}")
    return int(player)

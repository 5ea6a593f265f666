"""Parity games where player 0 may not stay in a region for ever: each stay becomes one choice.

A *region* is a set of player 0's vertices.  A play that enters it and
never leaves is counted as player 0's loss; every finite stay is
summarised by what matters to a parity condition (max priority seen
infinitely often): the highest priority met during the stay and the vertex
it leaves to.  The max priority seen infinitely often of a play that leaves
the region infinitely often is the highest of the stays' maxima that
recur, so the summary loses nothing.

The contracted game keeps every vertex outside the region; each *entry* of
the region (a region vertex with a predecessor outside it, or one of the
``sources``) becomes a vertex of player 0 with one successor per level
``p`` (a priority some stay from it reaches as its maximum), and that
level's vertex (priority ``p``) has one successor per vertex outside the
region that such a stay leaves to.  A stay that can never leave has no
level: its entry is a dead end of player 0 (a loss).

This is what a schedule whose long periods end when the robot chooses
(:func:`abstraction.phases.free_long_periods`) needs: the robot is then
stronger than the real one on every play that ends its periods, and the
plays that never end one are no real plays.

>>> from solvers import GameGraph, solve_parity
>>> # 0 (region, priority 1) loops on itself or goes to 1 (priority 0), which goes back to 0
>>> game = GameGraph.from_edges([0, 1], [0, 0, 1], [0, 1, 0])
>>> c = contract_player0_regions(game, [1, 0], [True, False])
>>> bool(solve_parity(c.game, c.priority).winner[c.vertex_of_original[1]] == 1)   # the stay's 1 recurs
True
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.sparse as sp

from solvers.errors import InvalidGameError
from solvers.graph import GameGraph, check_mask

__all__ = ["Contracted", "contract_player0_regions", "ContractionBudgetExceeded"]


class ContractionBudgetExceeded(RuntimeError):
    """The stays' summaries passed their budget of work (entries times region vertices reached)."""


@dataclass(frozen=True, eq=False)
class Contracted:
    """A contracted game (module docstring).

    Attributes
    ----------
    game : GameGraph
        The contracted game.
    priority : int64[m]
        Its priorities.
    origin : int64[m]
        The original vertex of each vertex (for a level's vertex: its entry's).
    level : int64[m]
        A level vertex's priority (-1 for the others).
    vertex_of_original : int64[n]
        Each original vertex's id in the contracted game (-1: a region
        vertex that is no entry).
    original : GameGraph
        The game it was made from.
    original_priority : int64[n]
    region : bool[n]
    """

    game: GameGraph
    priority: np.ndarray = field(repr=False)
    origin: np.ndarray = field(repr=False)
    level: np.ndarray = field(repr=False)
    vertex_of_original: np.ndarray = field(repr=False)
    original: GameGraph = field(repr=False)
    original_priority: np.ndarray = field(repr=False)
    region: np.ndarray = field(repr=False)

    def stay(self, entry: int, level: int, exit_to: int) -> list[int]:
        """One stay of the original game: from ``entry`` (a region vertex) to the last region vertex before ``exit_to``.

        Its highest priority is ``level``; a breadth-first search, for
        reports (counterexamples), not for the solving.

        Parameters
        ----------
        entry : int
            An original entry vertex.
        level : int
            The stay's highest priority.
        exit_to : int
            The original vertex outside the region it leaves to.

        Returns
        -------
        list of int
            Original region vertices, ``entry`` first.

        Raises
        ------
        ValueError
            When no such stay exists.
        """
        g, pr, region = self.original, self.original_priority, self.region
        if pr[entry] > level:
            raise ValueError(f"vertex {entry} has priority {pr[entry]}, above the level {level}")
        start = (int(entry), bool(pr[entry] == level))
        parent: dict[tuple[int, bool], tuple[int, bool] | None] = {start: None}
        queue = deque([start])
        while queue:
            node = queue.popleft()
            u, hit = node
            succ = g.successors(u)
            if hit and (succ == exit_to).any():
                path = []
                at: tuple[int, bool] | None = node
                while at is not None:
                    path.append(at[0])
                    at = parent[at]
                return path[::-1]
            for w in succ.tolist():
                if region[w] and pr[w] <= level:
                    nxt = (int(w), hit or bool(pr[w] == level))
                    if nxt not in parent:
                        parent[nxt] = node
                        queue.append(nxt)
        raise ValueError(f"no stay from {entry} at level {level} leaves to {exit_to}")


def contract_player0_regions(game: GameGraph, priority: Any, region: Any, *, sources: Any = None,
                             max_work: int | None = None) -> Contracted:
    """Contract every stay in ``region`` (player 0's vertices) into one choice (module docstring).

    Parameters
    ----------
    game : GameGraph
        The parity game.
    priority : int[n]
        Its priorities (max parity: player 0 wins iff the highest priority
        seen infinitely often is even).
    region : bool[n]
        Vertices of player 0 it may not stay in for ever.
    sources : bool[n] or sequence of int, optional
        Region vertices to keep as entries besides those entered from
        outside (say, where plays start).
    max_work : int, optional
        Budget: rows (entry, region vertex, level) the summaries may reach.

    Returns
    -------
    Contracted

    Raises
    ------
    InvalidGameError
        For a region vertex of player 1, or masks of the wrong shape.
    ContractionBudgetExceeded
        Past ``max_work``.
    """
    n = game.n_vertices
    region = check_mask(game, region, "region")
    pr = np.asarray(priority, dtype=np.int64).reshape(-1)
    if pr.shape[0] != n:
        raise InvalidGameError(f"priority has {pr.shape[0]} entries for {n} vertices")
    if (game.owner[region] != 0).any():
        raise InvalidGameError(f"region holds {int((game.owner[region] != 0).sum())} vertices of player 1")
    src = np.repeat(np.arange(n, dtype=np.int64), np.diff(game.indptr))
    dst = game.indices.astype(np.int64)
    entered = np.zeros(n, dtype=bool)
    entered[dst[~region[src] & region[dst]]] = True
    if sources is not None:
        s = np.asarray(sources)
        if s.dtype == bool:
            entered |= check_mask(game, s, "sources") & region
        else:
            s = s.astype(np.int64).reshape(-1)
            entered[s[region[s]]] = True
    entries = np.flatnonzero(entered)
    outside = np.flatnonzero(~region)
    # ids: the outside vertices, then the entries, then the level vertices
    new_id = np.full(n, -1, dtype=np.int64)
    new_id[outside] = np.arange(outside.shape[0])
    new_id[entries] = outside.shape[0] + np.arange(entries.shape[0])
    base = outside.shape[0] + entries.shape[0]
    keep_edge = ~region[src]
    e_src, e_dst = [new_id[src[keep_edge]]], [new_id[dst[keep_edge]]]
    levels_src, levels_dst, level_entry, level_value = [], [], [], []
    inner = region[src] & region[dst]
    leave = region[src] & ~region[dst]
    rid = np.full(n, -1, dtype=np.int64)
    members = np.flatnonzero(region)
    m = members.shape[0]
    rid[members] = np.arange(m)
    work = 0
    next_level_id = base
    for p in np.unique(pr[region]).tolist():
        allowed = region & (pr <= p)
        hit = allowed & (pr == p)
        # the layered graph over allowed region vertices: copy 0 (p not met yet), copy 1 (met)
        ok = inner & allowed[src] & allowed[dst]
        a, b = rid[src[ok]], rid[dst[ok]]
        to_hit = hit[dst[ok]]
        rows = np.concatenate([a, m + a])
        cols = np.concatenate([np.where(to_hit, m + b, b), m + b])
        step = sp.csr_matrix((np.ones(rows.shape[0], dtype=bool), (rows, cols)), shape=(2 * m, 2 * m))
        start_entries = entries[allowed[entries]]
        if not start_entries.shape[0]:
            continue
        start_col = rid[start_entries] + np.where(hit[start_entries], m, 0)
        reach = sp.csr_matrix((np.ones(start_entries.shape[0], dtype=bool),
                               (np.arange(start_entries.shape[0]), start_col)), shape=(start_entries.shape[0], 2 * m))
        frontier = reach
        while frontier.nnz:
            work += frontier.nnz
            if max_work is not None and work > max_work:
                raise ContractionBudgetExceeded(f"the stays' summaries passed their budget of {max_work:,} rows")
            nxt = (frontier @ step).astype(bool)
            nxt = nxt - nxt.multiply(reach)
            nxt.eliminate_zeros()
            reach = (reach + nxt).astype(bool)
            frontier = nxt
        # exits: from a copy-1 vertex along an edge out of the region
        lv = leave & allowed[src]
        out_rows, out_cols = rid[src[lv]] + m, dst[lv]
        exits = sp.csr_matrix((np.ones(out_rows.shape[0], dtype=bool), (out_rows, out_cols)), shape=(2 * m, n))
        got = (reach @ exits).astype(bool).tocoo()
        if not got.nnz:
            continue
        which = np.unique(got.row)
        ids = next_level_id + np.arange(which.shape[0])
        next_level_id += which.shape[0]
        slot = np.full(start_entries.shape[0], -1, dtype=np.int64)
        slot[which] = ids
        level_entry.append(start_entries[which])
        level_value.append(np.full(which.shape[0], p, dtype=np.int64))
        levels_src.append(np.concatenate([new_id[start_entries[which]], slot[got.row]]))
        levels_dst.append(np.concatenate([ids, new_id[got.col]]))
    total = next_level_id
    owner = np.zeros(total, dtype=np.int8)
    owner[: outside.shape[0]] = game.owner[outside]
    origin = np.concatenate([outside, entries] + level_entry).astype(np.int64)
    level = np.concatenate([np.full(base, -1, dtype=np.int64)] + level_value)
    priority_new = np.where(level >= 0, level, pr[origin])
    c_game = GameGraph.from_edges(owner, np.concatenate(e_src + levels_src), np.concatenate(e_dst + levels_dst))
    return Contracted(game=c_game, priority=priority_new, origin=origin, level=level, vertex_of_original=new_id,
                      original=game, original_priority=pr, region=region)

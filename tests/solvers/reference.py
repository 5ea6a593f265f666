"""Deliberately naive reference solvers: plain sets, dicts and loops.

Independent of the package's kernels: used only to cross-check them on
small games.
"""

from __future__ import annotations


def adjacency(owner, edges):
    succ = {v: set() for v in range(len(owner))}
    for u, v in edges:
        succ[u].add(v)
    return succ


def naive_attractor(owner, succ, target, player, within=None, forbidden=()):
    """Layer by layer, straight from the definition.  Returns {vertex: rank}.

    ``within`` is a subgame (edges leaving it vanish); ``forbidden`` vertices
    never join but edges into them remain (an escape for the opponent).
    """
    vertices = set(range(len(owner))) if within is None else set(within)
    forbidden = set(forbidden)
    rank = {v: 0 for v in target if v in vertices and v not in forbidden}
    layer = 0
    while True:
        layer += 1
        new = set()
        for v in vertices - set(rank) - forbidden:
            moves = [w for w in succ[v] if w in vertices]
            if owner[v] == player:
                if any(w in rank for w in moves):
                    new.add(v)
            elif all(w in rank for w in moves):
                new.add(v)
        if not new:
            return rank
        for v in new:
            rank[v] = layer


def naive_parity(owner, succ, priority, vertices=None):
    """Zielonka on Python sets, dead ends handled by the loser-moves rule.

    Returns (W0, W1) as sets.
    """
    if vertices is None:
        vertices = set(range(len(owner)))
        dead0 = {v for v in vertices if not succ[v] and owner[v] == 0}
        dead1 = {v for v in vertices if not succ[v] and owner[v] == 1}
        lose0 = set(naive_attractor(owner, succ, dead0, 1))
        lose1 = set(naive_attractor(owner, succ, dead1, 0))
        w0, w1 = naive_parity(owner, succ, priority, vertices - lose0 - lose1)
        return w0 | lose1, w1 | lose0
    if not vertices:
        return set(), set()
    top = max(priority[v] for v in vertices)
    p = top % 2
    tops = {v for v in vertices if priority[v] == top}
    a = set(naive_attractor(owner, succ, tops, p, vertices))
    sub = naive_parity(owner, succ, priority, vertices - a)
    if not sub[1 - p]:
        return (set(vertices), set()) if p == 0 else (set(), set(vertices))
    b = set(naive_attractor(owner, succ, sub[1 - p], 1 - p, vertices))
    rest = naive_parity(owner, succ, priority, vertices - b)
    if p == 0:
        return rest[0], rest[1] | b
    return rest[0] | b, rest[1]


def buchi_priorities(accepting, player):
    """Büchi for `player` as max-parity priorities (player 0 wins on even)."""
    if player == 0:
        return [2 if a else 1 for a in accepting]
    return [1 if a else 0 for a in accepting]


def naive_minimax_moves(owner, succ, target, player, counted, target_value=None):
    """Bounded-horizon games, horizon growing until nothing changes: {vertex: value}.

    Round r gives each vertex the least number of counted moves the player
    can guarantee when the play may last at most r moves; the values only
    fall, and they are final after len(owner) + 1 rounds of no change.
    ``target_value`` ({vertex: worth}) is what reaching a target is worth
    (default 0).
    """
    inf = float("inf")
    worth = {v: (0 if target_value is None else target_value.get(v, 0)) for v in target}
    val = {v: (worth[v] if v in target else inf) for v in range(len(owner))}
    for _ in range(4 * len(owner) + 4 + 4 * max(worth.values(), default=0)):
        new = {}
        for v in range(len(owner)):
            if v in target:
                new[v] = worth[v]
                continue
            moves = [val[w] for w in succ[v]]
            if owner[v] != player and not moves:
                new[v] = 0  # the opponent cannot move: it loses at once
                continue
            best = (min(moves) if owner[v] == player else max(moves)) if moves else inf
            new[v] = best + (1 if v in counted else 0)
        if new == val:
            break
        val = new
    return {v: x for v, x in val.items() if x != inf}

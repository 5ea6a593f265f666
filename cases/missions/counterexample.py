"""An unrealizable mission's play: a lasso the environment plays against the robot's first moves, checked.

Two ways to find one: for GR(1), on the product with the robot's first
moves fixed (:func:`gr1_violating_lasso`, linear: strongly connected
components); for the other conditions, the environment's counter-strategy
on the counter product (:func:`counter_strategy_play`).  Either way
:func:`report_play` checks that the play violates the mission, reads its
cells, obstacles and inputs, and replays every change through the kind's
own rule (``real``).

>>> # used by cases.missions.solve.solve_mission; see its tests
"""

from __future__ import annotations

import numpy as np

from cases.missions.product import ENV_LOSES, ROBOT_LOSES, MissionProduct
from cases.missions.results import MissionCounterexample

__all__ = ["gr1_violating_lasso", "counter_strategy_play", "follow_strategy", "report_play", "valuations", "replays"]


def gr1_violating_lasso(game, assume: list[np.ndarray], guarantee: list[np.ndarray], env_region: np.ndarray,
                        initial: int) -> tuple[list[int], int]:
    """A play from ``initial`` inside the environment's GR(1) winning region that the robot loses, the robot on its
    first move everywhere: (vertices, index where its cycle starts, or -1 when it ends at a dead end of the robot).

    The robot's positional strategy "first successor" is one of its strategies, so the environment, which wins
    against all, wins against it: with the robot's moves fixed the game is a graph, and a losing play is a path to
    one of the robot's dead ends or a lasso whose cycle meets every assumption set and misses some guarantee set
    (strongly connected components, one search per guarantee).  Linear in the graph: no counter product.

    Parameters
    ----------
    game : GameGraph
        The product game.
    assume, guarantee : list of bool[n]
        Justice sets.
    env_region : bool[n]
        The environment's winning region (a trap for the robot), holding ``initial``.
    initial : int
        Where the play starts.

    Returns
    -------
    list of int, int
    """
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import breadth_first_order, connected_components

    n = game.n_vertices
    src = np.repeat(np.arange(n, dtype=np.int64), np.diff(game.indptr))
    dst = game.indices.astype(np.int64)
    first = np.zeros(src.shape[0], dtype=bool)
    has = np.diff(game.indptr) > 0
    first[game.indptr[:-1][has]] = True
    keep = env_region[src] & env_region[dst] & ((game.owner[src] == 1) | first)
    s_all, d_all = src[keep], dst[keep]

    def restricted(mask: np.ndarray | None):
        ok = slice(None) if mask is None else (mask[s_all] & mask[d_all])
        s, d = s_all[ok], d_all[ok]
        return csr_matrix((np.ones(s.shape[0], dtype=np.int8), (s, d)), shape=(n, n))

    graph = restricted(None)

    def path_to(start: int, targets: np.ndarray, g=graph) -> list[int] | None:
        order, pred = breadth_first_order(g, start, directed=True, return_predecessors=True)
        hit = order[targets[order]]
        if not hit.shape[0]:
            return None
        v, out = int(hit[0]), []
        while v != start:
            out.append(v)
            v = int(pred[v])
        return [start] + out[::-1]

    def cycle_through(c: int, legs: list[np.ndarray], g) -> list[int]:
        """A closed walk from ``c`` back to ``c`` (at least one edge) meeting each set of ``legs`` in turn."""
        walk, at = [c], c
        for targets in legs:
            leg = path_to(at, targets, g)
            walk.extend(leg[1:])
            at = walk[-1]
        row = g.indices[g.indptr[at]:g.indptr[at + 1]]
        if at == c and len(walk) == 1:  # no leg moved: one step out, then back
            walk.append(int(row[0]))
            at = walk[-1]
        if at != c:
            walk.extend(path_to(at, np.eye(1, n, c, dtype=bool)[0], g)[1:])
        return walk

    reach = np.zeros(n, dtype=bool)
    reach[breadth_first_order(graph, initial, directed=True, return_predecessors=False)] = True
    dead = reach & (np.diff(game.indptr) == 0) & (game.owner == 0)
    if dead.any():
        return path_to(initial, dead), -1
    for g_set in guarantee or [np.zeros(n, dtype=bool)]:
        allowed = reach & ~g_set
        sub = restricted(allowed)
        n_comp, label = connected_components(sub, directed=True, connection="strong")
        sizes = np.bincount(label[allowed], minlength=n_comp)
        cyclic = sizes > 1
        cyclic[label[allowed & (np.asarray(sub.diagonal()) > 0)]] = True
        for a in assume:
            has = np.zeros(n_comp, dtype=bool)
            has[label[allowed & a]] = True
            cyclic &= has
        found = np.flatnonzero(cyclic)
        if not found.shape[0]:
            continue
        inside = allowed & (label == found[0])
        entry_path = path_to(initial, inside)
        c = entry_path[-1]
        cycle = cycle_through(c, [inside & a for a in assume], restricted(inside))
        return entry_path[:-1] + cycle[:-1], len(entry_path) - 1
    raise AssertionError("the environment wins but no play of the robot's first moves loses (a solver bug)")


def follow_strategy(game, env_strategy, entry: int) -> tuple[list[int], int, int]:
    """The play from ``entry`` with the environment on its strategy and the robot on its first move everywhere,
    until it repeats or ends: (vertices, index where the cycle starts or -1 when it ends, the vertex it repeats).

    Parameters
    ----------
    game : GameGraph
        The game.
    env_strategy : int[n]
        The environment's successor per vertex (negative: none owed; its first move then).
    entry : int
        Where the play starts.

    Returns
    -------
    list of int, int, int
    """
    seen: dict[int, int] = {}
    path: list[int] = []
    v = int(entry)
    while v not in seen:
        seen[v] = len(path)
        path.append(v)
        succ = game.successors(v)
        if succ.shape[0] == 0:
            return path, -1, v
        nxt = int(env_strategy[v]) if game.owner[v] == 1 else -1
        v = nxt if nxt >= 0 else int(succ[0])
    return path, seen[v], v


def counter_strategy_play(product: MissionProduct, game, priority, env_strategy, entry: int, vertex_of, *, rule, model
                          ) -> MissionCounterexample:
    """A lasso play: the environment on its strategy, the robot on its first move everywhere."""
    path, cycle_at, _ = follow_strategy(game, env_strategy, entry)
    return report_play(product, path, cycle_at, priority, vertex_of, rule=rule)


def report_play(product: MissionProduct, path: list[int], cycle_at: int, priority, vertex_of, *, rule,
                 shortened: bool = False) -> MissionCounterexample:
    """The counterexample of a play of a game over the product (``vertex_of``: its vertex -> product vertex):
    checked to violate the mission on ``priority``, its readings, and whether every change replays."""
    ended = cycle_at < 0
    pv = [int(vertex_of[p]) for p in path]
    if ended:
        last = pv[-1]
        why = ("a guarantee's safety or initial condition fails" if last == ROBOT_LOSES else
               "the robot has no move")
        if last == ENV_LOSES:
            raise AssertionError("the counter-strategy's play ends at an assumption's failure")  # a solver bug
    else:
        top = int(max(priority[p] for p in path[cycle_at:]))
        if top % 2 == 0:
            raise AssertionError("the counter-strategy's cycle is won by the robot")  # a solver bug
        why = ("the cycle meets every assumption but misses a guarantee's justice" if top == 1 else
               "the cycle leaves a persistence guarantee's region")
    # the readings along the play: the robot's cell, obstacles and inputs per step
    readings = [(k, p) for k, p in enumerate(pv) if p >= 2 and product.reading[p]]
    explored = product.explored
    cells = [int(explored.cell([product.vertex[p]])[0]) for _, p in readings]
    words = [explored.words([product.vertex[p]])[0] for _, p in readings]
    occ = np.asarray(rule.occupancy(np.array(words).reshape(-1, explored.n_words)), dtype=bool) if words else \
        np.zeros((0, 0), bool)
    obstacles = [np.flatnonzero(o).tolist() for o in occ]
    inputs = valuations(product, readings)
    cycle_start = -1 if ended else next((i for i, (k, _) in enumerate(readings) if k >= cycle_at), len(readings))
    real = replays(rule, cells, words)
    return MissionCounterexample(cells, obstacles, inputs, cycle_start, why, real, words, shortened)


def valuations(product: MissionProduct, readings) -> list[int]:
    """The inputs' valuation at every reading of a play: the one whose reading leads to the next state."""
    compiled = product.compiled
    k = len(compiled.inputs)
    if not k:
        return [0] * len(readings)
    out = []
    q_prev = compiled.initial_state
    for _, p in readings:
        q_new, robot, env = compiled.read_every_input(q_prev, product.letters[int(product.vertex[p])])
        fits = np.flatnonzero((q_new == product.state[p]) & ~robot & ~env)
        out.append(int(fits[0]) if fits.shape[0] else -1)
        q_prev = int(product.state[p])
    return out


def replays(rule, cells, words) -> bool:
    """Every change along the play passes the kind's own rule (a real rule judges it; a face rule cannot)."""
    if not bool(getattr(rule, "exact", False)):
        return False
    judge = getattr(rule, "judge", None)
    if judge is None:
        return True  # an exact rule without a judge: its moves are the kind's by construction
    context = rule.start_context()
    n_change = 0
    for k in range(1, len(cells)):
        if not (words[k] == words[k - 1]).all():
            n_change += 1
            violation, _, context = judge(words[k - 1], words[k], list(cells[: k + 1]), context, n_change)
            if violation is not None:
                return False
    return True

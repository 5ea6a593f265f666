"""Every mission pattern against an independent reference on random tiny scenarios of every kind.

The reference builds its own product of the scenario's explored game with a
small automaton written here for each pattern (Python loops over a few
thousand vertices), and solves it with the plain solvers: reachability,
safety, Büchi, co-Büchi, or a parity game with three priorities (GR(1) with
one assumption and one guarantee).  The mission solver (its compiler,
monitor, product and GR(1) / co-Büchi / parity routes) must give the same
realizability; its strategy, played with its memory, must satisfy the
pattern on every play of the explicit game, checked on the letters by this
module's own automaton and cycle search (networkx); its counterexample must
replay as real.  ``OTG_REFERENCE_SCALE`` multiplies the draws.
"""

from __future__ import annotations

import networkx as nx
import numpy as np
import pytest

from abstraction.exploration import VERTEX_PLANNER, explore_game
from abstraction.phases import PhaseTable
from cases import build_case
from cases.methods.explicit import explicit_rule_of
from cases.missions import build_mission, solve_mission
from cases.missions.solve import mission_phases
from solvers import GameGraph, solve_buchi, solve_cobuchi, solve_parity, solve_reachability, solve_safety
from tests.cases.tiny_cases import random_tiny_case
from tests.reference_scale import scaled

KINDS = ("static", "1", "2a", "2b", "3", "4")
PATTERNS = ("reach", "avoid", "sequence", "patrol", "respond", "respond-input", "persist", "finite", "until", "gr1",
            "persist-patrol", "persist-assume", "streett")


def _cell_box(world, cell: int) -> list[list[float]]:
    return world.grid.cell_box(int(cell)).tolist()


def _draw(rng: np.random.Generator, kind: str, schedule: str = "constant"):
    """A tiny scenario, two region cells a and b, an obstacle event box e, and a pattern."""
    for _ in range(30):
        drawn = random_tiny_case(rng, kind, schedule, max_x=3, max_y=3)
        if drawn is None:
            continue
        world, spec = drawn
        free = np.flatnonzero(~world.static_blocked)
        a, b = rng.choice(free, size=2, replace=True)
        e = int(rng.integers(0, world.grid.n_cells))
        # the event: an obstacle on one cell, or anywhere (half the draws: an assumption that can hold)
        event = _cell_box(world, e) if rng.random() < 0.5 else world.grid.bounds.tolist()
        return world, spec, {"a": _cell_box(world, a), "b": _cell_box(world, b)}, event
    return None


def _mission(world, pattern: str, regions, event_box):
    events = {"e": {"obstacle": event_box}}
    spec = {"reach": dict(reach=["a"]), "avoid": dict(avoid=["a"]), "sequence": dict(sequence=["a", "b"]),
            "patrol": dict(patrol=["a", "b"]), "respond": dict(respond=[{"when": "e", "visit": "a"}]),
            "respond-input": dict(inputs=["req"], respond=[{"when": "req", "visit": "a"}]),
            "persist": dict(persist=["a"]), "finite": dict(finite=["a"]), "until": dict(ltl="!b U a"),
            "gr1": dict(assume=["G F e"], patrol=["a"]), "persist-patrol": dict(persist=["a"], patrol=["b"]),
            "persist-assume": dict(assume=["G F e"], persist=["a"]),
            "streett": dict(assume=["G F e"], persist=["a"], patrol=["b"])}[pattern]
    return build_mission(world, regions=regions, events=events, **spec)


class _Letters:
    """The atoms of every explored planner vertex, computed here (regions and the obstacle event)."""

    def __init__(self, world, rule, explored, regions, event_box) -> None:
        grid = world.grid
        n = explored.n_vertices
        self.planner = explored.kind(np.arange(n)) == VERTEX_PLANNER
        cells = explored.cell(np.arange(n))
        occ = np.asarray(rule.occupancy(explored.words(np.arange(n))), dtype=bool)
        self.a = grid.blocked_by_boxes([np.array(regions["a"])])[cells] & self.planner
        self.b = grid.blocked_by_boxes([np.array(regions["b"])])[cells] & self.planner
        self.e = (occ & grid.blocked_by_boxes([np.array(event_box)])[None, :]).any(axis=1) & self.planner


def _product(explored, letters, delta, q0, with_input: bool, robot_inputs=None):
    """The reference product: nodes (v, q, b) at readings (b: the input), (v, q, -1) elsewhere, ("in", v, q)."""
    g = explored.game
    ids: dict = {}
    owner: list[int] = []
    src: list[int] = []
    dst: list[int] = []
    info: list = []

    def node(key, own):
        if key not in ids:
            ids[key] = len(owner)
            owner.append(own)
            info.append(key)
            todo.append(key)
        return ids[key]

    def arrive(w: int, q):
        if letters.planner[w]:
            if with_input:
                return [node(("in", w, q), 0 if robot_inputs is not None and robot_inputs[w] else 1)]
            return [node((w, delta(q, w, 0), 0), int(g.owner[w]))]
        return [node((w, q, -1), int(g.owner[w]))]

    todo: list = []
    first = arrive(explored.initial, q0)[0]
    while todo:
        key = todo.pop()
        me = ids[key]
        if key[0] == "in":
            _, w, q = key
            for bit in (0, 1):
                src.append(me)
                dst.append(node((w, delta(q, w, bit), bit), int(g.owner[w])))
            continue
        v, q, _ = key
        for w in g.successors(v).tolist():
            for t in arrive(int(w), q):
                src.append(me)
                dst.append(t)
    game = GameGraph.from_edges(np.array(owner), np.array(src, dtype=np.int64), np.array(dst, dtype=np.int64))
    return game, info, first


def reference_realizable(pattern: str, explored, L: _Letters, robot_inputs=None) -> bool:
    """The pattern's realizability from the start, by this module's own product and the plain solvers.

    ``robot_inputs`` (bool per explored vertex): the robot chooses the input there.
    """
    n = explored.n_vertices
    if pattern == "avoid":
        sol = solve_safety(explored.game, ~L.a)
        return bool(sol.winner[explored.initial] == 0)
    if pattern in ("persist", "finite"):
        rejecting = (L.planner & ~L.a) if pattern == "persist" else L.a
        return bool(solve_cobuchi(explored.game, rejecting).winner[explored.initial] == 0)
    if pattern == "gr1":
        priority = np.where(L.a, 2, np.where(L.e, 1, 0)).astype(np.int64)
        return bool(solve_parity(explored.game, priority).winner[explored.initial] == 0)
    if pattern == "persist-patrol":
        priority = np.where(L.planner & ~L.a, 3, np.where(L.b, 2, np.where(L.planner, 1, 0))).astype(np.int64)
        return bool(solve_parity(explored.game, priority).winner[explored.initial] == 0)
    with_input = pattern == "respond-input"
    if pattern == "reach":
        delta, q0 = (lambda q, w, bit: q or bool(L.a[w])), False
    elif pattern == "sequence":
        def delta(q, w, bit):
            if q == 0 and L.a[w]:
                q = 1
            if q == 1 and L.b[w]:
                q = 2
            return q
        q0 = 0
    elif pattern == "until":
        def delta(q, w, bit):
            if q != 0:
                return q
            return 1 if L.a[w] else (0 if not L.b[w] else 2)
        q0 = 0
    elif pattern == "streett":
        # G F e -> (G F b & F G a): c waits for e, then for a failure of a (the environment's round); q[1]: it ended
        def delta(q, w, bit):
            c = 1 if q[0] == 0 and L.e[w] else q[0]
            if c == 1 and not L.a[w]:
                return (0, True)
            return (c, False)
        q0 = (0, False)
    elif pattern in ("patrol", "persist-assume"):
        # patrol: round robin over a, b; persist-assume: over e, !a (the environment's generalized Buchi sets)
        sets = (L.a, L.b) if pattern == "patrol" else (L.e, L.planner & ~L.a)

        def delta(q, w, bit):
            j, _ = q
            hit = sets[j][w]
            if not hit:
                return (j, False)
            return (0, True) if j == 1 else (1, False)
        q0 = (0, False)
    else:  # respond: pending' = !visit & (pending | trigger)
        trigger = (lambda w, bit: bool(bit)) if with_input else (lambda w, bit: bool(L.e[w]))
        delta, q0 = (lambda q, w, bit: (not L.a[w]) and (q or trigger(w, bit))), False
    game, info, first = _product(explored, L, delta, q0, with_input, robot_inputs)
    reading = np.array([k[0] != "in" and k[2] >= 0 for k in info])
    q = [None if k[0] == "in" else k[1] for k in info]
    if pattern == "streett":  # 3 where the environment's round ends, 2 on b, 1 on e
        w_of = [k[0] for k in info]
        priority = np.array([0 if not r else (3 if qq[1] else (2 if L.b[w] else (1 if L.e[w] else 0)))
                             for r, qq, w in zip(reading, q, w_of)], dtype=np.int64)
        return bool(solve_parity(game, priority).winner[first] == 0)
    if pattern in ("reach", "sequence", "until"):
        done = {"reach": True, "sequence": 2, "until": 1}[pattern]
        target = reading & np.array([qq == done for qq in q])
        if pattern == "until":
            return bool(solve_buchi(game, target).winner[first] == 0)
        return bool(solve_reachability(game, target).winner[first] == 0)
    if pattern in ("patrol", "persist-assume"):
        accepting = reading & np.array([qq is not None and qq[1] for qq in q])
        if pattern == "persist-assume":  # the environment's Buchi game: the robot wins where it does not
            return bool(solve_buchi(game, accepting, player=1).winner[first] == 0)
    else:
        accepting = reading & np.array([qq is False for qq in q])
    del n
    return bool(solve_buchi(game, accepting).winner[first] == 0)


def _bounded_free_phases(period: int, keep: int, stay: int) -> PhaseTable:
    """The paper's periods of at most ``keep`` moves kept whole, every later one ended by the robot after 1 to
    ``stay`` moves (its choice): a robot weaker than the one of ``free_long_periods`` (no stay longer than
    ``stay``), written here from the definition."""
    lengths, length, i = [], period, 1
    while length <= keep:
        lengths.append(length)
        length *= i
        i += 1
    kept = lengths + [stay]
    n = sum(kept)
    offset = np.concatenate([[0], np.cumsum(kept)[:-1]]).astype(np.int64)
    phase_type = np.array([t for t, k in enumerate(kept) for _ in range(k)] + [-1], dtype=np.int64)
    phase_moves = np.array([j for k in kept for j in range(k)] + [-1], dtype=np.int64)
    ends = np.zeros(n + 1, dtype=bool)
    ends[offset + np.array(kept) - 1] = True
    next_phase = np.where(ends, -1, np.arange(n + 1) + 1)
    next_phase[n] = n
    may_end = np.zeros(n + 1, dtype=bool)
    may_end[offset[-1]: n] = True
    n_types = len(kept)
    return PhaseTable(lengths=tuple(lengths) + (length,), kept=tuple(kept), offset=offset, phase_type=phase_type,
                      phase_moves=phase_moves, next_phase=next_phase, ends_period=ends,
                      next_type=np.minimum(np.arange(n_types) + 1, n_types - 1), delay=np.zeros(n_types, np.int64),
                      settled=n, tail_merged=True, tail_change_time=None, cap=keep, may_end=may_end)


def enough_stay(world, spec, rule, keep: int) -> int:
    """Moves that every stay the solver's robot needs fits in, in this module's products: twice the vertices of
    one long period (cells, the monitor's at most 4 states, the input), times the covered path's growths (one per
    cell whose covering the game keeps)."""
    probe = explore_game(rule, world.grid, world.static_blocked, world.start_cell, None,
                         _bounded_free_phases(spec.period, keep, 1), max_states=10**7)
    cells = int((~world.static_blocked).sum())
    return 2 * cells * 4 * 2 * (int((probe.covered_index >= 0).sum()) + 1) + 2


def bounded_free_realizable(world, spec, rule, regions, event_box, pattern: str, keep: int, stay: int) -> bool:
    """The pattern against a robot that ends every period longer than ``keep`` after 1 to ``stay`` moves (its
    choice), and chooses the inputs inside such a period, by this module's product and plain solvers.

    Every play ends its periods, so nothing is contracted.  The robot here is
    weaker than the solver's (whose stays are unbounded) and stronger than the
    real one, for every ``stay``; with :func:`enough_stay`, as strong as the solver's.
    """
    phases = _bounded_free_phases(spec.period, keep, stay)
    explored = explore_game(rule, world.grid, world.static_blocked, world.start_cell, None, phases,
                            max_states=10**7)
    letters = _Letters(world, rule, explored, regions, event_box)
    free = np.zeros(explored.n_vertices, dtype=bool)
    planner = letters.planner
    free[planner] = phases.may_end[explored.phase(np.flatnonzero(planner))]
    return reference_realizable(pattern, explored, letters, robot_inputs=free)


def _bounded_wait_phases(period: int, cap: int, wait: int) -> PhaseTable:
    """The paper's periods of at most ``cap`` moves kept whole; in every longer one the robot makes ``cap``
    moves and then stands still for 1 to ``wait`` moves, as the environment chooses (written from the
    definition: the robot's moves in a waiting phase are only "stay")."""
    lengths, length, i = [], period, 1
    while length <= cap:
        lengths.append(length)
        length *= i
        i += 1
    kept = lengths + [cap + wait]
    n = sum(kept)
    offset = np.concatenate([[0], np.cumsum(kept)[:-1]]).astype(np.int64)
    phase_type = np.array([t for t, k in enumerate(kept) for _ in range(k)] + [-1], dtype=np.int64)
    phase_moves = np.array([j for k in kept for j in range(k)] + [-1], dtype=np.int64)
    ends = np.zeros(n + 1, dtype=bool)
    ends[offset + np.array(kept) - 1] = True
    next_phase = np.where(ends, -1, np.arange(n + 1) + 1)
    next_phase[n] = n
    waiting = np.zeros(n + 1, dtype=bool)
    waiting[offset[-1] + cap: n] = True
    may_end = waiting.copy()
    may_end[n - 1] = False  # the last move of the longest wait ends it anyway
    n_types = len(kept)
    return PhaseTable(lengths=tuple(lengths) + (length,), kept=tuple(kept), offset=offset, phase_type=phase_type,
                      phase_moves=phase_moves, next_phase=next_phase, ends_period=ends,
                      next_type=np.minimum(np.arange(n_types) + 1, n_types - 1), delay=np.zeros(n_types, np.int64),
                      settled=n, tail_merged=True, tail_change_time=None, cap=cap, may_end=may_end,
                      stay_only=waiting)


class _Owned:
    """An explored game seen with other owners (the reference's products read ``game`` and ``initial``)."""

    def __init__(self, explored, owner) -> None:
        g = explored.game
        self.game = GameGraph(owner=np.asarray(owner, dtype=np.int8), indptr=g.indptr, indices=g.indices)
        self.initial, self.n_vertices = explored.initial, explored.n_vertices


#: Moves every wait the solver's environment needs fits in, in this module's products: the robot stands still, so
#: a wait's vertices are the monitor's at most 4 states times the input; twice that, and one more each way.
ENOUGH_WAIT = 2 * 4 * 2 + 2


def bounded_wait_realizable(world, spec, rule, regions, event_box, pattern: str, cap: int, wait: int) -> bool:
    """The pattern for a robot that stands still after ``cap`` moves of every longer period, for 1 to ``wait``
    moves as the environment chooses (which chooses the inputs as always), by this module's product and plain
    solvers.  The environment here is weaker than the solver's (whose waits are unbounded) and stronger than the
    real one, for every ``wait``; with :data:`ENOUGH_WAIT`, as strong as the solver's."""
    phases = _bounded_wait_phases(spec.period, cap, wait)
    explored = explore_game(rule, world.grid, world.static_blocked, world.start_cell, None, phases,
                            max_states=10**7)
    letters = _Letters(world, rule, explored, regions, event_box)
    owner = explored.game.owner.copy()
    planner = np.flatnonzero(letters.planner)
    owner[planner[phases.stay_only[explored.phase(planner)]]] = 1  # the wait's length is the environment's
    return reference_realizable(pattern, _Owned(explored, owner), letters)


def strategy_satisfies(pattern: str, result, L: _Letters) -> bool:
    """Every play of the strategy (with its memory) satisfies the pattern, judged on the letters."""
    strategy = result.strategy
    product = strategy.product
    game = product.game
    graph = nx.DiGraph()
    # nodes: (product vertex, memory, own progress); own progress is this module's automaton on the letters
    def letter(pv):
        return int(product.vertex[pv])

    def progress(p, pv, bit):
        if pv < 2 or not product.reading[pv]:
            return p
        w = letter(pv)
        if pattern == "reach":
            return p or bool(L.a[w])
        if pattern == "sequence":
            if p == 0 and L.a[w]:
                p = 1
            if p == 1 and L.b[w]:
                p = 2
            return p
        if pattern == "until":
            return p if p != 0 else (1 if L.a[w] else (0 if not L.b[w] else 2))
        if pattern in ("respond", "respond-input"):
            trig = bool(bit) if pattern == "respond-input" else bool(L.e[w])
            return (not L.a[w]) and (p or trig)
        return p

    def input_bit(prev_pv, pv):
        if pattern != "respond-input":
            return 0
        return int(product.tag[prev_pv] == 1 and _bit_of(product, prev_pv, pv))

    first_p = {"reach": False, "sequence": 0, "until": 0}.get(pattern, False)
    init = product.initial
    start_nodes = []
    if product.reading[init]:
        start_nodes.append((init, strategy.initial_memory(init), progress(first_p, init, 0)))
    else:
        for w in game.successors(init).tolist():
            mem = strategy.initial_memory(int(w)) if w >= 2 else None
            start_nodes.append((int(w), mem, progress(first_p, int(w), _bit_of(product, init, int(w)))))
    todo = list(start_nodes)
    seen = set(todo)
    while todo:
        node = todo.pop()
        pv, mem, p = node
        graph.add_node(node)
        if pv < 2:
            if pv == 0:
                return False  # a guarantee failed
            continue
        if game.owner[pv] == 0:
            nxt = strategy.choose(pv, mem)
            if nxt < 0 or nxt not in set(game.successors(pv).tolist()):
                return False
            succ = [nxt]
            mem2 = strategy.update(pv, mem)
        else:
            succ = game.successors(pv).tolist()
            mem2 = mem
        for w in succ:
            w = int(w)
            m3 = strategy.arrive(w, mem2) if (w >= 2 and product.reading[w]) else mem2
            child = (w, m3, progress(p, w, input_bit(pv, w)))
            graph.add_edge(node, child)
            if child not in seen:
                seen.add(child)
                todo.append(child)

    def reading_node(node):
        return node[0] >= 2 and bool(product.reading[node[0]])

    def has_cycle(keep) -> bool:
        sub = graph.subgraph([v for v in graph.nodes if keep(v)])
        return any(len(c) > 1 or sub.has_edge(next(iter(c)), next(iter(c)))
                   for c in nx.strongly_connected_components(sub))

    if pattern == "avoid":
        return not any(reading_node(v) and L.a[letter(v[0])] for v in graph.nodes)
    if pattern in ("reach", "sequence", "until"):
        done = {"reach": True, "sequence": 2, "until": 1}[pattern]
        return not has_cycle(lambda v: v[2] != done)
    if pattern == "patrol":
        return not has_cycle(lambda v: not (reading_node(v) and L.a[letter(v[0])])) and \
            not has_cycle(lambda v: not (reading_node(v) and L.b[letter(v[0])]))
    if pattern in ("respond", "respond-input"):
        return not has_cycle(lambda v: v[2] is True)
    if pattern == "persist":
        return not any(reading_node(v) and not L.a[letter(v[0])] for c in _cycles(graph) for v in c)
    if pattern == "finite":
        return not any(reading_node(v) and L.a[letter(v[0])] for c in _cycles(graph) for v in c)
    if pattern == "persist-assume":  # no cycle meets both e and a failure of a
        for comp in _cycles(graph):
            if any(reading_node(v) and L.e[letter(v[0])] for v in comp) and \
                    any(reading_node(v) and not L.a[letter(v[0])] for v in comp):
                return False
        return True
    if pattern == "persist-patrol":
        return not any(reading_node(v) and not L.a[letter(v[0])] for c in _cycles(graph) for v in c) and \
            not has_cycle(lambda v: not (reading_node(v) and L.b[letter(v[0])]))
    if pattern == "streett":  # no cycle meets e and a failure of a, and none meets e but never b
        for comp in _cycles(graph):
            if any(reading_node(v) and L.e[letter(v[0])] for v in comp) and \
                    any(reading_node(v) and not L.a[letter(v[0])] for v in comp):
                return False
        no_b = graph.subgraph([v for v in graph.nodes if not (reading_node(v) and L.b[letter(v[0])])])
        for comp in nx.strongly_connected_components(no_b):
            cyclic = len(comp) > 1 or no_b.has_edge(next(iter(comp)), next(iter(comp)))
            if cyclic and any(reading_node(v) and L.e[letter(v[0])] for v in comp):
                return False
        return True
    if pattern == "gr1":
        no_a = graph.subgraph([v for v in graph.nodes if not (reading_node(v) and L.a[letter(v[0])])])
        for comp in nx.strongly_connected_components(no_a):
            cyclic = len(comp) > 1 or no_a.has_edge(next(iter(comp)), next(iter(comp)))
            if cyclic and any(reading_node(v) and L.e[letter(v[0])] for v in comp):
                return False
        return True
    raise AssertionError(pattern)


def _cycles(graph):
    """The nodes of every cyclic strongly connected component."""
    for comp in nx.strongly_connected_components(graph):
        if len(comp) > 1 or graph.has_edge(next(iter(comp)), next(iter(comp))):
            yield comp


def _bit_of(product, input_vertex: int, reading: int) -> int:
    """The input bit an input vertex chose to reach ``reading`` (the valuation whose reading is that state)."""
    if input_vertex < 2 or product.tag[input_vertex] != 1 or reading < 2:
        return 0
    compiled = product.compiled
    v = int(product.vertex[input_vertex])
    q = int(product.state[input_vertex])
    for bit in (0, 1):
        q_new, robot, env = compiled.read(np.array([q]), product.letters[[v]], np.array([bit]))
        if not robot[0] and not env[0] and int(q_new[0]) == int(product.state[reading]):
            return bit
    raise AssertionError("no input leads to that reading")


CASES = [(k, p, s) for k in KINDS for p in PATTERNS for s in range(scaled(7))]  # 504 draws by default


def _check(world, spec, regions, event_box, pattern, kind):
    model = build_case(world, spec)
    mission = _mission(world, pattern, regions, event_box)
    result = solve_mission(model, mission)
    rule = explicit_rule_of(model)
    phases, _ = mission_phases(rule, spec.schedule, spec.period)
    if result.realizable is None:  # only the paper's schedule may leave it open, and it says why
        assert spec.schedule == "paper" and "grow without bound" in result.reason, result.reason
        return
    if "standing still after its first" in result.reason:  # the environment's win with it frozen after k changes
        from abstraction.phases import build_phases, frozen_after
        from cases.methods.explicit import phase_cap

        k = int(result.reason.split("standing still after its first ")[1].split(" ")[0])
        frozen = frozen_after(build_phases(spec.period, "paper", phase_cap(model, rule)), k)
        explored = explore_game(rule, world.grid, world.static_blocked, world.start_cell, None, frozen,
                                max_states=10**7)
        assert not reference_realizable(pattern, explored, _Letters(world, rule, explored, regions, event_box))
        assert result.realizable is False and result.counterexample.real
        return
    if "ends every period longer than" in result.reason:  # the environment's win against a stronger robot
        keep = int(result.reason.split("ends every period longer than ")[1].split(" ")[0].replace(",", ""))
        assert result.realizable is False and result.counterexample.real and result.counterexample.shortened
        assert not bounded_free_realizable(world, spec, rule, regions, event_box, pattern, keep, 8)
        return
    if "for as long as the environment chooses" in result.reason:  # a robot that waits: its win, checked and played
        cap = int(result.reason.split("making the first ")[1].split(" ")[0].replace(",", ""))
        assert result.realizable is True and spec.schedule == "paper"
        assert bounded_wait_realizable(world, spec, rule, regions, event_box, pattern, cap, 8)
        from otg_games.missions import run_mission

        for env in ("random", "adversary"):
            trace = run_mission(world, spec, result=result, max_steps=300, environment=env, seed=1)
            assert trace.mission["violations"] == [] and trace.outcome.value in ("step_limit", "reached")
        return
    if "restricted" in result.reason:  # the paper's schedule, unsettled: a restricted robot's win, played
        from otg_games.missions import run_mission

        assert result.realizable is True and spec.schedule == "paper"
        for env in ("random", "adversary"):
            trace = run_mission(world, spec, result=result, max_steps=300, environment=env, seed=1)
            assert trace.mission["violations"] == [] and trace.outcome.value in ("step_limit", "reached")
        return
    explored = explore_game(rule, world.grid, world.static_blocked, world.start_cell, None, phases,
                            max_states=10**7)
    letters = _Letters(world, rule, explored, regions, event_box)
    expected = reference_realizable(pattern, explored, letters)
    assert result.realizable == expected, (pattern, kind, result.reason)
    if expected:
        assert strategy_satisfies(pattern, result, letters), (pattern, kind)
    else:
        assert result.counterexample is not None and result.counterexample.real


@pytest.mark.parametrize("kind,pattern,seed", CASES)
def test_mission_matches_the_reference(kind, pattern, seed):
    rng = np.random.default_rng([KINDS.index(kind), PATTERNS.index(pattern), seed, 25])
    drawn = _draw(rng, kind)
    if drawn is None:
        pytest.skip("no tiny world drawn")
    _check(*drawn, pattern, kind)


SETTLING = ("static", "1", "2b", "3")
PAPER_CASES = [(k, p, s) for k in SETTLING for p in PATTERNS for s in range(scaled(2))]  # 96 draws by default
# and the kinds that never settle: the waiting robot's wins, the frozen and the stronger robot's losses
PAPER_CASES += [(k, p, s) for k in ("2a", "4") for p in PATTERNS for s in range(scaled(1))]


@pytest.mark.parametrize("kind,pattern,seed", PAPER_CASES)
def test_mission_matches_the_reference_under_the_papers_schedule(kind, pattern, seed):
    """Kinds whose environment settles: the paper's growing periods kept whole up to the last change."""
    rng = np.random.default_rng([KINDS.index(kind), PATTERNS.index(pattern), seed, 26])
    drawn = _draw(rng, kind, "paper")
    if drawn is None:
        pytest.skip("no tiny world drawn")
    _check(*drawn, pattern, kind)


FREE_CASES = [(k, p, s) for k in KINDS for p in PATTERNS for s in range(scaled(1))]


@pytest.mark.parametrize("kind,pattern,seed", FREE_CASES)
def test_the_stronger_robots_game_matches_a_bounded_reference(kind, pattern, seed):
    """The environment wins against a robot that ends every long period when it chooses (the game whose endless
    stays are contracted) iff it wins against one whose stays are bounded by enough moves, solved plainly here."""
    from cases.methods.explicit import phase_cap
    from cases.missions.compile import compile_mission
    from cases.missions.long_periods import stronger_robot

    rng = np.random.default_rng([KINDS.index(kind), PATTERNS.index(pattern), seed, 27])
    drawn = _draw(rng, kind, "paper")
    if drawn is None:
        pytest.skip("no tiny world drawn")
    world, spec, regions, event_box = drawn
    model = build_case(world, spec)
    rule = explicit_rule_of(model)
    keep = min(phase_cap(model, rule), 4)
    compiled = compile_mission(_mission(world, pattern, regions, event_box))
    claimed = stronger_robot(model, rule, compiled, keep, 10**7, None, True, "test")
    if not isinstance(claimed, str):
        # the environment beats the stronger robot, so it beats every bounded one (checked with stays of 100)
        assert claimed.realizable is False and claimed.counterexample.real and claimed.counterexample.shortened
        assert not bounded_free_realizable(world, spec, rule, regions, event_box, pattern, keep, 100)
    else:  # the stronger robot wins, so with long enough stays the bounded one does
        assert bounded_free_realizable(world, spec, rule, regions, event_box, pattern, keep,
                                       enough_stay(world, spec, rule, keep)), (kind, pattern, seed, claimed)


@pytest.mark.parametrize("kind,pattern,seed", FREE_CASES)
def test_the_waiting_robots_game_matches_a_bounded_reference(kind, pattern, seed):
    """The robot wins standing still after its kept moves for as long as the environment chooses (the game whose
    endless waits are contracted) iff it wins when the waits are bounded by enough moves, solved plainly here."""
    from cases.methods.explicit import phase_cap
    from cases.missions.compile import compile_mission
    from cases.missions.long_periods import waiting_robot

    rng = np.random.default_rng([KINDS.index(kind), PATTERNS.index(pattern), seed, 28])
    drawn = _draw(rng, kind, "paper")
    if drawn is None:
        pytest.skip("no tiny world drawn")
    world, spec, regions, event_box = drawn
    model = build_case(world, spec)
    rule = explicit_rule_of(model)
    cap = min(phase_cap(model, rule), 3)
    compiled = compile_mission(_mission(world, pattern, regions, event_box))
    claimed = waiting_robot(model, rule, compiled, cap, 10**7, None, "test")
    expected = bounded_wait_realizable(world, spec, rule, regions, event_box, pattern, cap, ENOUGH_WAIT)
    assert (not isinstance(claimed, str)) == expected, (kind, pattern, seed, claimed)

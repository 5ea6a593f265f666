"""A deliberately naive, independent solver of the real case game on tiny worlds (sets, dicts, loops).

It knows the simulator's rules from DESIGN.md, not from the toolkit's
game code: every environment move is enumerated from the rule itself,

* appearing cases: the candidates (the region, or X off the covered path for
  case 3; never the start, the goal, a static cell, the robot's cell or,
  accumulating, a cell already there) and every set of exactly
  ``min(count, candidates)`` of them (capped by ``max_total``);
* movers: box corners on a fine lattice (a quarter of h), every corner
  within the step (or staying) whose box keeps off the static cells, the
  goal and the covered path, the robot's cell included;

and the value is the least fixed point of the minimax equations (Bellman
iteration from infinity) over the states reachable from the start.
Under the paper's schedule the periods are unrolled move by move until one
is longer than any walk; from there the robot reaches the goal within that
period (its distance in the occupancy then) or never (the environment can
always repeat itself: the placement again, the movers still).
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from abstraction import neighbour_table
from cases import build_case

INF = math.inf
FINE = 0.05  # the movers' corner lattice (h / 4: every corner class of the tiny worlds' geometry)
MAX_JOINT_MOVES = 50_000  # joint mover moves of one change, and held in all, before the reference gives up
MAX_HELD_MOVES = 3_000_000


def _moves(world, blocked_cells: frozenset) -> dict[int, list[int]]:
    blocked = world.static_blocked.copy()
    blocked[list(blocked_cells)] = True
    table = neighbour_table(world.grid, blocked)
    return {c: [int(v) for v in table[c] if v >= 0] for c in np.flatnonzero(~blocked).tolist()}


class _Placements:
    """The appearing cases' rule, from DESIGN.md."""

    def __init__(self, model):
        world, spec, kind = model.world, model.spec, model.kind
        self.kind, self.count = kind, spec.count
        self.cap = spec.max_total if kind in ("2b", "3") else None
        protected = set(np.flatnonzero(world.static_blocked).tolist()) | {world.start_cell, world.goal_cell}
        if kind == "3":
            area = set(range(world.grid.n_cells))
        elif kind == "static":
            area = set()
        else:
            area = set(np.flatnonzero(world.grid.blocked_by_boxes([spec.region], rule="overlap")).tolist())
        self.pool = sorted(area - protected)
        self.reads_covered = kind == "3"
        self.relevant = frozenset(range(world.grid.n_cells)) if self.reads_covered else frozenset()

    def initial(self):
        return (frozenset(), False)  # the cells, and (case 1) whether its one change happened

    def blocked(self, env):
        return env[0]

    def settled(self, env):
        cells, changed = env
        if self.kind == "static" or not self.pool or self.count == 0:
            return True
        if self.kind == "1":
            return changed
        if self.cap is not None:
            return len(cells) >= min(self.cap, len(self.pool))
        return False

    def changes(self, env, agent, covered):
        cells, changed = env
        if self.settled(env):
            return [env]
        keep = cells if self.cap is not None else frozenset()
        cand = [c for c in self.pool if c != agent and c not in keep and not (self.reads_covered and c in covered)]
        size = min(self.count, len(cand))
        if self.cap is not None:
            size = min(size, max(0, self.cap - len(keep)))
        return [(keep | frozenset(new), True) for new in itertools.combinations(cand, size)]


class _Movers:
    """Case 4's rule, from DESIGN.md, on a fine lattice of box corners."""

    def __init__(self, model):
        world = model.world
        self.grid = world.grid
        self.banned = set(np.flatnonzero(world.static_blocked).tolist()) | {world.goal_cell}
        self.movers = []
        for m in model.spec.movers:
            size = m.box[:, 1] - m.box[:, 0]
            axes = [np.round(np.arange(m.region[d, 0], m.region[d, 1] - size[d] + 1e-9, FINE), 9)
                    for d in range(world.ndim)]
            corners = [tuple(float(x) for x in c) for c in itertools.product(*axes)]
            cells = {c: frozenset(np.flatnonzero(self.grid.blocked_by_boxes(
                [np.stack([np.array(c), np.array(c) + size], axis=1)])).tolist()) for c in corners}
            start = tuple(float(x) for x in np.round(m.box[:, 0], 9))
            if start not in cells:
                cells[start] = frozenset(np.flatnonzero(self.grid.blocked_by_boxes([m.box])).tolist())
            step = np.asarray(m.step) + 1e-9
            # every other corner within the step whose box keeps off the static cells and the goal (fixed once)
            near = {c: [o for o in cells if o != c and not cells[o] & self.banned
                        and all(abs(a - b) <= s for a, b, s in zip(o, c, step))] for c in cells}
            self.movers.append((cells, step, start, near))
        # the covered path matters only where some mover's box could be
        self.relevant = frozenset().union(*(taken for cells, _, _, _ in self.movers for taken in cells.values()))
        self._changes: dict = {}
        self._held = 0

    def initial(self):
        return tuple(start for _, _, start, _ in self.movers)

    def blocked(self, env):
        out: set[int] = set()
        for (cells, _, _, _), corner in zip(self.movers, env):
            out |= cells[corner]
        return frozenset(out)

    def settled(self, env):
        return all(not (step > 1e-6).any() for _, step, _, _ in self.movers)

    def changes(self, env, agent, covered):
        key = (env, agent, covered & self.relevant)
        if key not in self._changes:
            options = []
            for (cells, _, _, near), corner in zip(self.movers, env):
                options.append([corner] + [c for c in near[corner] if agent not in cells[c] and not cells[c] & covered])
            n_joint = math.prod(len(o) for o in options)
            self._held += n_joint
            if n_joint > MAX_JOINT_MOVES or self._held > MAX_HELD_MOVES:  # three movers on a fine lattice
                raise RuntimeError("the reference game is too large")
            self._changes[key] = [tuple(choice) for choice in itertools.product(*options)]
        return self._changes[key]


def _rule(model):
    return _Movers(model) if model.kind == "4" else _Placements(model)


def _periods(spec, longest: int) -> list[int]:
    """The periods until one is longer than ``longest`` moves (the paper's schedule), or the one period."""
    if spec.schedule == "constant":
        return [spec.period]
    out, length, i = [], spec.period, 1
    while True:
        out.append(length)
        if length > longest:
            return out
        length *= i
        i += 1


def _distance(world, blocked, cell) -> float:
    """Moves from ``cell`` to the goal with ``blocked`` still (BFS over the neighbour lists)."""
    moves = _moves(world, blocked)
    if cell not in moves:
        return INF
    frontier, seen, d = [cell], {cell}, 0
    while frontier:
        if world.goal_cell in frontier:
            return d
        nxt = []
        for c in frontier:
            for v in moves[c]:
                if v not in seen:
                    seen.add(v)
                    nxt.append(v)
        frontier, d = nxt, d + 1
    return INF


def reference_value(world, spec, *, max_states: int = 300_000) -> float:
    """The real minimax number of agent moves from the start (``inf``: not winnable).

    Raises RuntimeError past ``max_states`` states (the world is not tiny enough).
    """
    model = build_case(world, spec)
    rule = _rule(model)
    relevant = set(rule.relevant)
    moves_of: dict = {}

    def moves(env):
        key = rule.blocked(env)
        if key not in moves_of:
            moves_of[key] = _moves(world, key)
        return moves_of[key]

    if world.start_cell == world.goal_cell:
        return 0
    start_cov = frozenset({world.start_cell}) & frozenset(relevant)
    if spec.schedule == "constant":
        return _stationary(world, spec, rule, moves, start_cov, relevant, max_states)
    n_free = int((~world.static_blocked).sum())  # every shortest path is shorter than this
    return _unrolled(world, rule, moves, start_cov, relevant, _periods(spec, n_free), max_states)


def _stationary(world, spec, rule, moves, start_cov, relevant, max_states):
    """Constant period: states (phase, cell, env, covered); Bellman iteration to the least fixed point."""
    goal, T = world.goal_cell, spec.period
    init = (0, world.start_cell, rule.initial(), start_cov)
    succ: dict = {}
    todo = [init]
    seen = {init}
    edges = 0
    while todo:
        state = todo.pop()
        c, cell, env, cov = state
        settled = rule.settled(env)
        options = []
        for nxt in moves(env)[cell]:
            if nxt == goal:
                options.append(None)  # the game ends on the goal
                continue
            ncov = cov if settled else cov | ({nxt} & relevant)
            if settled:
                kids = [(0, nxt, env, ncov)]
            elif c + 1 < T:
                kids = [(c + 1, nxt, env, ncov)]
            else:
                kids = [(0, nxt, e, ncov) for e in rule.changes(env, nxt, ncov | {nxt})]
            options.append(kids)
            edges += len(kids)
            for k in kids:
                if k not in seen:
                    seen.add(k)
                    todo.append(k)
            if edges > 4 * max_states:
                raise RuntimeError("the reference game is too large")
        succ[state] = options
        if len(seen) > max_states:
            raise RuntimeError("the reference game is too large")
    value = {s: INF for s in succ}
    changed = True
    while changed:
        changed = False
        for s, options in succ.items():
            best = INF
            for kids in options:
                worst = 0 if kids is None else max(value[k] for k in kids)
                best = min(best, 1 + worst)
            if best < value[s]:
                value[s], changed = best, True
    return value[init]


def _unrolled(world, rule, moves, start_cov, relevant, periods, max_states):
    """The paper's schedule: the periods before the first long one unrolled move by move (backward in time)."""
    goal = world.goal_cell
    times, t = set(), 0
    for length in periods[:-1]:
        t += length
        times.add(t)
    horizon = t  # the start of the long period: from there, the distance or never
    layers = [{(world.start_cell, rule.initial(), start_cov)}]
    for step in range(horizon):
        nxt = set()
        for cell, env, cov in layers[-1]:
            if cell == goal:
                continue
            for v in moves(env)[cell]:
                if v == goal:
                    continue
                ncov = cov | ({v} & relevant)
                if step + 1 in times:
                    nxt.update((v, e, ncov) for e in rule.changes(env, v, ncov | {v}))
                else:
                    nxt.add((v, env, ncov))
                if len(nxt) > max_states:
                    raise RuntimeError("the reference game is too large")
        layers.append(nxt)
        if sum(len(layer) for layer in layers) > max_states:
            raise RuntimeError("the reference game is too large")
    value = {s: _distance(world, rule.blocked(s[1]), s[0]) for s in layers[horizon]}
    for step in range(horizon - 1, -1, -1):
        now = {}
        for cell, env, cov in layers[step]:
            best = INF
            for v in moves(env)[cell]:
                if v == goal:
                    best = 1
                    break
                ncov = cov | ({v} & relevant)
                if step + 1 in times:
                    worst = max(value[(v, e, ncov)] for e in rule.changes(env, v, ncov | {v}))
                else:
                    worst = value[(v, env, ncov)]
                best = min(best, 1 + worst)
            now[(cell, env, cov)] = best
        value = now
    return value[(world.start_cell, rule.initial(), start_cov)]

"""The random model by rounds: exact probabilities under any schedule of periods (the paper's T <- T * i).

Under a schedule the i-th period has its own length L_i (the paper's:
L_1 = T, L_{i+1} = L_i * i, changes after steps 1, 2, 4, 10, 34, ... for
T = 1), so a Markov model over (cell, state, position in the period) would
need every position of the longest period.  Between two changes the world
is static, so a whole period is one step here:

* the wavefront (the paper's planner) plans at the period's start and
  follows the descent of that occupancy: it reaches the goal within the
  period when its label is at most L_i, else it stands, at the change, on
  the cell L_i descent moves on; with no path it waits in place, and gives
  up after ``max_wait`` periods in a row without one, as the loop does
  (:func:`otg_games.loop.run_on_the_go`; the count is part of the state);
* the best planner may stand, at the change, on any cell within L_i moves
  of its own under that occupancy (staying is a move), and reaches the
  goal when it is within L_i; it picks the cell of the best next round.

The change then draws the next state with the kind's own probabilities
(:meth:`cases.CaseKind.change_probabilities`, the rule the simulator
samples), and a round's value is the expectation of the next round's:
backward induction, exact.  The rounds end in one of two ways:

* ``horizon`` N: every round's moves are known in advance (waits are
  moves), so the round in which move N falls is the last;
* eventually: once a period is at least the free cells less one, a robot
  with a path reaches the goal within it.  After that an accumulating kind
  (2b) never reopens a cut: a blocked robot has probability 0.  A fresh
  draw (2a) gives the waiting robot at cell c a path with probability q(c)
  each period: the wavefront's value is 1 - (1 - q(c))^(waits left) (with
  no bound on waiting: 1 when q(c) > 0).  The best planner may also walk
  within its component first: its value is 1 when some cell of the
  component has q > 0 (it waits there until a draw opens the way), and
  where none has, it lies in [0, 1] and is reported as those bounds.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from abstraction import EnvModel, GameTooLargeError, UnsupportedParameterError, flat_offsets
from cases import CaseModel, World
from cases.spec import next_period
from otg_games.probability.wavefront_tables import descent_tables

__all__ = ["RoundsResult", "round_lengths", "rounds_probability", "rounds_bytes"]


@dataclass(frozen=True)
class RoundsResult:
    """The probability by rounds and what it took."""

    lower: float
    upper: float
    rounds: int
    states: int   # (environment state, free cell) pairs
    value: float = float("nan")  # the computed value (the bounds add the rounding's slack)


def round_lengths(period: int, schedule: str, n_free: int, horizon: int | None) -> list[int]:
    """The periods the rounds need: up to the one in which move ``horizon`` falls, or eventually up to the
    first as long as any path can be (``n_free - 1``).

    Parameters
    ----------
    period : int
        The first T.
    schedule : {"constant", "paper"}
        Constant T, or the paper's T <- T * i.
    n_free : int
        Free cells of the world.
    horizon : int, optional
        Within this many robot moves (default: eventually).

    Returns
    -------
    list of int

    Raises
    ------
    UnsupportedParameterError
        Eventually, under a schedule whose periods never grow that long (a
        constant period: the MDP route answers it).

    Examples
    --------
    >>> round_lengths(1, "paper", 50, None)                # 1, 1, 2, 6, 24 moves, then 120 >= 49
    [1, 1, 2, 6, 24, 120]
    >>> round_lengths(2, "constant", 50, 7)                 # moves 1-2, 3-4, 5-6, 7-8
    [2, 2, 2, 2]
    """
    lengths, done, i = [int(period)], int(period), 1
    while True:
        if horizon is not None and done >= horizon:
            return lengths
        if horizon is None and lengths[-1] >= n_free - 1:
            return lengths
        nxt = next_period(lengths[-1], i, schedule)
        if horizon is None and schedule == "constant":
            raise UnsupportedParameterError(
                f"schedule = {schedule!r} never gives a period of {n_free - 1} moves (the longest path), so the "
                "rounds have no end; a constant period is the MDP's")
        lengths.append(int(nxt))
        done += int(nxt)
        i += 1


def rounds_bytes(n_states: int, n_free: int, n_moves: int, planner: str, max_wait: int | None,
                 memoryless: bool, pairs: int) -> int:
    """An upper bound on the peak memory of :func:`rounds_probability` (before anything is allocated).

    Parameters
    ----------
    n_states, n_free, n_moves : int
        Environment states, free cells, moves (stay included).
    planner : {"optimal", "wavefront"}
        The best planner, or the paper's wavefront.
    max_wait : int, optional
        Periods the wavefront waits while blocked (None: for ever).
    memoryless : bool
        Fresh draws (one distribution per cell) rather than one per state.
    pairs : int
        (state, successor) pairs of an accumulating kind.

    Returns
    -------
    int
    """
    cells = n_states * n_free
    layers = 2 * (1 if max_wait is None or planner == "optimal" else max_wait + 1)
    values = 8 * cells * (layers + (4 if planner == "optimal" else 2))  # the rounds' values, lower and upper
    tables = cells * (4 + 8 + n_moves)                                  # dist, moves, legal moves
    draws = 8 * (cells if memoryless else pairs * n_free) * 3          # the draws and one product per round
    return int(1.25 * (values + tables + draws)) + 400 * 2**20         # + the batched BFS's chunks


def rounds_probability(world: World, model: CaseModel, env: EnvModel, *, planner: str, horizon: int | None,
                       max_wait: int | None, max_bytes: int) -> RoundsResult:
    """The probability of reaching the goal from the start, by rounds (see the module docstring).

    Parameters
    ----------
    world : World
        The world (grid, static obstacles, start, goal).
    model : CaseModel
        An appearing kind with a finite Markov model (2a: fresh draws; 2b:
        accumulating), one component.
    env : EnvModel
        Its game face.
    planner : {"optimal", "wavefront"}
        The best planner, or the paper's wavefront.
    horizon : int, optional
        Within this many moves; default eventually.
    max_wait : int, optional
        The wavefront's bound on waiting (None: for ever).
    max_bytes : int
        Memory ceiling, checked before anything is allocated.

    Returns
    -------
    RoundsResult

    Raises
    ------
    UnsupportedParameterError
        For a kind whose draws are neither fresh nor accumulating, or a
        schedule whose rounds never end.
    GameTooLargeError
        Over ``max_bytes``.
    """
    spec, rules = model.spec, model.rules
    comp = env.components[0]
    if len(env.components) != 1 or not (comp.memoryless or getattr(rules, "accumulates", False)):
        raise UnsupportedParameterError(f"{rules.title}: the rounds need one component with fresh or "
                                        "accumulating draws")
    grid, goal, start = world.grid, world.goal_cell, world.start_cell
    cells = np.flatnonzero(~world.static_blocked)
    n_free, n_states = cells.shape[0], env.n_states
    lengths = round_lengths(spec.period, spec.schedule, n_free, horizon)
    pairs = 0 if comp.memoryless else int(comp.succ_indices.shape[0])
    need = rounds_bytes(n_states, n_free, flat_offsets(grid).shape[0], planner, max_wait, comp.memoryless, pairs)
    if need > max_bytes:
        raise GameTooLargeError(
            f"the rounds would need about {need / 1024**3:.2f} GiB ({n_states:,} environment states x {n_free:,} "
            f"free cells), over the ceiling of {max_bytes / 1024**3:.2f} GiB; raise --max-gib, or reduce the model")
    if start == goal:
        return RoundsResult(1.0, 1.0, 0, n_states * n_free, value=1.0)
    index = np.full(grid.n_cells, -1, dtype=np.int64)
    index[cells] = np.arange(n_free)
    dist = np.empty((n_states, n_free), dtype=np.int32)
    nxt = np.empty((n_states, n_free), dtype=np.int32)
    legal = (np.empty((flat_offsets(grid).shape[0] - 1, n_states, grid.n_cells), dtype=bool)
             if planner == "optimal" else None)
    for states, d, move, lg in descent_tables(world, env, cells):
        dist[states], nxt[states] = d, index[move]
        if legal is not None:
            legal[:, states] = lg
    draw = _Draws(model, env, cells)
    occupied = comp.occupancy[:, cells]
    ball = None if legal is None else _Ball(legal, flat_offsets(grid)[1:], cells)
    tail = horizon is None
    if planner == "wavefront":
        lo = hi = _wavefront_rounds(lengths, dist, nxt, draw, occupied, horizon, max_wait, tail,
                                    bool(getattr(rules, "accumulates", False)))
    else:
        lo, hi = _optimal_rounds(lengths, dist, ball, draw, occupied, horizon, tail,
                                 bool(getattr(rules, "accumulates", False)))
    s0, c0 = int(env.encode([list(env.initial)])[0]), int(index[start])
    # rounding: each round's sums of at most S products err by a few S units of the last place, and the
    # maxima and choices do not add to it (they are 1-Lipschitz)
    slack = len(lengths) * (3 * n_states + 10) * 1.2e-16
    value_lo, value_hi = float(lo[s0, c0]), float(hi[s0, c0])
    return RoundsResult(min(1.0, max(0.0, value_lo - slack)), min(1.0, max(0.0, value_hi + slack)), len(lengths),
                        n_states * n_free, value=min(1.0, max(0.0, (value_lo + value_hi) / 2)))


class _Draws:
    """E[value of the next round | the change happens with the robot on c, in state s] for value arrays (S, F)."""

    def __init__(self, model: CaseModel, env: EnvModel, cells: np.ndarray) -> None:
        comp = env.components[0]
        rules = model.rules
        n_states, n_free = env.n_states, cells.shape[0]
        occupied = comp.occupancy[:, cells]
        self.memoryless = comp.memoryless
        if comp.memoryless:  # one draw per robot cell, whatever the old state
            new = np.repeat(np.arange(n_states), n_free)
            agent = np.tile(cells, n_states)
            p = rules.change_probabilities(model, env, agent, np.zeros_like(new), new).reshape(n_states, n_free)
            self.p = np.where(occupied, 0.0, p)
            total = self.p.sum(axis=0)
        else:  # one draw per (old state, robot cell): the successor pairs, each with a row over the cells
            src = np.repeat(np.arange(n_states), np.diff(comp.succ_indptr))
            dst = comp.succ_indices.astype(np.int64)
            agent = np.tile(cells, src.shape[0])
            p = rules.change_probabilities(model, env, agent, np.repeat(src, n_free), np.repeat(dst, n_free))
            self.p = np.where(occupied[dst], 0.0, p.reshape(src.shape[0], n_free))
            self.dst, self.starts = dst, comp.succ_indptr[:-1]
            self.has = np.diff(comp.succ_indptr) > 0
            total = np.zeros((n_states, n_free))
            total[self.has] = np.add.reduceat(self.p, self.starts[self.has], axis=0)
            total = np.where(occupied, 1.0, total)  # a robot never stands on an obstacle
        if not np.allclose(total, 1.0):
            raise AssertionError("internal: the change probabilities of a robot cell do not sum to 1")

    def expect(self, values: np.ndarray) -> np.ndarray:
        """float[S, F] (or [1, F] for fresh draws): the expected value after the change.

        As 1 - E[1 - value] (the probabilities sum to 1): a value of 1
        everywhere stays exactly 1, and rounding is relative to what is
        missing from 1.
        """
        if self.memoryless:
            return 1.0 - (self.p * (1.0 - values)).sum(axis=0)[None, :]
        out = np.ones(values.shape)
        out[self.has] -= np.add.reduceat(self.p * (1.0 - values[self.dst]), self.starts[self.has], axis=0)
        return out


def _backwards(lengths: list[int], horizon: int | None, tail: bool):
    """The rounds to compute, last first (the tail's own round is closed already): (length, budget, last).

    ``budget``: the moves of the round that may still reach the goal;
    ``last``: no round after it counts (the horizon ends in it).
    """
    before = np.concatenate([[0], np.cumsum(lengths)[:-1]]).astype(np.int64)
    for k in range(len(lengths) - 1 - int(tail), -1, -1):
        length = lengths[k]
        if horizon is None:
            yield length, length, False
        else:
            yield length, min(length, horizon - int(before[k])), bool(before[k] + length >= horizon)


def _wavefront_rounds(lengths, dist, nxt, draw: _Draws, occupied, horizon, max_wait, tail: bool,
                      accumulates: bool) -> np.ndarray:
    """The wavefront's values at the first round's start, float[S, F] (waits 0)."""
    counts = 1 if max_wait is None else max_wait + 1   # waits so far: 0 .. max_wait
    has_path = dist >= 0
    values = np.zeros((counts,) + dist.shape)
    if tail:  # the last round is long enough for every path: the module docstring's closed forms
        if accumulates:
            values[:] = has_path
        else:
            q = draw.expect(has_path.astype(float))  # [1, F]: a path after the next fresh draw
            for w in range(counts):
                tries = np.inf if max_wait is None else max_wait - w
                blocked_value = (q > 0).astype(float) if max_wait is None else 1.0 - (1.0 - q) ** tries
                values[w] = np.where(has_path, 1.0, np.broadcast_to(blocked_value, dist.shape))
    rows = np.arange(dist.shape[0])[:, None]
    for length, budget, last in _backwards(lengths, horizon, tail):
        reach = has_path & (dist <= budget)
        # after the change: [1, F] for fresh draws (the same for every old state), else [S, F]
        after = [np.zeros((1, dist.shape[1])) if last else draw.expect(v) for v in values]
        at = _power(nxt, length)  # the cell L descent moves on
        moved = after[0][0, at] if after[0].shape[0] == 1 else after[0][rows, at]
        new = np.empty_like(values)
        for w in range(counts):
            if max_wait is None:
                waiting = after[0]
            else:
                waiting = after[w + 1] if w < max_wait else 0.0
            new[w] = np.where(reach, 1.0, np.where(has_path, moved, waiting))
        new[:, occupied] = 0.0
        values = new
    return values[0]


def _optimal_rounds(lengths, dist, ball: "_Ball", draw: _Draws, occupied, horizon, tail: bool,
                    accumulates: bool) -> tuple[np.ndarray, np.ndarray]:
    """The best planner's lower and upper values at the first round's start, float[S, F] each."""
    has_path = dist >= 0
    if tail:
        if accumulates:
            lo = hi = has_path.astype(float)
        else:  # 1 where some cell of the component has a positive chance of a path after a draw
            q = np.broadcast_to(draw.expect(has_path.astype(float)), dist.shape)
            lo = np.maximum(has_path, ball.max((q > 0).astype(float), None))
            hi = np.ones(dist.shape)
            if (lo[~occupied] == 1.0).all():  # the usual case: exact, one array from here on
                hi = lo
    else:
        lo = hi = np.zeros(dist.shape)
    for length, budget, last in _backwards(lengths, horizon, tail):
        reach = has_path & (dist <= budget)
        out = []
        for v in (lo, hi) if hi is not lo else (lo,):
            nxt_values = np.zeros(dist.shape) if last else ball.max(np.broadcast_to(draw.expect(v), dist.shape),
                                                                     length)
            out.append(np.where(occupied, 0.0, np.where(reach, 1.0, nxt_values)))
        lo, hi = (out[0], out[0]) if len(out) == 1 else (out[0], out[1])
    return lo, hi


class _Ball:
    """The largest value within a number of moves of every cell, under every state (the best planner's reach)."""

    def __init__(self, legal: np.ndarray, offsets: np.ndarray, cells: np.ndarray) -> None:
        self.legal, self.offsets, self.cells = legal, [int(o) for o in offsets], cells

    def max(self, values: np.ndarray, radius: int | None) -> np.ndarray:
        """float[S, F] from float[S, F]: within ``radius`` moves (None: the whole component).

        On images of the whole grid, one shifted slice per move (a cell takes
        its neighbour's value where the move to it is legal), in place.
        """
        best = np.full((values.shape[0], self.legal.shape[2]), -1.0)
        best[:, self.cells] = values
        steps = 0
        while radius is None or steps < radius:
            grown = best.copy()
            for m, off in enumerate(self.offsets):
                if off == 0:  # along an axis one cell long: never legal
                    continue
                if off > 0:
                    np.maximum(grown[:, :-off], best[:, off:], out=grown[:, :-off], where=self.legal[m][:, :-off])
                else:
                    np.maximum(grown[:, -off:], best[:, :off], out=grown[:, -off:], where=self.legal[m][:, -off:])
            steps += 1
            if np.array_equal(grown, best):
                break
            best = grown
        return best[:, self.cells]


def _power(nxt: np.ndarray, times: int) -> np.ndarray:
    """int[S, F]: the cell after ``times`` applications of each state's move map (binary powers)."""
    out = np.broadcast_to(np.arange(nxt.shape[1], dtype=nxt.dtype), nxt.shape).copy()
    base = nxt
    while times:
        if times & 1:
            out = np.take_along_axis(base, out, axis=1)
        times >>= 1
        if times:
            base = np.take_along_axis(base, base, axis=1)
    return out

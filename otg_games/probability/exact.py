"""Exact probabilities of reaching the goal where the random model is a finite MDP.

The product game of a case (``abstraction.build_product_game``) has the
planner's vertices, where the robot chooses its move, and the
environment's, where the simulator draws the next change.  Weighting each
environment edge with the case kind's own random rule
(:meth:`cases.CaseKind.change_probabilities`: the uniform draw
:meth:`~cases.AppearingKind.step` samples, not a second copy) makes it a
Markov decision process; :func:`solvers.reach_probability` then gives

* ``planner="optimal"``: the maximal probability of reaching the goal
  (the best any planner can do against the random environment);
* ``planner="wavefront"``: the probability for the paper's replanning
  wavefront, a Markov chain.  It plans at the start of every period and
  follows the plan for T moves; with the environment fixed within the
  period that plan is the descent of the wavefront labels, so its move
  from every (cell, state) is the descent successor whatever the position
  in the period, and any T is exact.  The robot waits in place while no
  path exists, and gives up as the loop does after ``max_wait`` periods in
  a row without one (the count of waits is part of the chain's state);
  the probability of *eventually* reaching, or of reaching within
  ``horizon`` moves.

Each comes with sound lower and upper bounds (interval iteration) or, with
``horizon``, exactly.  For the optimal planner a case the game says the
robot *always* wins is answered first, without any MDP: probability 1
(``method="sure-win"``; the verdict's structural methods decide cases the
MDP could not hold, 3D included).  For both planners, a case where no
placement can ever cut the robot off the goal is answered 1 next, again
without an MDP (``method="never-blocked"``, the kind's
:meth:`~cases.CaseKind.never_blocked`: a maximum flow per cell where the
robot may stand, and for fresh placements two disjoint draws that lead it
home).  Under a schedule whose periods grow (the paper's T <- T * i),
where the schedule matters (2a, 2b), the model goes by rounds instead, a
whole period per step (:mod:`otg_games.probability.rounds`,
``method="rounds"``).  Case 3, whose candidates depend on the covered
path, is a finite Markov model over the explicit game's states, which keep
it (:mod:`otg_games.probability.explored`, ``method="explicit-mdp"``,
refused with its size past the budget); case 4 (continuous steps) is
refused.
"""

from __future__ import annotations

import time

import numpy as np
import scipy.sparse as sp

from abstraction import (
    DEFAULT_MAX_BYTES, GameSize, GameTooLargeError, InputError, UnsupportedParameterError, build_product_game,
    estimate_product_size,
)
from cases import CaseSpec, World, build_case
from otg_games.loop import DEFAULT_MAX_WAIT
from otg_games.probability.model import Probability, product_mdp as _product_mdp
from otg_games.probability.wavefront_tables import descent_tables
from solvers import MDP, expand_ranges, reach_probability

__all__ = ["Probability", "case_probability", "probability_bytes", "PLANNERS"]

#: The policies :func:`case_probability` evaluates.
PLANNERS: tuple[str, ...] = ("optimal", "wavefront")

#: Peak bytes of the MDP route per planner edge, environment edge and vertex of the game's estimate
#: (:class:`abstraction.GameSize`): the game, its weights, the MDP and the solver's vectors.  Fitted to
#: measured peaks (paper-2d, a 100 x 2 corridor and an 8^3 cube; cases 1, 2a, 2b; the optimal planner's
#: at most 0.82 of this bound, the wavefront's 0.74), tested in ``tests/otg_games/test_probability_memory.py``.
_ROUTE_BYTES = {"optimal": (62, 120, 140), "wavefront": (6, 150, 180)}
#: The wavefront's bound on waiting copies a waiting period once per count: bytes per copied edge and
#: copied vertex of each copy (measured the same way).
_WAIT_COPY_BYTES = (150, 75)


def probability_bytes(size: GameSize, planner: str) -> int:
    """An upper bound on the peak memory of :func:`case_probability`'s MDP route, before anything is built.

    The larger of the game's own bound (building and solving it) and the
    MDP route's: the game's arrays, the environment's weights, the MDP and
    the solver's vectors, linear in the estimate's planner edges,
    environment edges and vertices.  The wavefront's copies for its bound
    on waiting are checked once their size is known (before they are
    allocated).

    Parameters
    ----------
    size : abstraction.GameSize
        The game's size estimate.
    planner : {"optimal", "wavefront"}
        The best planner, or the paper's wavefront.

    Returns
    -------
    int

    Examples
    --------
    >>> from abstraction import GameSize
    >>> size = GameSize(vertices=10**6, edges=10**7, env_states=100, env_edges=10**6)
    >>> probability_bytes(size, "optimal") > size.bytes
    True
    """
    per_planner_edge, per_env_edge, per_vertex = _ROUTE_BYTES[planner]
    route = (per_planner_edge * (size.edges - size.env_edges) + per_env_edge * size.env_edges
             + per_vertex * size.vertices)
    return max(size.bytes, route)


def _refuse_over(needed: int, max_bytes: int, what: str) -> None:
    if needed > max_bytes:
        raise GameTooLargeError(
            f"{what} would need about {needed / 1024**3:.2f} GiB, over the ceiling of {max_bytes / 1024**3:.2f} GiB; "
            "raise --max-gib, or reduce the model (a coarser h, a smaller region, a lower count)")


def _wavefront_moves(world: World, enc, env) -> np.ndarray:
    """int64[n_planner]: the destination cell the wavefront planner picks at every planner vertex (itself: wait).

    The planner's own rule for many environment states at once
    (:func:`otg_games.probability.wavefront_tables.descent_tables`); every counter of
    the period plans the same, so each state's moves are copied to its
    planner slots.
    """
    out = np.empty(enc.n_planner, dtype=np.int64)
    for states, _, nxt, _ in descent_tables(world, env, enc.free_cells):
        slots, base = enc.planner_slots[states], enc.planner_offset[states]
        for c in range(int(slots.max())):
            has = slots > c
            out[(base[has] + c * enc.n_free)[:, None] + np.arange(enc.n_free)[None, :]] = nxt[has]
    return out


def case_probability(world: World, case: CaseSpec, *, planner: str = "optimal", horizon: int | None = None,
                     eps: float = 1e-9, max_gib: float | None = None, method: str = "auto",
                     max_wait: int | None | str = "loop") -> Probability:
    """The probability that the robot reaches the goal from the start (see the module docstring).

    Parameters
    ----------
    world : World
        The world (grid, static obstacles, start, goal).
    case : CaseSpec
        The case; its random model is the simulator's own draws.
    planner : {"optimal", "wavefront"}
        The best planner (an MDP's maximum), or the paper's wavefront (a Markov chain).
    horizon : int, optional
        Within this many agent moves (exact); default: eventually (bounds
        ``eps`` apart).
    eps : float
        Width of the bounds: the interval iteration runs until they meet
        within it; by rounds (exact up to rounding) wider bounds are refused.
    max_gib : float, optional
        Memory ceiling of the whole route (default 4 GiB): the product game
        and the MDP built on it are refused before they are allocated when
        their estimate (:func:`probability_bytes`, and the wavefront's
        copies for ``max_wait``) is over it.
    max_wait : int, None or "loop"
        The wavefront only: the loop's bound on waiting (periods in a row
        blocked before it gives up), modelled exactly: the count is part of
        the state.  ``"loop"`` (default): the loop's own,
        :data:`otg_games.loop.DEFAULT_MAX_WAIT`; None: wait for ever.  The
        optimal planner has no such rule: giving it a bound is an error.
    method : {"auto", "mdp"}
        ``auto``: probability 1 without a Markov model where an argument
        gives it (the routes are listed under Notes); ``mdp``: always the
        Markov model.

    Returns
    -------
    Probability

    Raises
    ------
    InputError
        For a bad planner, horizon or eps; UnsupportedParameterError for a
        kind or schedule without a finite Markov model; GameTooLargeError
        when the game would not fit.

    Notes
    -----
    With ``method="auto"`` the routes are tried in order:

    1. *sure-win* (the optimal planner): the game's verdict
       (:func:`otg_games.verdicts.verdict.solve_case`).  A case the robot surely wins
       it wins with probability 1 under every distribution of the
       environment's moves, and within ``horizon`` moves when the verdict's
       ``steps_upper`` is at most ``horizon``; whatever the size, schedule
       or kind.
    2. *never-blocked* (both planners, no ``horizon``): where no placement
       can ever cut the robot off the goal
       (:meth:`cases.CaseKind.never_blocked`), probability 1.
    3. The Markov model: the MDP of the product game under a constant
       period, by rounds under a schedule whose periods grow.

    Examples
    --------
    >>> from cases import get_world, paper_case
    >>> case_probability(get_world("paper-2d"), paper_case("static")).probability
    1.0
    """
    if planner not in PLANNERS:
        raise InputError(f"planner must be one of {', '.join(PLANNERS)}, got {planner!r}")
    if horizon is not None and (isinstance(horizon, bool) or not isinstance(horizon, (int, np.integer))
                                or horizon < 0):
        raise InputError(f"horizon must be a whole number >= 0, got {horizon!r}")
    if not (isinstance(eps, (int, float)) and 0 < float(eps) < 1):
        raise InputError(f"eps must be in (0, 1), got {eps!r}")
    if planner != "wavefront" and max_wait != "loop":
        raise InputError(f"max_wait is the wavefront's bound on waiting; the {planner} planner has none "
                         f"(got max_wait={max_wait!r})")
    if max_wait == "loop":
        max_wait = DEFAULT_MAX_WAIT
    if max_wait is not None and (isinstance(max_wait, bool) or not isinstance(max_wait, (int, np.integer))
                                 or max_wait < 0):
        raise InputError(f"max_wait must be a whole number >= 0, None or 'loop', got {max_wait!r}")
    if method not in ("auto", "mdp"):
        raise InputError(f"method must be 'auto' or 'mdp', got {method!r}")
    t0 = time.perf_counter()
    if planner == "optimal" and method == "auto":
        sure = _sure_win(world, case, horizon, max_gib, t0)
        if sure is not None:
            return sure
    model = build_case(world, case)
    if method == "auto" and horizon is None:
        reason = model.rules.never_blocked(model)
        if reason:
            return Probability(world=world.name, case=case.kind, planner=planner, probability=1.0, lower=1.0,
                               upper=1.0, horizon=None, states=0, choices=0, seconds=time.perf_counter() - t0,
                               iterations=0, method="never-blocked", reason=reason)
    rules = model.rules
    if rules.markov_reason(model):
        if not rules.uniform_explicit_draws:
            raise UnsupportedParameterError(rules.markov_reason(model))
        if horizon is not None:
            raise UnsupportedParameterError(f"{rules.markov_reason(model)}; its exact model on the explicit game "
                                            "(the covered path in the state) answers 'eventually' only: drop "
                                            "--horizon")
        from otg_games.probability.explored import explored_probability

        return explored_probability(world, case, model, planner=planner, eps=eps,
                                    max_bytes=DEFAULT_MAX_BYTES if max_gib is None else int(max_gib * 1024**3))
    env = rules.game_face(model)
    if len(env.components) > 1:
        raise UnsupportedParameterError(f"{rules.title}: several independent random components are not modelled")
    max_bytes = DEFAULT_MAX_BYTES if max_gib is None else int(max_gib * 1024**3)
    if case.schedule != "constant" and rules.schedule_matters(model):
        from otg_games.probability.rounds import rounds_probability

        r = rounds_probability(world, model, env, planner=planner, horizon=horizon, max_wait=max_wait,
                               max_bytes=max_bytes)
        if r.upper - r.lower > eps:
            raise UnsupportedParameterError(
                f"by rounds the probability lies in [{r.lower:.12g}, {r.upper:.12g}], wider than eps = {eps:g} "
                "(the bounds are floating-point rounding, or where no cell of the robot's component can ever get a "
                "path, the interval [0, 1]); use a larger eps")
        return Probability(world=world.name, case=case.kind, planner=planner, probability=r.value, lower=r.lower, upper=r.upper, horizon=horizon, states=r.states, choices=0,
                           seconds=time.perf_counter() - t0, iterations=r.rounds, method="rounds",
                           reason=f"schedule {case.schedule!r}: {r.rounds} periods as rounds, by backward induction")
    size = estimate_product_size(env, world.grid, world.static_blocked, case.period)
    route_bytes = probability_bytes(size, planner)
    _refuse_over(route_bytes, max_bytes, f"the {planner} planner's MDP ({size.describe()} for the game alone)")
    game, enc = build_product_game(env, world.grid, world.static_blocked, world.start_cell, world.goal_cell,
                                   case.period, max_bytes=max_bytes)
    n = game.n_vertices
    env_lo, env_hi, env_prob = _environment_draws(game, enc, model, env)
    owner, target = game.owner, enc.target
    if planner == "optimal":
        mdp = _game_mdp(game, env_lo, env_hi, env_prob)
    else:
        src, dst, prob, is_env_edge = _wavefront_edges(world, game, enc, env, env_lo, env_hi, env_prob)
        if max_wait is not None:
            n, owner, target, src, dst, prob, is_env_edge = _with_max_wait(
                n, owner, target, src, dst, prob, is_env_edge, enc, max_wait,
                room=lambda copied_edges, copied: _refuse_over(
                    route_bytes + max_wait * (_WAIT_COPY_BYTES[0] * copied_edges + _WAIT_COPY_BYTES[1] * copied),
                    max_bytes, f"the wavefront's chain with max_wait = {max_wait} (a copy of its {copied:,} waiting "
                               f"vertices per count of waits)"))
        mdp = _product_mdp(n, src, dst, prob, is_env_edge)
    if horizon is None:
        bounds = reach_probability(mdp, target, maximise=True, eps=eps)
        lo, hi, iters = float(bounds.lower[enc.initial_vertex]), float(bounds.upper[enc.initial_vertex]), bounds.iterations
    else:
        lo = hi = _within_moves(mdp, target, owner, int(horizon), enc)
        iters = int(horizon)
    return Probability(world=world.name, case=case.kind, planner=planner, probability=(lo + hi) / 2, lower=lo,
                       upper=hi, horizon=horizon, states=n, choices=int(mdp.choice_state.shape[0]),
                       seconds=time.perf_counter() - t0, iterations=iters)


def _sure_win(world: World, case: CaseSpec, horizon: int | None, max_gib: float | None,
              t0: float) -> Probability | None:
    """Probability 1 when the game's verdict says the robot always wins (in time), 0 when the horizon is
    shorter than the static world's shortest path, else None.

    Sound because every change the simulator can draw is a move of the
    game's environment: a strategy that wins against all of them wins
    against any distribution over them.  The game is solved without
    refinement (a coarser face that is winnable is winnable).
    """
    from abstraction import grid_distances
    from otg_games.verdicts.verdict import solve_case

    if horizon is not None:
        nearest = int(grid_distances(world.grid, world.static_blocked, world.goal_cell)[world.start_cell])
        if nearest < 0 or nearest > horizon:
            return Probability(world=world.name, case=case.kind, planner="optimal", probability=0.0, lower=0.0,
                               upper=0.0, horizon=horizon, states=0, choices=0, seconds=time.perf_counter() - t0,
                               iterations=0, method="sure-win",
                               reason=f"the goal is {'unreachable' if nearest < 0 else f'{nearest} moves away'} "
                                      "even with no obstacle appearing, beyond the horizon")
    verdict = solve_case(world, case, max_gib=max_gib)
    steps = verdict.worst_case_steps
    if not verdict.winnable or (horizon is not None and (steps is None or steps > horizon)):
        return None
    bound = "" if verdict.steps_exact else "at most "
    return Probability(world=world.name, case=case.kind, planner="optimal", probability=1.0, lower=1.0, upper=1.0,
                       horizon=horizon, states=0, choices=0, seconds=time.perf_counter() - t0, iterations=0,
                       method="sure-win",
                       reason=f"the robot always wins ({verdict.method}: {bound}{steps} moves against every "
                              "environment play), so with probability 1 under any distribution")


def _with_max_wait(n: int, owner: np.ndarray, target: np.ndarray, src: np.ndarray, dst: np.ndarray,
                   prob: np.ndarray, is_env_edge: np.ndarray, enc, max_wait: int, room=None) -> tuple:
    """The wavefront's chain with the loop's bound on waiting: the waits so far become part of the state.

    The loop (:func:`otg_games.loop.run_on_the_go`) counts the periods the
    robot has waited in a row, blocked at a period's start; at the start of
    one more blocked period after ``max_wait`` of them it gives up
    (``blocked``), and any plan resets the count.  Here ``B`` are the
    planner vertices at a period's start where the wavefront has no path.
    The vertices of a waiting period (the later steps in place and the
    draw) and ``B`` itself are copied once per count w = 1..max_wait: a
    blocked period start moves into the waiting period of count w + 1, or,
    at w = max_wait, to an absorbing LOST vertex; a period's end lands on
    the copy of count w where the robot is still blocked and on the
    original vertices (count 0) where a path exists again.

    Returns ``(n', owner', target', src', dst', prob', is_env_edge')``, the
    edges still in CSR order (``src'`` nondecreasing; the copies' ids come
    after the originals and LOST).  ``room(copied_edges, copied_vertices)``,
    when given, is called before the copies are allocated (the memory
    guard; it raises to refuse).
    """
    info = enc.decode(np.arange(enc.n_planner))
    edge_ptr = np.searchsorted(src, np.arange(n + 1))
    first = edge_ptr[:-1]
    starts = np.flatnonzero(~target[: enc.n_planner] & (info["counter"] == 0) & (np.diff(edge_ptr)[: enc.n_planner] > 0))
    moves_to = dst[first[starts]]  # the wavefront's one move from each period start
    blocked = starts[enc.decode(moves_to)["cell"] == info["cell"][starts]]
    lost = n
    if not blocked.size:
        return n, owner, target, src, dst, prob, is_env_edge
    in_period = np.zeros(n, dtype=bool)  # a step in place after the first, or a draw
    in_period[enc.n_planner:] = True
    in_period[: enc.n_planner] = info["counter"] > 0
    is_blocked = np.zeros(n, dtype=bool)
    is_blocked[blocked] = True
    period, x = [], dst[first[blocked]]
    for _ in range(int(enc.planner_slots.max()) + 1):  # follow each waiting period to its draw
        x = x[in_period[x]]
        period.append(x)
        x = x[x < enc.n_planner]
        x = dst[first[x]]
    copied = np.unique(np.concatenate([blocked] + period))
    k = copied.shape[0]

    def copy_id(vertices: np.ndarray, w: int) -> np.ndarray:
        return n + 1 + (w - 1) * k + np.searchsorted(copied, vertices)

    edges, _ = expand_ranges(edge_ptr, copied)
    if room is not None:
        room(int(edges.shape[0]), k)
    head = src[edges]
    land = dst[edges]
    if not np.isin(land[in_period[land]], copied).all():
        raise AssertionError("internal: a waiting period reaches a vertex outside its copies")
    follows = in_period[land] | is_blocked[land]  # stays in this count's copies
    new_src, new_dst = [src], [dst.copy()]
    new_dst[0][first[blocked]] = copy_id(moves_to[is_blocked[starts]], 1) if max_wait >= 1 else lost
    for w in range(1, max_wait + 1):
        same = np.where(follows, copy_id(land, w), land)
        nxt = np.where(is_blocked[head], copy_id(land, w + 1) if w < max_wait else lost, same)
        new_src.append(copy_id(head, w))
        new_dst.append(nxt)
    reps = max_wait + 1
    return (n + 1 + max_wait * k,
            np.concatenate([owner, [0], np.tile(owner[copied], max_wait)]).astype(owner.dtype),
            np.concatenate([target, [False], np.tile(target[copied], max_wait)]),
            np.concatenate(new_src), np.concatenate(new_dst),
            np.concatenate([prob] + [prob[edges]] * (reps - 1)),
            np.concatenate([is_env_edge] + [is_env_edge[edges]] * (reps - 1)))


def _wavefront_edges(world: World, game, enc, env, env_lo: int, env_hi: int, env_prob: np.ndarray) -> tuple:
    """The wavefront's chain as edges ``(src, dst, prob, is_env_edge)`` in CSR order: one move per planner vertex.

    A planner vertex's edges all lead into one block (its next counter, or
    the first stage), in move order, "stay" first: its wavefront move is
    the stay edge's destination shifted by the cells between, with no
    decoding of the other edges (the destinations are checked).
    """
    n_planner, indptr, indices = enc.n_planner, game.indptr, game.indices
    want = _wavefront_moves(world, enc, env)
    moving = np.flatnonzero(np.diff(indptr[:n_planner + 1]) > 0)  # the goal's vertices have no edges
    here = enc.decode(moving)["cell"]
    chosen = indices[indptr[moving]].astype(np.int64) + enc.free_index[want[moving]] - enc.free_index[here]
    if not np.array_equal(enc.decode(chosen)["cell"], want[moving]):
        raise AssertionError("internal: a planner vertex's edges are not its moves into one block, stay first")
    # every other vertex keeps its edges: the environment's draws with their probabilities, the rest with 1
    src, dst, prob, is_env_edge = [moving], [chosen], [np.ones(moving.shape[0])], [np.zeros(moving.shape[0], bool)]
    for lo, hi in ((n_planner, env_lo), (env_lo, env_hi), (env_hi, game.n_vertices)):
        if hi <= lo:
            continue
        e_lo, e_hi = int(indptr[lo]), int(indptr[hi])
        environment = (lo, hi) == (env_lo, env_hi)
        src.append(np.repeat(np.arange(lo, hi, dtype=np.int64), np.diff(indptr[lo:hi + 1])))
        dst.append(indices[e_lo:e_hi].astype(np.int64))
        prob.append(env_prob if environment else np.ones(e_hi - e_lo))
        is_env_edge.append(np.full(e_hi - e_lo, environment))
    return tuple(np.concatenate(x) for x in (src, dst, prob, is_env_edge))


def _environment_draws(game, enc, model, env) -> tuple[int, int, np.ndarray]:
    """The environment's block of vertices ``[lo, hi)`` and the simulator's probability of each of its edges."""
    n, deg = game.n_vertices, game.out_degree
    env_ids = np.flatnonzero(game.owner == 1)
    env_lo, env_hi = (int(env_ids[0]), int(env_ids[-1]) + 1) if env_ids.size else (n, n)
    if env_hi - env_lo != env_ids.shape[0]:
        raise AssertionError("internal: the environment's vertices are not one block of the game")
    e_lo, e_hi = int(game.indptr[env_lo]), int(game.indptr[env_hi])
    env_src = np.repeat(np.arange(env_lo, env_hi, dtype=np.int64), deg[env_lo:env_hi])
    if not env_src.size:
        return env_lo, env_hi, np.ones(0)
    s_info = enc.decode(env_src)
    d_info = enc.decode(game.indices[e_lo:e_hi].astype(np.int64))
    old = np.where(s_info["state"] >= 0, s_info["state"], 0)  # a shared vertex: the draw ignores the old state
    env_prob = model.rules.change_probabilities(model, env, s_info["cell"], old, d_info["state"])
    total = np.bincount(env_src - env_lo, weights=env_prob, minlength=env_hi - env_lo)
    if not np.allclose(total[deg[env_lo:env_hi] > 0], 1.0):
        raise AssertionError("internal: the change probabilities of an environment vertex do not sum to 1")
    return env_lo, env_hi, env_prob


def _game_mdp(game, env_lo: int, env_hi: int, env_prob: np.ndarray) -> MDP:
    """The MDP of the whole product game, read off its CSR block by block (no per-edge source array).

    The planner's vertices (before ``env_lo`` and from ``env_hi`` on):
    every edge is a choice of its own, of probability 1.  The environment's
    block ``[env_lo, env_hi)``: each vertex's edges are one choice, its draw
    (``env_prob``, the edges of probability 0 dropped).  A vertex left
    without edges loops on itself.  The same MDP as :func:`_product_mdp`
    on the game's edges (tested).
    """
    indptr, indices, n = game.indptr, game.indices, game.n_vertices
    degree = np.diff(indptr)
    blocks = []  # per block: (lo, hi, its edges, their weights or None, edges per vertex, first edge per vertex)
    for lo, hi in ((0, env_lo), (env_lo, env_hi), (env_hi, n)):
        if hi <= lo:
            continue
        e_lo, e_hi = int(indptr[lo]), int(indptr[hi])
        block = indices[e_lo:e_hi]
        if (lo, hi) == (env_lo, env_hi):
            keep = env_prob > 0
            kept = np.zeros(block.shape[0] + 1, dtype=np.int64)
            np.cumsum(keep, out=kept[1:])
            starts = kept[indptr[lo:hi] - e_lo]
            blocks.append((lo, hi, block[keep], env_prob[keep], kept[indptr[lo + 1:hi + 1] - e_lo] - starts, starts))
        else:
            blocks.append((lo, hi, block, None, degree[lo:hi], indptr[lo:hi] - e_lo))
    # the arrays are allocated once and filled block by block: no copies of whole-game temporaries
    n_entries = sum(b[2].shape[0] + int((b[4] == 0).sum()) for b in blocks)
    n_choices = sum((b[1] - b[0]) if b[3] is not None else b[2].shape[0] + int((b[4] == 0).sum()) for b in blocks)
    entries = np.empty(n_entries, dtype=np.int32 if n < 2**31 - 1 else np.int64)
    data = np.empty(n_entries)
    choice_state = np.empty(n_choices, dtype=np.int64)
    choice_indptr = np.empty(n_choices + 1, dtype=np.int64)
    at_entry = at_choice = 0
    for lo, hi, block, weight, count, starts in blocks:
        dead = np.flatnonzero(count == 0)
        # a dead end's self-loop goes where its edges would be
        k = block.shape[0] + dead.shape[0]
        entries[at_entry:at_entry + k] = np.insert(block, starts[dead], lo + dead)
        if weight is None:  # the planner's: one choice per entry, each of probability 1
            data[at_entry:at_entry + k] = 1.0
            choice_state[at_choice:at_choice + k] = np.repeat(np.arange(lo, hi, dtype=np.int32), np.maximum(count, 1))
            first = choice_indptr[at_choice:at_choice + k]
            first[:] = 1
            np.cumsum(first, out=first)
            first += at_entry - 1
            at_choice += k
        else:  # the environment's: one choice per vertex, its draw (or its self-loop)
            data[at_entry:at_entry + k] = np.insert(weight, starts[dead], 1.0)
            choice_state[at_choice:at_choice + hi - lo] = np.arange(lo, hi)
            per_vertex = np.maximum(count, 1)
            choice_indptr[at_choice:at_choice + hi - lo] = at_entry + np.cumsum(per_vertex) - per_vertex
            at_choice += hi - lo
        at_entry += k
    choice_indptr[-1] = at_entry
    matrix = sp.csr_matrix((data, entries, choice_indptr), shape=(n_choices, n))
    return MDP(n_states=n, choice_state=choice_state, probabilities=matrix)


#: Work a finite horizon may take (moves x stored transitions) unless the values settle exactly before it.
MAX_HORIZON_WORK = 20_000_000_000


def _within_moves(mdp: MDP, target: np.ndarray, owner: np.ndarray, horizon: int, enc) -> float:
    """Reach the target within ``horizon`` agent moves: a planner choice costs a move, a draw none.

    The values grow with every move; once a move changes none of them (a
    fixed point, exactly), every larger horizon has the same answer, so a
    huge horizon costs only the moves to that point.  Past
    :data:`MAX_HORIZON_WORK` without one, the horizon is refused.
    """
    p = mdp.probabilities
    env = np.flatnonzero(owner == 1)
    env_row = mdp.first_choice[env]  # an environment vertex has one choice: its draw
    v = target.astype(float)
    budget = max(1, MAX_HORIZON_WORK // max(1, int(p.nnz)))
    for move in range(horizon):
        if move >= budget:
            raise InputError(f"horizon = {horizon:,}: the probabilities had not settled after {budget:,} moves "
                             f"(the work budget: {MAX_HORIZON_WORK:,} transition updates over {int(p.nnz):,} "
                             f"transitions); ask for at most {budget:,} moves, or drop the horizon for "
                             "'eventually'")
        before = v.copy()
        v[env] = (p @ v)[env_row]                       # the draw after a move, on the values left
        v = mdp.bellman(v)  # one more move
        v[target] = 1.0
        if np.array_equal(v, before):
            break  # a fixed point: no further move changes anything
    v[env] = (p @ v)[env_row]
    return float(v[enc.initial_vertex])

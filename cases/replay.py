"""Is a counterexample real?  Every environment change of a play, judged by the simulator's own rule.

A method that finds the environment winning hands over its
counter-strategy in one of three forms; each is played here against the
robot's *best effort* (the paper's wavefront on the real occupancy,
waiting in place when no path exists) and every change is judged by the
case kind's rule (:meth:`cases.CaseKind.check_change`, the rule the
simulator samples from, with the covered path and the robot's cell):

* a **script** (:class:`cases.PlacementScript`, a structural solver's):
  played in the simulator's own loop (:func:`replay_script`), each wanted
  draw padded to the exact number of cells the rule draws
  (:meth:`cases.CaseKind.scripted_step`);
* an **explored game's strategy** (the explicit method): the play is a
  lasso in the explored game, its states realised as concrete simulator
  states (:func:`replay_explored`);
* a **face game's strategy** (the product game on a face): the play is a
  lasso in the product game, each face state realised by the kind
  (:meth:`cases.CaseKind.replay_change`, :func:`replay_face_play`).

The play is *real* when every change passes, at every step of a face play
the face's robot has every move the real robot has (a face may block more
cells than the realised boxes; where that takes a move away, the face's
loss says nothing), and it ends in a trap that never opens (a repeated position, or the robot cut off in an environment
that can no longer change); otherwise the first :class:`cases.violations.Violation`
says why it is spurious.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import numpy as np

from abstraction import KIND_ENVIRONMENT, KIND_PLANNER
from abstraction.exploration import VERTEX_PLANNER
from abstraction.grid import corner_rule
from abstraction.moves import move_set
from abstraction.wavefront import wavefront_path
from cases.env_state import EnvState
from cases.spec import next_period
from cases.violations import FaceBlocksFreeCell, NotTrapped, Violation

__all__ = ["ReplayedPlay", "ExploredScript", "replay_script", "replay_explored", "replay_face_play",
           "judge_face_play", "check_counterexample"]


@dataclass(frozen=True, eq=False)
class ExploredScript:
    """The explicit method's counter-strategy: its explored game, the environment's moves, and their realisation.

    Attributes
    ----------
    game : ExploredGame
        The explored game.
    env_strategy : int array
        A successor for every environment vertex of its winning region (-1 elsewhere).
    rule : object
        The explored game's rule, which judges a change (:func:`replay_explored`).
    """

    game: object
    env_strategy: np.ndarray
    rule: object


@dataclass
class ReplayedPlay:
    """A counterexample play and its judgement.

    Attributes
    ----------
    cells : list of int
        The robot's cell at every step (the start first).
    env_states : list of EnvState
        The environment's states in order (the initial one first).
    env_index : list of int
        Per step, which of ``env_states`` is in force.
    plans : list of tuple
        ``(step, path or None)``: the robot's plan at each period's start.
    cycle_start : int
        The step at which the repeating part begins.
    violation : Violation or None
        The first broken rule (None: the play is real).
    reason : str
        Why it is real, or what broke.
    face_states, face_obstacles : list or None
        A face play: per entry of ``env_index``, its face state
        (``{"game_state": s}``) and the cells the face blocks there (its
        footprints, what the game saw), instead of ``env_states``.
    lasso : tuple of int or None
        A face play: (prefix moves, cycle moves, step the cycle starts at).
    """

    cells: list[int] = field(default_factory=list)
    env_states: list[EnvState] = field(default_factory=list)
    env_index: list[int] = field(default_factory=list)
    plans: list[tuple[int, list[int] | None]] = field(default_factory=list)
    cycle_start: int = 0
    violation: Violation | None = None
    reason: str = ""
    face_states: list[dict] | None = None
    face_obstacles: list[list[int]] | None = None
    lasso: tuple[int, int, int] | None = None

    @property
    def spurious(self) -> bool:
        """The play needs a change the real case cannot make."""
        return self.violation is not None

    @property
    def prefix_moves(self) -> int:
        """Moves before the cycle."""
        return self.cycle_start

    @property
    def cycle_moves(self) -> int:
        """Moves of the cycle."""
        return len(self.cells) - 1 - self.cycle_start

    def blockage(self, model) -> list[int]:
        """The cells the environment occupies on the cycle.

        Parameters
        ----------
        model : CaseModel
            The world and case the play belongs to.

        Returns
        -------
        list of int
        """
        found: set[int] = set()
        start = self.cycle_start if self.lasso is None else self.lasso[2]
        for idx in sorted(set(self.env_index[start:])):
            if self.face_obstacles is not None:
                found.update(self.face_obstacles[idx])
            else:
                found.update(np.flatnonzero(model.occupancy(self.env_states[idx])).tolist())
        return sorted(found)


def _settled_reason(model, state: EnvState) -> str:
    """Why the environment can no longer open a way ("" while it may)."""
    rules = model.rules
    return rules.settled(model, state) or ("no obstacle of " + (rules.title or rules.name) + " ever vanishes"
                                           if rules.obstacles_persist else "")


def replay_script(model, script, *, max_moves: int = 10_000) -> ReplayedPlay:
    """Play a structural solver's environment script in the simulator's loop (module docstring).

    Parameters
    ----------
    model : CaseModel
        The world and case.
    script : PlacementScript or MoverScript
        ``choose(cell, state, covered)``: what the environment wants at the
        next change (cells, or every mover's box).
    max_moves : int
        The longest play before giving up on closing the trap.

    Returns
    -------
    ReplayedPlay
    """
    world, rules, spec = model.world, model.rules, model.spec
    grid, goal = world.grid, world.goal_cell
    play = ReplayedPlay()
    state = model.reset()
    cell = world.start_cell
    covered = [cell]
    period, i = spec.period, 1
    seen: dict[tuple, int] = {}
    play.env_states.append(state)
    play.cells.append(cell)
    play.env_index.append(0)
    play.violation = NotTrapped(0, f"no trap closed within {max_moves} moves")
    while len(play.cells) <= max_moves:
        if cell == goal:
            play.violation = NotTrapped(0, "the robot reached the goal: the script does not trap it")
            break
        blocked = world.static_blocked | model.occupancy(state)
        path = wavefront_path(grid, blocked, cell, goal)
        settled = _settled_reason(model, state)
        if not settled and script.holds_after is not None and state.changes >= script.holds_after:
            settled = "the environment places the same cells at every later change"
        if path is None and settled:
            play.violation, play.reason = None, f"the robot is cut off from the goal and {settled}"
            play.cycle_start = len(play.cells) - 1
            break
        key = (cell, tuple(int(c) for c in state.cells), np.round(state.movers, 9).tobytes(), frozenset(covered))
        if spec.schedule == "constant" and key in seen:
            play.violation, play.reason = None, "the play repeats a position: the trap lasts forever"
            play.cycle_start = seen[key]
            break
        seen[key] = len(play.cells) - 1
        play.plans.append((len(play.cells) - 1, None if path is None else [int(c) for c in path]))
        for k in range(period):
            if path is not None and k + 1 < len(path):
                cell = int(path[k + 1])
            covered.append(cell)
            play.cells.append(cell)
            play.env_index.append(len(play.env_states) - 1)
            if cell == goal:
                break
        if cell == goal:
            continue
        wanted = script.choose(cell, state, covered)
        new_state, violation = rules.scripted_step(model, state, covered, wanted)
        if new_state is None:
            play.violation = violation
            break
        state = new_state
        play.env_states.append(state)
        play.env_index[-1] = len(play.env_states) - 1
        period = next_period(period, i, spec.schedule)
        i += 1
    if play.violation is not None:
        play.cycle_start = len(play.cells) - 1
    play.reason = play.reason if play.violation is None else play.violation.message
    return play


def replay_explored(model, game, env_strategy: np.ndarray, rule, *, max_moves: int = 100_000) -> ReplayedPlay:
    """The explicit game's environment strategy against the best-effort robot, each change judged by the rule.

    Parameters
    ----------
    model : CaseModel
        The world and case.
    game : ExploredGame
        The explored game (:func:`abstraction.explore_game`).
    env_strategy : int array
        A successor for every environment vertex of its winning region.
    rule : object
        The game's rule: ``start_context()`` and ``judge(old_words, new_words,
        history, context, n_change) -> (violation, state, context)``.
    max_moves : int
        The longest play followed before its lasso must close.

    Returns
    -------
    ReplayedPlay
    """
    world = model.world
    grid, goal = world.grid, world.goal_cell
    play = ReplayedPlay()
    v = game.initial
    seen: dict[int, int] = {}
    state = model.reset()
    context = rule.start_context()
    play.env_states.append(state)
    play.cells.append(int(game.cell([v])[0]))
    play.env_index.append(0)
    covered = [play.cells[0]]
    changes = 0
    words_now = game.words([v])[0]
    after_change = False
    while True:
        if v in seen:
            play.cycle_start = seen[v]
            play.reason = "the play repeats a position of the game: the trap lasts forever"
            break
        if int(game.kind([v])[0]) != VERTEX_PLANNER:
            move = int(env_strategy[v])
            if move < 0:
                play.violation = NotTrapped(0, "the environment's strategy has no move here")
                break
            v, after_change = move, True
            continue
        seen[v] = len(play.cells) - 1
        if after_change:  # a change happened: judge it by the simulator's rule
            changes += 1
            new_words = game.words([v])[0]
            violation, new_state, context = rule.judge(words_now, new_words, covered, context, changes)
            if violation is not None:
                play.violation = violation
                break
            if new_state is None:  # the rule gives no simulator state: show its occupancy
                occ = np.flatnonzero(rule.occupancy(new_words[None, :])[0])
                new_state = EnvState(occ.astype(np.int64), state.movers[:0], changes)
            state, words_now, after_change = new_state, new_words, False
            play.env_states.append(state)
            play.env_index[-1] = len(play.env_states) - 1
        cell = int(game.cell([v])[0])
        if cell == goal:
            play.violation = NotTrapped(0, "the robot reached the goal against the environment's strategy")
            break
        if len(play.cells) > max_moves:
            play.violation = NotTrapped(0, f"no trap closed within {max_moves} moves")
            break
        succ = game.game.successors(v)
        blocked = world.static_blocked | rule.occupancy(words_now[None, :])[0]
        path = wavefront_path(grid, blocked, cell, goal)
        want = cell if path is None or len(path) < 2 else int(path[1])
        cells = game.cell(succ)
        hit = succ[cells == want]
        v = int(hit[0]) if hit.shape[0] else int(succ[cells == cell][0])
        nxt = int(game.cell([v])[0])
        play.plans.append((len(play.cells) - 1, None if path is None else [int(c) for c in path]))
        covered.append(nxt)
        play.cells.append(nxt)
        play.env_index.append(len(play.env_states) - 1)
    play.reason = play.reason if play.violation is None else play.violation.message
    if play.violation is not None:
        play.cycle_start = len(play.cells) - 1
    return play


def replay_face_play(model, product, *, max_moves: int = 10_000) -> ReplayedPlay:
    """The face game's environment strategy against the best-effort robot, each change realised and judged.

    Parameters
    ----------
    model : CaseModel
        The world and case.
    product : ProductSolution
        The solved product game on the kind's face (both strategies).
    max_moves : int
        The longest play followed before the lasso must close.

    Returns
    -------
    ReplayedPlay
    """
    world = model.world
    enc, game = product.encoding, product.game
    env_strategy = product.solution.strategy[1]
    grid, goal = world.grid, world.goal_cell
    v = enc.initial_vertex
    seen: dict[int, int] = {}
    vertices: list[int] = []
    while v not in seen and len(vertices) < max_moves:
        seen[v] = len(vertices)
        vertices.append(v)
        if game.owner[v] == 0:
            if v == enc.sink or game.out_degree[v] == 0:
                break
            info = enc.decode([v])
            cell, s = int(info["cell"][0]), int(info["state"][0])
            blocked = enc.env.occupancy([s])[0] | (enc.free_index < 0)
            blocked[cell] = False
            path = wavefront_path(grid, blocked, cell, goal)
            want = cell if path is None or len(path) < 2 else int(path[1])
            succ = game.successors(v)
            cells = enc.decode(succ)["cell"]
            hit = succ[cells == want]
            v = int(hit[0]) if hit.shape[0] else int(succ[cells == cell][0])
        else:
            v = int(env_strategy[v])
    return judge_face_play(model, product.encoding, vertices, seen.get(v, len(vertices)))


def judge_face_play(model, encoding, vertices: list[int], cycle_vertex: int | None = None) -> ReplayedPlay:
    """Judge every environment change of a face game's play by the kind's replay (:meth:`cases.CaseKind.replay_change`).

    Parameters
    ----------
    model : CaseModel
        The world and case.
    encoding : GameEncoding
        What the play's vertices mean.
    vertices : list of int
        The play.
    cycle_vertex : int, optional
        Where its cycle begins (default: its end).

    Returns
    -------
    ReplayedPlay
    """
    rules = model.rules
    enc = encoding
    cycle_vertex = len(vertices) if cycle_vertex is None else cycle_vertex
    info = enc.decode(vertices)
    play = ReplayedPlay()
    play.env_states.append(model.reset())
    context = rules.replay_start(model)
    covered: list[int] = []
    prev_state, changes, env_turn = None, 0, False
    play.cycle_start = -1
    for i in range(len(vertices)):
        if info["kind"][i] == KIND_ENVIRONMENT:
            env_turn = True
            continue
        if info["kind"][i] != KIND_PLANNER:
            continue
        state = int(info["state"][i])
        cell = int(info["cell"][i])
        if prev_state is not None and (env_turn or state != prev_state):
            changes += 1
            # the robot stands on `cell` at the change: it is part of the path the movers keep off
            step = rules.replay_change(model, enc.env, prev_state, state, covered + [cell], context, changes)
            if not step.legal:
                play.violation = step.violation
                break
            context = step.context
            play.env_states.append(step.state if step.state is not None else play.env_states[-1])
            play.env_index[-1] = len(play.env_states) - 1
        env_turn = False
        # the face's robot must lack no move the real one has (the face may block more than the real boxes do)
        static = model.world.static_blocked
        lost = _moves_lost(model.world.grid, cell, enc.env.occupancy([state])[0] | static,
                           model.occupancy(play.env_states[-1]) | static)
        if lost is not None:
            play.violation = FaceBlocksFreeCell(changes, lost)
            break
        if i >= cycle_vertex and play.cycle_start < 0:
            play.cycle_start = len(play.cells)
        covered.append(cell)
        play.cells.append(cell)
        play.env_index.append(len(play.env_states) - 1)
        prev_state = state
    if play.violation is None:
        play.reason = "every environment change is one the real case can make"
        play.cycle_start = max(0, play.cycle_start if play.cycle_start >= 0 else len(play.cells) - 1)
    else:
        play.reason = play.violation.message
        play.cycle_start = max(0, len(play.cells) - 1)
    _face_view(play, enc, info, cycle_vertex)
    return play


def _moves_lost(grid, cell: int, face_blocked: np.ndarray, real_blocked: np.ndarray) -> int | None:
    """A cell the robot can move to from ``cell`` in reality but not in the face (None: the face lacks no move)."""
    moves = move_set(grid.ndim)
    at = np.asarray(np.unravel_index(cell, grid.shape))
    dest = at[None, :] + moves.offsets
    inside = np.all((dest >= 0) & (dest < np.asarray(grid.shape)), axis=1)
    flat = np.where(inside, np.ravel_multi_index(tuple(np.clip(dest, 0, np.asarray(grid.shape) - 1).T), grid.shape),
                    cell)

    def legal(blocked: np.ndarray) -> np.ndarray:
        ok = inside & ~blocked[flat]
        if not corner_rule(grid, None):
            for m in range(1, moves.n_moves):
                for sub in moves.sweeps[m]:
                    ok[m] &= ok[sub]
        ok[0] = True
        return ok

    lost = legal(real_blocked) & ~legal(face_blocked)
    return int(flat[np.flatnonzero(lost)[0]]) if lost.any() else None


def _face_view(play: ReplayedPlay, enc, info: dict, cycle_vertex: int) -> None:
    """The play as the face game saw it: one entry per planner vertex, the face's footprints, its lasso."""
    planner = [i for i in range(info["kind"].shape[0]) if info["kind"][i] == KIND_PLANNER]
    play.cells, play.env_index, play.face_states, play.face_obstacles = [], [], [], []
    last = None
    for i in planner:
        state = int(info["state"][i])
        if state != last:
            play.face_states.append({"game_state": state})
            play.face_obstacles.append(np.flatnonzero(enc.env.occupancy([state])[0]).tolist())
            last = state
        play.cells.append(int(info["cell"][i]))
        play.env_index.append(len(play.face_states) - 1)
    prefix = sum(1 for i in planner if i < cycle_vertex)
    play.lasso = (max(0, prefix - 1) if prefix else 0, len(planner) - prefix, prefix)
    play.plans = [(0, list(play.cells))]


def check_counterexample(model, result, *, max_moves: int = 10_000) -> ReplayedPlay | None:
    """Replay a not-winnable method result's counter-strategy; None when it carries none.

    Parameters
    ----------
    model : CaseModel
        The world and case.
    result : MethodResult
        Not winnable.
    max_moves : int
        The longest play.

    Returns
    -------
    ReplayedPlay or None
    """
    if isinstance(result.env_script, ExploredScript):
        script = result.env_script
        return replay_explored(model, script.game, script.env_strategy, script.rule, max_moves=max_moves)
    if result.env_script is not None:
        return replay_script(model, result.env_script, max_moves=max_moves)
    if result.product is not None and result.product.solution is not None:
        return replay_face_play(model, result.product, max_moves=max_moves)
    return None


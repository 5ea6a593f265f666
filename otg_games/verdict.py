"""Is a case guaranteed solvable?  The verdict with its witness.

A verdict is one of three answers, always for the scenario exactly as the
simulator runs it (DESIGN.md, "Verdicts"):

* **winnable** -- a planner strategy reaches the goal against every
  environment play; ``worst_case_steps`` is the *minimax number of agent
  moves*: the least bound on the moves to the goal that any planner
  strategy guarantees against every environment play (environment moves
  cost nothing; "stay" is a move), and the strategy
  :class:`~otg_games.game_planner.GamePlanner` plays achieves it.  When
  the case's game face over-approximates the real case (2b, 3, 4) the
  number is the minimax of the game, an upper bound on the real one
  (``steps_exact`` is False);
* **not winnable** -- an environment strategy keeps the robot away, and
  its counterexample play has been replayed under the simulator's own
  rule, with the scenario's own parameters (*real*);
* **unknown** -- no exact method fits (``reason`` says why): for example an
  over-approximating face whose counterexample is spurious.

The case kind picks its method (:meth:`cases.CaseKind.solve_game`): a
structural solver where it has one, else the explicit product game.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from abstraction import DEFAULT_MAX_BYTES, GameEncoding, GameTooLargeError, InputError, ProductSolution
from cases import CaseSpec, World, build_case
from solvers import GameGraph, Reachability, Solution, verify_solution

__all__ = ["Verdict", "solve_case", "export_pgsolver"]


@dataclass(frozen=True, eq=False)
class Verdict:
    """The answer to "can the robot always reach the goal?".

    Attributes
    ----------
    winnable : bool or None
        The planner wins from the start; None when unknown.
    worst_case_steps : int or None
        The minimax number of agent moves to the goal: the least bound that
        any planner strategy guarantees against every environment play (the
        strategy :class:`~otg_games.game_planner.GamePlanner` plays achieves
        it); None when not winnable.
    vertices : int
    edges : int or None
        None when the method stores no edge (``bitset``).
    build_seconds, solve_seconds : float
    world, case : str
    method : {"explicit", "bitset"}
        The method that decided it.
    product : ProductSolution
        The method's witness: the explicit game, its encoding and both
        players' strategies (``explicit``), or the bitset ranks.
    depth : int64[n_vertices] or None
        The minimax number of agent moves from every vertex, -1 where the
        planner loses (explicit): a property over ``product``, whose
        minimax is computed on first use.
    steps_exact : bool
        ``worst_case_steps`` is the real case's exact minimax (False: an
        upper bound from an over-approximating face).
    reason : str
        Why the answer is unknown, or how it was reached.
    peak_mib : float
        Peak resident memory of the process when the verdict was reached.
    """

    winnable: bool | None
    worst_case_steps: int | None
    vertices: int
    edges: int
    build_seconds: float
    solve_seconds: float
    world: str
    case: str
    method: str = "explicit"
    product: ProductSolution | None = field(default=None, repr=False)
    steps_exact: bool = True
    reason: str = ""
    peak_mib: float = 0.0

    @property
    def depth(self) -> np.ndarray | None:
        """The minimax number of agent moves from every vertex (explicit games; None otherwise)."""
        moves = None if self.product is None else self.product.moves  # None but for explicit games
        return None if moves is None else moves.value

    @property
    def status(self) -> str:
        """"winnable", "not winnable" or "unknown"."""
        return {True: "winnable", False: "not winnable", None: "unknown"}[self.winnable]

    @property
    def exact(self) -> bool:
        """The verdict is proven either way (not unknown)."""
        return self.winnable is not None

    def _explicit(self, what: str) -> ProductSolution:
        if self.product is None or self.product.method != "explicit":
            raise InputError(f"{what} needs the explicit game; solve with method='explicit'")
        return self.product

    @property
    def game(self) -> GameGraph:
        """The explicit product game."""
        return self._explicit("the game graph").game

    @property
    def encoding(self) -> GameEncoding:
        """What every vertex of the explicit game means."""
        return self._explicit("the game encoding").encoding

    @property
    def solution(self) -> Solution:
        """Both players' regions, ranks and strategies on the explicit game."""
        return self._explicit("the strategies").solution

    def summary(self) -> dict[str, Any]:
        """The headline numbers (what ``otg solve --json`` prints).

        ``winning_start_cells`` counts the free cells from which the robot
        would win if it started there, the environment in its initial state
        (the size of the winning region at the start; the world's start is
        one of them exactly when ``winnable``).

        Returns
        -------
        dict
        """
        explicit = self.method == "explicit"
        return {
            "world": self.world, "case": self.case, "winnable": self.winnable, "verdict": self.status,
            "exact": self.exact, "worst_case_steps": self.worst_case_steps,
            "steps_exact": bool(self.steps_exact) if self.winnable else None, "method": self.method,
            "reason": self.reason, "vertices": self.vertices, "edges": self.edges,
            "build_seconds": round(self.build_seconds, 6), "solve_seconds": round(self.solve_seconds, 6),
            "peak_mib": round(self.peak_mib, 1),
            "winning_start_cells": int(self.winning_cells().sum()) if explicit else None,
        }

    def winning_cells(self, state: int | None = None, counter: int = 0) -> np.ndarray:
        """bool[n_cells]: cells from which the planner wins in env ``state`` (initial by default).

        Parameters
        ----------
        state : int, optional
            A game state (default: the initial one).
        counter : int
            Steps since the last change.

        Returns
        -------
        bool[n_cells]
        """
        cells, verts = self._cell_vertices(state, counter)
        out = np.zeros(self.encoding.grid.n_cells, dtype=bool)
        out[cells] = self.solution.winner[verts] == 0
        return out

    def steps_map(self, state: int | None = None, counter: int = 0) -> np.ndarray:
        """int[n_cells]: worst-case agent moves from each cell (-1 where lost or blocked).

        Parameters
        ----------
        state : int, optional
            A game state (default: the initial one).
        counter : int
            Steps since the last change.

        Returns
        -------
        int64[n_cells]
        """
        cells, verts = self._cell_vertices(state, counter)
        out = np.full(self.encoding.grid.n_cells, -1, dtype=np.int64)
        out[cells] = self.depth[verts]
        return out

    def _cell_vertices(self, state: int | None, counter: int) -> tuple[np.ndarray, np.ndarray]:
        """The free cells and their planner vertices in ``state`` (initial by default)."""
        enc = self.encoding
        s = enc.env.initial_state if state is None else state
        cells = enc.free_cells
        return cells, enc.planner_vertex(cells, np.full(cells.shape, s), counter)


def solve_case(world: World, case: CaseSpec, *, method: str = "auto", max_gib: float | None = None,
               verify: bool = False, refine: bool = True) -> Verdict:
    """Decide whether the robot can always reach the goal: the case kind's game, solved.

    Parameters
    ----------
    world : World
        The static world (grid, obstacles, start, goal).
    case : CaseSpec
        The case and its parameters; its kind's solver decides it
        (:meth:`cases.CaseKind.solve_game`).
    method : {"auto", "explicit", "bitset"}
        See :func:`abstraction.solve_product_game`.
    max_gib : float, optional
        Memory ceiling for the game (default 4 GiB): an oversized game is
        refused before it is allocated.
    verify : bool
        Also check both strategies with :func:`solvers.verify_solution`.
    refine : bool
        When a counterexample is spurious, solve again on finer faces while
        the kind can refine and the game fits (:meth:`cases.CaseKind.refine`;
        each game is guarded on its own, the previous one released first).

    Returns
    -------
    Verdict

    Raises
    ------
    GameTooLargeError
        Before allocating, when the game would not fit.
    InputError
        For a method that does not apply.

    Examples
    --------
    >>> from cases import get_world, paper_case
    >>> v = solve_case(get_world("paper-2d"), paper_case("static"))
    >>> v.winnable, v.worst_case_steps
    (True, 43)
    """
    from otg_games.progress import stage_progress

    with stage_progress(f"solving {world.name} case {case.kind}") as stage:
        return _solve_case(world, case, method, max_gib, refine, verify, stage)


def _solve_case(world, case, method, max_gib, refine, verify, stage) -> Verdict:
    model = build_case(world, case)
    max_bytes = DEFAULT_MAX_BYTES if max_gib is None else int(max_gib * 1024**3)
    rules = model.rules
    stage(f"solving the game ({method})")
    product = rules.solve_game(model, method=method, max_bytes=max_bytes)
    stage("checking the verdict")
    verdict, spurious = _verdict_of(product, world, case, rules, verify)
    refinement, rounds = product.refinement, 0  # a kind may start on a finer face than its coarse one
    while spurious and refine and method != "bitset":
        # counterexample-guided refinement: a finer face where the play broke a rule
        nxt = rules.refine(model, refinement, spurious)
        if nxt is None:
            break
        kept = verdict
        del product, verdict  # the coarser game is released before the finer one is built
        kept = replace(kept, product=None)
        stage(f"refinement {rounds + 1}: {nxt}")
        try:
            product = rules.solve_product(model, method="explicit", max_bytes=max_bytes, refinement=nxt)
        except GameTooLargeError as exc:
            verdict = replace(kept, reason=f"{kept.reason}; the refined face would not fit: {exc}")
            break
        refinement, rounds = nxt, rounds + 1
        verdict, spurious = _verdict_of(product, world, case, rules, verify)
        verdict = replace(verdict, reason=(verdict.reason + "; " if verdict.reason else "")
                          + f"after {rounds} refinement{'s' if rounds != 1 else ''} of the face ({nxt})")
    return verdict


def _verdict_of(product: ProductSolution, world: World, case: CaseSpec, rules, verify: bool
                ) -> tuple[Verdict, str]:
    """The verdict of one solved game, its counterexample replayed; and the spurious reason ("" if none)."""
    common = dict(vertices=product.vertices, edges=product.edges, build_seconds=product.build_seconds,
                  solve_seconds=product.solve_seconds, world=world.name, case=case.kind, method=product.method,
                  product=product, reason=product.reason)
    steps_exact = product.steps_exact and (product.method not in ("explicit", "bitset") or rules.face_exact)
    if product.method == "explicit" and verify:
        verify_solution(product.game, Reachability(product.encoding.target, 0), product.solution)
    verdict = Verdict(winnable=product.winnable, worst_case_steps=product.start_moves,
                      steps_exact=steps_exact, peak_mib=peak_mib(), **common)
    if verdict.winnable is False and (product.env_script is not None or
                                      (product.method == "explicit" and product.solution is not None)):
        return _check_counterexample(verdict, world, case)
    return verdict, ""


def export_pgsolver(verdict: Verdict, path) -> tuple[str, str]:
    """Write the explicit game as a PGSolver parity game, and both players' strategies beside it.

    Reachability as a two-priority parity game: the target and the
    environment's dead ends (it cannot move: it loses) get priority 2 and a
    self-loop; every other vertex priority 1 (the planner's dead ends, the
    collision sink, get a self-loop too).  The planner wins the parity game
    exactly where it wins the reachability game.  ``PATH.sol`` is the
    solution in PGSolver's format (``paritysol N;`` then ``vertex winner
    [successor];``): the planner's minimax strategy on its winning region,
    the environment's trap on the rest, so that other solvers can check it.

    Parameters
    ----------
    verdict : Verdict
        Solved with the explicit product game.
    path : path-like
        The ``.pg`` file.

    Returns
    -------
    game_path, solution_path : str

    Raises
    ------
    InputError
        When the verdict has no explicit game.
    """
    from pathlib import Path

    from solvers import GameGraph, write_pgsolver

    product = verdict._explicit("--export")
    game, enc = product.game, product.encoding
    owner = game.owner
    dead = game.out_degree == 0
    n = game.n_vertices
    src = np.concatenate([np.repeat(np.arange(n), game.out_degree), np.flatnonzero(dead)])
    dst = np.concatenate([game.indices.astype(np.int64), np.flatnonzero(dead)])
    parity = GameGraph.from_edges(owner, src, dst)
    good = enc.target | (dead & (owner == 1))
    priority = np.where(good, 2, 1)
    write_pgsolver(parity, priority, path)
    winner = np.where(product.moves.value >= 0, 0, 1)
    strategy = np.where(winner == 0, product.moves.strategy, product.solution.strategy[1])
    lines = [f"paritysol {n - 1};"]
    for v in range(n):
        move = int(strategy[v])
        if good[v] or dead[v]:
            move = v if owner[v] == winner[v] else -1
        mine = owner[v] == winner[v] and move >= 0
        lines.append(f"{v} {int(winner[v])}" + (f" {move};" if mine else ";"))
    sol = Path(str(path) + ".sol")
    sol.write_text("\n".join(lines) + "\n")
    return str(path), str(sol)


def peak_mib() -> float:
    """Peak resident memory of this process so far, in MiB.

    ``VmHWM`` of ``/proc/self/status`` where there is one (Linux: it starts
    afresh at exec, whereas ``getrusage``'s maximum is inherited from the
    parent across fork and exec), else ``getrusage``; 0 where neither is.

    Returns
    -------
    float
    """
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) / 1024
    except OSError:
        pass
    try:
        import resource
    except ImportError:  # pragma: no cover - not on POSIX
        return 0.0
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return peak / 1024 if sys.platform != "darwin" else peak / 1024**2


def _check_counterexample(verdict: Verdict, world: World, case: CaseSpec) -> tuple[Verdict, str]:
    """A not-winnable game verdict stands only when its counterexample replays as real; else unknown."""
    from otg_games.counterexample import counterexample_of, replay_script

    script = verdict.product.env_script
    cx = (replay_script(world, case, verdict, script) if script is not None else
          counterexample_of(verdict, world, case))
    if not cx.spurious:
        return verdict, ""
    if script is not None:
        return replace(verdict, winnable=None, reason=f"the {verdict.method} counter-strategy does not replay "
                                                      f"in the simulator ({cx.reason})"), ""
    return replace(verdict, winnable=None, reason=(
        f"the game face over-approximates {verdict.case if verdict.case == 'static' else 'case ' + verdict.case}: "
        f"its environment wins, but with a play the real case cannot make ({cx.reason})")), cx.reason

"""Is a case guaranteed solvable?  The verdict with its witness.

A verdict is one of three answers, always for the scenario exactly as the
simulator runs it (DESIGN.md, "Verdicts"):

* **winnable** -- a planner strategy reaches the goal against every
  environment play; ``steps_lower <= minimax <= steps_upper`` bound the
  *minimax number of agent moves* under the simulator's rule (the least
  bound any planner strategy guarantees; environment moves cost nothing,
  "stay" is a move), ``worst_case_steps`` is ``steps_upper`` (what the
  strategy :class:`~otg_games.verdicts.game_planner.GamePlanner` plays guarantees)
  and ``steps_exact`` says the bounds meet;
* **not winnable** -- an environment strategy keeps the robot away, and
  its counterexample play has been replayed under the simulator's own
  rule, with the scenario's own parameters (*real*);
* **unknown** -- no method decides it (``reason`` says why, and the bounds
  known).

The case kind's methods decide it (:meth:`cases.CaseKind.solve_game`, the
driver of :mod:`cases.methods`): the first definite answer, tightened by
an exact method where one fits.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from abstraction import DEFAULT_MAX_BYTES, GameEncoding, InputError, ProductSolution
from cases import CaseSpec, World, build_case
from cases.methods import DEFAULT_MAX_WORK, Budget, MethodResult
from otg_games.outputs import atomic_path, atomic_text
from solvers import GameGraph, Reachability, Solution, verify_solution

__all__ = ["Verdict", "solve_case", "verdict_of", "export_pgsolver"]


@dataclass(frozen=True, eq=False)
class Verdict:
    """The answer to "can the robot always reach the goal?".

    Attributes
    ----------
    winnable : bool or None
        The planner wins from the start; None when unknown.
    worst_case_steps : int or None
        The bound the winning strategy guarantees (``steps_upper``); None
        when not winnable or unknown.
    steps_lower, steps_upper : int or None
        Bounds of the minimax number of agent moves under the real rule
        (``steps_lower`` is at least the static shortest path).
    vertices : int
        Vertices of the game the method built (0 when it built none).
    edges : int or None
        None when the method stores no edge.
    build_seconds, solve_seconds : float
        Wall time of the method's build and solve.
    world, case : str
        The world's name and the case kind.
    method : str
        The method that decided it (``none`` when unknown).
    result : MethodResult
        The method's answer and witness (:mod:`cases.methods`).
    reason : str
        Why the answer is unknown, or how it was reached.
    peak_mib : float
        Peak resident memory of the process when the verdict was reached.
    """

    winnable: bool | None
    worst_case_steps: int | None
    vertices: int
    edges: int | None
    build_seconds: float
    solve_seconds: float
    world: str
    case: str
    method: str = "explicit"
    result: MethodResult | None = field(default=None, repr=False)
    steps_lower: int | None = None
    steps_upper: int | None = None
    reason: str = ""
    peak_mib: float = 0.0

    @property
    def steps_exact(self) -> bool:
        """The bounds meet: ``worst_case_steps`` is the real minimax (False when not winnable)."""
        return bool(self.winnable) and self.steps_lower is not None and self.steps_lower == self.steps_upper

    @property
    def product(self) -> ProductSolution | None:
        """The product game of a face method (``face-product``, ``bitset``), None otherwise."""
        return None if self.result is None else self.result.product

    @property
    def explored(self):
        """The explicit method's explored game (:class:`abstraction.ExploredGame`), None otherwise."""
        return None if self.result is None else self.result.game

    @property
    def depth(self) -> np.ndarray | None:
        """The minimax number of agent moves from every vertex (face product games; None otherwise)."""
        moves = None if self.product is None else self.product.moves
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
        if self.product is None or self.product.encoding is None:
            raise InputError(f"{what} needs the product game on the face; solve with method='face-product'")
        return self.product

    @property
    def game(self) -> GameGraph:
        """The face's product game."""
        return self._explicit("the game graph").game

    @property
    def encoding(self) -> GameEncoding:
        """What every vertex of the face's product game means."""
        return self._explicit("the game encoding").encoding

    @property
    def solution(self) -> Solution:
        """Both players' regions, ranks and strategies on the face's product game."""
        return self._explicit("the strategies").solution

    def summary(self) -> dict[str, Any]:
        """The headline numbers (what ``otg solve --json`` prints).

        ``winning_start_cells`` counts the free cells from which the robot
        would win if it started there, the environment in its initial state
        (the size of the winning region at the start; the world's start is
        one of them exactly when ``winnable``), where the method solved
        every cell (a product on the face).

        Returns
        -------
        dict
        """
        has_cells = self.product is not None and self.product.encoding is not None and self.product.solution is not None
        notes = [] if self.result is None else [n.message for n in self.result.notes]
        return {
            "world": self.world, "case": self.case, "winnable": self.winnable, "verdict": self.status,
            "exact": self.exact, "worst_case_steps": self.worst_case_steps,
            "steps_lower": self.steps_lower, "steps_upper": self.steps_upper,
            "steps_exact": bool(self.steps_exact) if self.winnable else None, "method": self.method,
            "reason": self.reason, "tried": notes, "vertices": self.vertices, "edges": self.edges,
            "build_seconds": round(self.build_seconds, 6), "solve_seconds": round(self.solve_seconds, 6),
            "peak_mib": round(self.peak_mib, 1),
            "winning_start_cells": int(self.winning_cells().sum()) if has_cells else None,
        }

    def winning_cells(self, state: int | None = None, counter: int = 0) -> np.ndarray:
        """bool[n_cells]: cells from which the planner wins in face state ``state`` (initial by default).

        Parameters
        ----------
        state : int, optional
            A game state of the face (default: the initial one).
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
            A game state of the face (default: the initial one).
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
               max_work: int | None = None, time_limit: float | None = None, verify: bool = False) -> Verdict:
    """Decide whether the robot can always reach the goal: the case kind's methods, tried in order.

    Parameters
    ----------
    world : World
        The static world (grid, obstacles, start, goal).
    case : CaseSpec
        The case and its parameters; its kind's methods decide it
        (:meth:`cases.CaseKind.solve_game`).
    method : str
        ``auto`` (the kind's methods in order), or one of them
        (``otg methods`` lists them).
    max_gib : float, optional
        Memory ceiling (default 4 GiB): an oversized game is refused before
        it is allocated.
    max_work : int, optional
        Work budget of each method (states, placements, ...; counted, so the
        same answer on every machine; default :data:`cases.methods.DEFAULT_MAX_WORK`).
    time_limit : float, optional
        Seconds each method may take, only when asked for (the answer may
        then depend on the machine's load, and says so).
    verify : bool
        Also check the face product's strategies with :func:`solvers.verify_solution`.

    Returns
    -------
    Verdict

    Raises
    ------
    GameTooLargeError
        When a forced method's estimate is over the memory ceiling.
    MethodRefusedError
        When a forced method is not the kind's or refuses the case.
    InputError
        For a bad budget.

    Examples
    --------
    >>> from cases import get_world, paper_case
    >>> v = solve_case(get_world("paper-2d"), paper_case("static"))
    >>> v.winnable, v.worst_case_steps, v.steps_exact
    (True, 43, True)
    """
    from otg_games.progress import stage_progress

    budget = _budget(max_gib, max_work, time_limit)
    with stage_progress(f"solving {world.name} case {case.kind}") as stage:
        model = build_case(world, case)
        stage(f"solving the game ({method})")
        result = model.rules.solve_game(model, method=method, budget=budget)
        stage("checking the verdict")
        if verify and result.product is not None and result.product.solution is not None:
            product = result.product
            verify_solution(product.game, Reachability(product.encoding.target, 0), product.solution)
        return verdict_of(result, world, case)


def _budget(max_gib: float | None, max_work: int | None, time_limit: float | None) -> Budget:
    """The methods' budget from the API's arguments (validated)."""
    if max_gib is not None and not (isinstance(max_gib, (int, float)) and 0 < max_gib < 1e6):
        raise InputError(f"max_gib must be a positive number of GiB below 1e6, got {max_gib!r}")
    max_bytes = DEFAULT_MAX_BYTES if max_gib is None else int(max_gib * 1024**3)
    if max_bytes < 1:
        raise InputError(f"max_gib = {max_gib!r} is below one byte")
    return Budget(max_bytes=max_bytes, max_work=DEFAULT_MAX_WORK if max_work is None else max_work,
                  time_limit=time_limit)


def verdict_of(result: MethodResult, world: World, case: CaseSpec) -> Verdict:
    """The verdict of one method's result (what :func:`solve_case` returns for it).

    Parameters
    ----------
    result : MethodResult
        A solving method's answer.
    world : World
        The world it is for.
    case : CaseSpec
        The case it is for.

    Returns
    -------
    Verdict
    """
    winnable = result.winnable
    return Verdict(winnable=winnable, worst_case_steps=result.steps_upper if winnable else None,
                   steps_lower=result.steps_lower if winnable is not False else None,
                   steps_upper=result.steps_upper if winnable is not False else None,
                   vertices=result.vertices, edges=result.edges, build_seconds=result.build_seconds,
                   solve_seconds=result.solve_seconds, world=world.name, case=case.kind, method=result.method,
                   result=result, reason=result.reason, peak_mib=peak_mib())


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
    with atomic_path(path, "--export") as tmp:
        write_pgsolver(parity, priority, tmp)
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
    atomic_text(sol, "\n".join(lines) + "\n", "--export")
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

"""Is a case guaranteed solvable?  The attractor verdict with its witness."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from abstraction import GameEncoding
from cases import CaseSpec, World, build_game
from solvers import GameGraph, Reachability, Solution, solve_reachability, strategy_depth, verify_solution

__all__ = ["Verdict", "solve_case"]


@dataclass(frozen=True, eq=False)
class Verdict:
    """The answer to "can the robot always reach the goal?".

    Attributes
    ----------
    winnable : bool
        The planner wins the game from the start vertex.
    worst_case_steps : int or None
        Agent moves to the goal against the worst environment, following the
        attractor strategy (None when not winnable).
    vertices, edges : int
    build_seconds, solve_seconds : float
    game, encoding, solution : the game and both players' strategies.
    """

    winnable: bool
    worst_case_steps: int | None
    vertices: int
    edges: int
    build_seconds: float
    solve_seconds: float
    world: str
    case: str
    game: GameGraph = field(repr=False)
    encoding: GameEncoding = field(repr=False)
    solution: Solution = field(repr=False)
    depth: np.ndarray = field(repr=False)

    def summary(self) -> dict[str, Any]:
        return {
            "world": self.world, "case": self.case, "winnable": self.winnable,
            "worst_case_steps": self.worst_case_steps, "vertices": self.vertices, "edges": self.edges,
            "build_seconds": round(self.build_seconds, 6), "solve_seconds": round(self.solve_seconds, 6),
            "winning_start_cells": int(self.winning_cells().sum()),
        }

    def winning_cells(self, state: int | None = None, counter: int = 0) -> np.ndarray:
        """bool[n_cells]: cells from which the planner wins in env ``state`` (initial by default)."""
        enc = self.encoding
        s = enc.env.initial_state if state is None else state
        cells = enc.free_cells
        verts = enc.planner_vertex(cells, np.full(cells.shape, s), counter)
        out = np.zeros(enc.grid.n_cells, dtype=bool)
        out[cells] = self.solution.winner[verts] == 0
        return out

    def steps_map(self, state: int | None = None, counter: int = 0) -> np.ndarray:
        """int[n_cells]: worst-case agent moves from each cell (-1 where lost or blocked)."""
        enc = self.encoding
        s = enc.env.initial_state if state is None else state
        cells = enc.free_cells
        verts = enc.planner_vertex(cells, np.full(cells.shape, s), counter)
        out = np.full(enc.grid.n_cells, -1, dtype=np.int64)
        out[cells] = self.depth[verts]
        return out


def solve_case(world: World, case: CaseSpec, *, max_gib: float | None = None, verify: bool = False) -> Verdict:
    """Build the game of ``case`` on ``world`` and solve it by attractor computation.

    Parameters
    ----------
    max_gib : float, optional
        Memory ceiling for the game (default 4 GiB): an oversized game is
        refused before it is allocated.
    verify : bool
        Also check both strategies with :func:`solvers.verify_solution`.

    Examples
    --------
    >>> from cases import get_world, paper_case
    >>> v = solve_case(get_world("paper-2d"), paper_case("static"))
    >>> v.winnable, v.worst_case_steps
    (True, 43)
    """
    t0 = time.perf_counter()
    game, enc = build_game(world, case, max_gib=max_gib)
    t1 = time.perf_counter()
    solution = solve_reachability(game, enc.target, player=0)
    t2 = time.perf_counter()
    if verify:
        verify_solution(game, Reachability(enc.target, 0), solution)
    planner_vertices = np.zeros(game.n_vertices, dtype=bool)
    planner_vertices[: enc.n_planner] = True
    attr = attractor_from(solution)
    depth = strategy_depth(game, attr, counted=planner_vertices)
    start = enc.initial_vertex
    winnable = bool(solution.winner[start] == 0)
    return Verdict(
        winnable=winnable, worst_case_steps=int(depth[start]) if winnable else None,
        vertices=game.n_vertices, edges=game.n_edges, build_seconds=t1 - t0, solve_seconds=t2 - t1,
        world=world.name, case=case.kind, game=game, encoding=enc, solution=solution, depth=depth,
    )


def attractor_from(solution: Solution):
    """The planner's attractor (region, rank, strategy) carried by a reachability solution."""
    from solvers import Attractor

    return Attractor(region=solution.winner == 0, rank=solution.rank, strategy=solution.strategy[0], player=0)

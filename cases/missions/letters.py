"""The letters a mission reads: its base atoms (regions, events, goal, start, hit) at the explored game's vertices.

>>> # used by cases.missions.solve.solve_mission; see its tests
"""

from __future__ import annotations

import numpy as np

from abstraction.exploration import VERTEX_PLANNER, ExploredGame
from cases.missions.compile import CompiledMission

__all__ = ["letters_of", "mission_letters"]


def letters_of(model, rule, compiled: CompiledMission, cells: np.ndarray, words: np.ndarray, *,
               chunk: int = 4096) -> np.ndarray:
    """The base atoms (regions, events, goal, start, hit) of the robot on ``cells`` in environment states ``words``.

    Parameters
    ----------
    model : CaseModel
        The world and case.
    rule : object
        The explicit rule whose words these are.
    compiled : CompiledMission
        The mission.
    cells : int64[m]
        The robot's cells.
    words : uint64[m, n_words]
        The environment's states.
    chunk : int
        Distinct environment states rasterised at once (bounds the memory).

    Returns
    -------
    bool[m, n_base]

    Notes
    -----
    A mover event needs the rule's ``mover_occupancy`` (checked by :func:`solve_mission`).
    """
    world = model.world
    grid = world.grid
    mission = compiled.mission
    cells = np.asarray(cells, dtype=np.int64)
    out = np.zeros((cells.shape[0], len(compiled.base_atoms)), dtype=bool)
    if not cells.shape[0]:
        return out
    col = {name: k for k, name in enumerate(compiled.base_atoms)}
    for name, box in mission.regions.items():
        out[:, col[name]] = grid.blocked_by_boxes([box])[cells]
    out[:, col["goal"]] = cells == world.goal_cell
    out[:, col["start"]] = cells == world.start_cell
    uniq, which = np.unique(np.asarray(words, dtype=np.uint64).reshape(cells.shape[0], -1), axis=0,
                            return_inverse=True)
    which = which.reshape(-1)
    boxes = {name: grid.blocked_by_boxes([e.box]) for name, e in mission.events.items()}
    per_state = np.zeros((uniq.shape[0], len(mission.events)), dtype=bool)
    hit = np.zeros(cells.shape[0], dtype=bool)
    for lo in range(0, uniq.shape[0], chunk):
        part = uniq[lo : lo + chunk]
        occ = np.asarray(rule.occupancy(part), dtype=bool)
        sel = np.flatnonzero((which >= lo) & (which < lo + part.shape[0]))
        hit[sel] = occ[which[sel] - lo, cells[sel]]
        for k, (name, e) in enumerate(mission.events.items()):
            if e.what == "obstacle":
                per_state[lo : lo + part.shape[0], k] = (occ & boxes[name]).any(axis=1)
            else:
                mine = np.asarray(rule.mover_occupancy(part, e.mover), dtype=bool)
                per_state[lo : lo + part.shape[0], k] = ~(mine & ~boxes[name]).any(axis=1)
    out[:, col["hit"]] = hit
    for k, name in enumerate(mission.events):
        out[:, col[name]] = per_state[which, k]
    return out


def mission_letters(model, rule, explored: ExploredGame, compiled: CompiledMission, *, chunk: int = 4096
                    ) -> np.ndarray:
    """The base atoms of every explored planner vertex (:func:`letters_of` on their cells and words).

    Parameters
    ----------
    model : CaseModel
        The world and case.
    rule : object
        The explicit rule the game was explored with.
    explored : ExploredGame
        The game.
    compiled : CompiledMission
        The mission.
    chunk : int
        Distinct environment states rasterised at once (bounds the memory).

    Returns
    -------
    bool[n_explored, n_base]
    """
    n = explored.n_vertices
    out = np.zeros((n, len(compiled.base_atoms)), dtype=bool)
    ids = np.flatnonzero(explored.kind(np.arange(n)) == VERTEX_PLANNER)
    out[ids] = letters_of(model, rule, compiled, explored.cell(ids), explored.words(ids), chunk=chunk)
    return out

"""The product of a scenario's explicit game with a mission's monitor: the game a mission is solved on.

The scenario's game (:func:`abstraction.explore_game`, explored from the
start with no goal: every play is infinite) has a planner vertex for every
step of the robot (its cell, the schedule's phase, the environment's words)
and environment vertices for the changes.  The product pairs every vertex
with the monitor's state (:class:`cases.missions.compile.CompiledMission`):

* a **reading** is a product vertex over a planner vertex: the monitor has
  read that step's letter (the base atoms of the vertex, and the inputs);
* a product vertex over an environment vertex carries the state of the last
  reading (nothing is read in the middle of a change);
* with inputs, an **input vertex** (the environment's) precedes every
  reading: the environment chooses the inputs' valuation there;
* two sinks: a reading at which a guarantee's initial or safety condition
  fails goes to the robot's loss (a planner vertex with no move), one at
  which an assumption's fails goes to the environment's (an environment
  vertex with no move); the environment's failure counts first.

Only what is reachable from the initial reading is built: a breadth-first
search one layer at a time over rows ``(vertex, state, tag)`` in a
:class:`abstraction.rowtable.RowTable`, vectorised over each layer.  Its work
is counted in product vertices (the budget), never in seconds.

>>> # built by cases.missions.solve.solve_mission; see its tests
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from abstraction.exploration import VERTEX_PLANNER, ExploredGame
from abstraction.rowtable import RowTable
from cases.missions.compile import CompiledMission
from solvers import GameGraph
from solvers._kernels import expand_ranges

__all__ = ["MissionProduct", "build_mission_product", "ProductBudgetExceeded", "ROBOT_LOSES", "ENV_LOSES",
           "TAG_VERTEX", "TAG_INPUT", "PRODUCT_BYTES_PER_VERTEX"]

#: Bytes per product vertex while building and solving it (rows, hash table, edges, the solver's arrays).
PRODUCT_BYTES_PER_VERTEX = 400
#: The two sinks' ids.
ROBOT_LOSES, ENV_LOSES = 0, 1
#: Row tags: a product vertex over a game vertex, or an input vertex before a reading.
TAG_VERTEX, TAG_INPUT = 0, 1
_SINKS = 2


class ProductBudgetExceeded(RuntimeError):
    """The product passed its budget of vertices.

    Parameters
    ----------
    found : int
        Product vertices found when it stopped.
    budget : int
        The budget.
    """

    def __init__(self, found: int, budget: int) -> None:
        super().__init__(f"the mission's product game passed its budget of {budget:,} vertices ({found:,} found)")
        self.found, self.budget = found, budget


@dataclass(frozen=True, eq=False)
class MissionProduct:
    """The product game (module docstring).

    Attributes
    ----------
    game : GameGraph
        Owner 0 the robot; ids 0 and 1 are the sinks.
    vertex : int64[N]
        The explored game's vertex under each product vertex (-1 for the sinks).
    state : int64[N]
        The monitor's state (after the last reading; before it, at an input vertex).
    tag : int8[N]
        :data:`TAG_VERTEX` or :data:`TAG_INPUT` (-1 for the sinks).
    reading : bool[N]
        The product vertices that are readings.
    initial : int
        The first product vertex (the initial reading, or its input vertex).
    table : RowTable
        Finds the product vertex of a row ``(vertex, state, tag)``.
    explored : ExploredGame
    compiled : CompiledMission
    letters : bool[n_explored, n_base]
        The base atoms of every explored vertex (planner vertices only).
    """

    game: GameGraph
    vertex: np.ndarray = field(repr=False)
    state: np.ndarray = field(repr=False)
    tag: np.ndarray = field(repr=False)
    reading: np.ndarray = field(repr=False)
    initial: int
    table: RowTable = field(repr=False)
    explored: ExploredGame = field(repr=False)
    compiled: CompiledMission = field(repr=False)
    letters: np.ndarray = field(repr=False)

    @property
    def n_vertices(self) -> int:
        """Product vertices, the sinks included."""
        return self.game.n_vertices

    def justice(self, side: str) -> list[np.ndarray]:
        """The justice sets of ``side`` over the product (readings only).

        Parameters
        ----------
        side : {"assumption", "guarantee"}
            Which side.

        Returns
        -------
        list of bool[N]
        """
        ids = np.flatnonzero(self.reading)
        sets = self.compiled.justice(side, self.state[ids], self.letters[self.vertex[ids]])
        out = []
        for s in sets:
            mask = np.zeros(self.n_vertices, dtype=bool)
            mask[ids[s]] = True
            out.append(mask)
        return out

    def persist_fails(self) -> np.ndarray:
        """bool[N]: the readings at which some ``F G p`` guarantee's ``p`` fails.

        Returns
        -------
        bool[N]
        """
        ids = np.flatnonzero(self.reading)
        ok = self.compiled.persist(self.state[ids], self.letters[self.vertex[ids]])
        mask = np.zeros(self.n_vertices, dtype=bool)
        mask[ids[~ok]] = True
        return mask

    def find(self, vertex: int, state: int, tag: int = TAG_VERTEX) -> int:
        """The product vertex of a row (-1 if the product never reached it).

        Parameters
        ----------
        vertex : int
            The explored vertex.
        state : int
            The monitor's state.
        tag : int
            :data:`TAG_VERTEX` or :data:`TAG_INPUT`.

        Returns
        -------
        int
        """
        found = int(self.table.find(_rows(np.array([vertex]), np.array([state]), np.array([tag])))[0])
        return found if found < 0 else found + _SINKS


def _rows(vertex: np.ndarray, state: np.ndarray, tag: np.ndarray) -> np.ndarray:
    rows = np.empty((vertex.shape[0], 2), dtype=np.uint64)
    rows[:, 0] = (np.asarray(vertex, dtype=np.uint64) << np.uint64(1)) | np.asarray(tag, dtype=np.uint64)
    rows[:, 1] = np.asarray(state, dtype=np.uint64)
    return rows


def build_mission_product(explored: ExploredGame, letters: np.ndarray, compiled: CompiledMission, *,
                          max_vertices: int) -> MissionProduct:
    """Build the reachable product of ``explored`` and ``compiled``'s monitor (module docstring).

    Parameters
    ----------
    explored : ExploredGame
        The scenario's game, explored with no goal.
    letters : bool[n_explored, n_base]
        Base atoms of every explored planner vertex.
    compiled : CompiledMission
        The mission.
    max_vertices : int
        Budget of product vertices.

    Returns
    -------
    MissionProduct

    Raises
    ------
    ProductBudgetExceeded
        Past the budget.
    """
    g = explored.game
    kind = explored.kind(np.arange(g.n_vertices))
    n_inputs = len(compiled.inputs)
    valuations = np.arange(1 << n_inputs, dtype=np.int64)
    table = RowTable(2)
    src_parts: list[np.ndarray] = []
    dst_parts: list[np.ndarray] = []

    def read(w: np.ndarray, q: np.ndarray, inputs: np.ndarray | None) -> np.ndarray:
        """Product ids of readings of explored planner vertices ``w`` from states ``q`` (sinks where failing)."""
        q_new, robot, env = compiled.read(q, letters[w], inputs)
        ids = np.where(env, ENV_LOSES, ROBOT_LOSES).astype(np.int64)
        ok = np.flatnonzero(~robot & ~env)
        ids[ok] = table.add(_rows(w[ok], q_new[ok], np.zeros(ok.shape[0], np.int64))) + _SINKS
        return ids

    def arrive(w: np.ndarray, q: np.ndarray) -> np.ndarray:
        """Product ids on arriving at explored vertices ``w`` with states ``q`` (before any reading)."""
        out = np.empty(w.shape[0], dtype=np.int64)
        reads = kind[w] == VERTEX_PLANNER
        passing = np.flatnonzero(~reads)
        out[passing] = table.add(_rows(w[passing], q[passing], np.zeros(passing.shape[0], np.int64))) + _SINKS
        at = np.flatnonzero(reads)
        if n_inputs:
            out[at] = table.add(_rows(w[at], q[at], np.full(at.shape[0], TAG_INPUT))) + _SINKS
        else:
            out[at] = read(w[at], q[at], None)
        return out

    initial = int(arrive(np.array([explored.initial], dtype=np.int64), np.array([compiled.initial_state]))[0])
    done = 0
    while done < len(table):
        stop = len(table)
        rows = table.rows[done:stop]
        ids = np.arange(done, stop, dtype=np.int64) + _SINKS
        v = (rows[:, 0] >> np.uint64(1)).astype(np.int64)
        tag = (rows[:, 0] & np.uint64(1)).astype(np.int64)
        q = rows[:, 1].astype(np.int64)
        inp = np.flatnonzero(tag == TAG_INPUT)
        if inp.shape[0]:
            k = valuations.shape[0]
            parent = np.repeat(inp, k)
            children = read(v[parent], q[parent], np.tile(valuations, inp.shape[0]))
            src_parts.append(ids[parent])
            dst_parts.append(children)
        at = np.flatnonzero(tag == TAG_VERTEX)
        if at.shape[0]:
            positions, lengths = expand_ranges(g.indptr, v[at])
            parent = np.repeat(at, lengths)
            w = g.indices[positions].astype(np.int64)
            children = arrive(w, q[parent])
            src_parts.append(ids[parent])
            dst_parts.append(children)
        done = stop
        if len(table) + _SINKS > max_vertices:
            raise ProductBudgetExceeded(len(table) + _SINKS, max_vertices)
    n = len(table) + _SINKS
    rows = table.rows
    vertex = np.concatenate([[-1, -1], (rows[:, 0] >> np.uint64(1)).astype(np.int64)])
    tag = np.concatenate([[-1, -1], (rows[:, 0] & np.uint64(1)).astype(np.int8)]).astype(np.int8)
    state = np.concatenate([[0, 0], rows[:, 1].astype(np.int64)])
    owner = np.empty(n, dtype=np.int8)
    owner[ROBOT_LOSES], owner[ENV_LOSES] = 0, 1
    body = vertex[_SINKS:]
    owner[_SINKS:] = np.where(tag[_SINKS:] == TAG_INPUT, 1, g.owner[body])
    reading = np.zeros(n, dtype=bool)
    reading[_SINKS:] = (tag[_SINKS:] == TAG_VERTEX) & (kind[body] == VERTEX_PLANNER)
    src = np.concatenate(src_parts) if src_parts else np.zeros(0, np.int64)
    dst = np.concatenate(dst_parts) if dst_parts else np.zeros(0, np.int64)
    game = GameGraph.from_edges(owner, src, dst)
    return MissionProduct(game=game, vertex=vertex, state=state, tag=tag, reading=reading, initial=initial,
                          table=table, explored=explored, compiled=compiled, letters=letters)

"""The game face of every case: all moves the environment *could* make.

Each case becomes an :class:`abstraction.EnvModel` that over-approximates
its simulator (DESIGN.md, "The cases: two faces each"):

* static — one value, no moves;
* 1 — value 0 is "before the change"; from it the environment may pick any
  placement of up to ``count`` cells of R (start, goal and static cells
  excluded); a placement then stays for good;
* 2a — any placement of up to ``count`` cells of R, afresh every period
  (memoryless: the draw ignores the old placement);
* 2b — monotone growth inside R: up to ``count`` new cells a period, at
  most ``max_total`` in all;
* 3 — the same growth anywhere in X but the start and goal cells (the
  agent's own cell is excluded by the no-move-onto-the-agent rule; the
  real rule, "off the covered path", is stronger, so this is a superset);
* 4 — per mover, the anchor cell (the cell holding the box's lower corner)
  moves by any offset the continuous step can cause; the footprint is
  every cell the box can touch from anywhere in its anchor cell, the core
  the cells it covers from everywhere in it.  Anchors whose core meets a
  static obstacle or the goal are left out (the simulator never goes
  there); the initial anchor is always kept.

:func:`abstract_state` maps a simulator state to its game state, which is
how :func:`cases.check_case` tests the over-approximation.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from abstraction import EnvComponent, EnvModel, GameTooLargeError, InputError
from cases.models import CaseModel, EnvState

__all__ = ["game_face", "abstract_state", "count_subsets", "count_growth_moves", "MAX_ENV_STATES", "MAX_ENV_MOVES"]

#: Refuse environment models with more states than this (before enumerating).
MAX_ENV_STATES = 2_000_000
#: ... or with more environment moves than this (cases 2b and 3 enumerate them).
MAX_ENV_MOVES = 3_000_000


def count_subsets(n: int, k: int) -> int:
    """Number of subsets of an n-set with at most k elements."""
    return sum(math.comb(n, j) for j in range(min(n, k) + 1))


def count_growth_moves(n: int, per_change: int, cap: int) -> int:
    """Moves of the accumulating environment: from each set of j <= cap cells,
    every way to add up to min(per_change, cap - j) of the other n - j."""
    return sum(math.comb(n, j) * sum(math.comb(n - j, i) for i in range(min(per_change, cap - j) + 1))
               for j in range(min(n, cap) + 1))


def _placement_cells(model: CaseModel) -> np.ndarray:
    """Cells where a case 1-3 obstacle may appear (start, goal, static excluded)."""
    return np.flatnonzero(model.region_cells & ~model.protected)


def _too_many(n_states: int, what: str, hint: str) -> None:
    if n_states > MAX_ENV_STATES:
        raise GameTooLargeError(
            f"{what} gives {n_states:,} environment states (limit {MAX_ENV_STATES:,}); {hint}"
        )


def _subsets(cells: np.ndarray, max_size: int) -> list[tuple[int, ...]]:
    out: list[tuple[int, ...]] = []
    for size in range(max_size + 1):
        out.extend(itertools.combinations(cells.tolist(), size))
    return out


#: The label of case 1's value 0, the environment before its one change.
BEFORE_CHANGE = "before the change"


def _set_component(name: str, sets: list[tuple[int, ...]], n_cells: int, succ: list[list[int]] | None,
                   memoryless: bool, labels: list | None = None) -> EnvComponent:
    occ = np.zeros((len(sets), n_cells), dtype=bool)
    rows = np.repeat(np.arange(len(sets)), [len(s) for s in sets])
    cols = np.fromiter(itertools.chain.from_iterable(sets), dtype=np.int64, count=rows.shape[0])
    occ[rows, cols] = True
    if memoryless:
        indptr = np.array([0, len(sets)] + [len(sets)] * (len(sets) - 1), dtype=np.int64)
        indices = np.arange(len(sets), dtype=np.int64)
    else:
        indptr = np.concatenate([[0], np.cumsum([len(x) for x in succ])]).astype(np.int64)
        indices = np.fromiter(itertools.chain.from_iterable(succ), dtype=np.int64, count=int(indptr[-1]))
    return EnvComponent(name=name, occupancy=occ, core=occ.copy(), succ_indptr=indptr, succ_indices=indices,
                        memoryless=memoryless, labels=sets if labels is None else labels)


def _growth_successors(sets: list[tuple[int, ...]], cells: np.ndarray, per_change: int, cap: int) -> list[list[int]]:
    index = {s: i for i, s in enumerate(sets)}
    pool = cells.tolist()
    succ = []
    for s in sets:
        rest = [c for c in pool if c not in s]
        room = min(per_change, cap - len(s))
        nxt = []
        for size in range(room + 1):
            for extra in itertools.combinations(rest, size):
                nxt.append(index[tuple(sorted(s + extra))])
        succ.append(nxt)
    return succ


def _mover_component(model: CaseModel, i: int) -> EnvComponent:
    grid = model.grid
    spec = model.spec.movers[i]
    w = grid.cell_width
    size = spec.box[:, 1] - spec.box[:, 0]
    lo_min = spec.region[:, 0]
    lo_max = spec.region[:, 1] - size
    first = np.floor((lo_min - grid.lo) / w + 1e-9).astype(np.int64)
    last = np.floor((lo_max - grid.lo) / w + 1e-9).astype(np.int64)
    ranges = [np.arange(a, b + 1) for a, b in zip(first, last)]
    anchors = np.array(list(itertools.product(*ranges)), dtype=np.int64).reshape(-1, grid.ndim)
    cell_lo = grid.lo + anchors * w
    l1 = np.maximum(cell_lo, lo_min)
    l2 = np.minimum(cell_lo + w, lo_max)
    footprint = np.zeros((anchors.shape[0], grid.n_cells), dtype=bool)
    core = np.zeros_like(footprint)
    for a in range(anchors.shape[0]):
        footprint[a] = grid.blocked_by_boxes([np.stack([l1[a], l2[a] + size], axis=1)])
        if np.all(l2[a] < l1[a] + size - 1e-12):
            core[a] = grid.blocked_by_boxes([np.stack([l2[a], l1[a] + size], axis=1)])
    initial = tuple(np.floor((spec.box[:, 0] - grid.lo) / w + 1e-9).astype(np.int64).tolist())
    is_initial = np.all(anchors == np.asarray(initial), axis=1)
    keep = ~(core & model.world.static_blocked[None, :]).any(axis=1) & ~core[:, model.world.goal_cell]
    keep |= is_initial
    anchors, footprint, core = anchors[keep], footprint[keep], core[keep]
    # transitions: anchor + offset, for offsets within ceil(step / w) per axis
    reach = np.ceil(spec.step / w - 1e-9).astype(np.int64)
    offs = np.array(list(itertools.product(*[np.arange(-r, r + 1) for r in reach])), dtype=np.int64)
    lookup = {tuple(a): j for j, a in enumerate(anchors.tolist())}
    succ = []
    for a in anchors.tolist():
        succ.append([lookup[t] for t in map(tuple, (np.asarray(a) + offs).tolist()) if t in lookup])
    indptr = np.concatenate([[0], np.cumsum([len(x) for x in succ])]).astype(np.int64)
    indices = np.fromiter(itertools.chain.from_iterable(succ), dtype=np.int64, count=int(indptr[-1]))
    return EnvComponent(name=f"mover {i}", occupancy=footprint, core=core, succ_indptr=indptr,
                        succ_indices=indices, labels=[tuple(a) for a in anchors.tolist()])


def game_face(model: CaseModel) -> EnvModel:
    """The environment model (game face) of a case on its world.

    Raises
    ------
    GameTooLargeError
        When the environment alone has more than :data:`MAX_ENV_STATES`
        states (checked by counting, before enumerating).

    Examples
    --------
    >>> from cases import build_case, get_world, paper_case
    >>> env = game_face(build_case(get_world("paper-2d"), paper_case("2a", count=1)))
    >>> env.n_states, env.components[0].memoryless      # {} and 40 single cells of R
    (41, True)
    """
    n_cells = model.grid.n_cells
    spec = model.spec
    kind = spec.kind
    if kind == "static":
        comp = EnvComponent("static", np.zeros((1, n_cells), bool), np.zeros((1, n_cells), bool),
                            np.array([0, 1], np.int64), np.array([0], np.int64), labels=[()])
        return EnvModel((comp,), (0,), n_cells)
    if kind == "4":
        comps = tuple(_mover_component(model, i) for i in range(len(spec.movers)))
        n_states = int(np.prod([c.n_values for c in comps]))
        _too_many(n_states, f"{len(comps)} movers", "use fewer movers or smaller regions")
        initial = tuple(_mover_value(model, comps[i], spec.movers[i].box) for i in range(len(comps)))
        return EnvModel(comps, initial, n_cells)
    cells = _placement_cells(model)
    if kind in ("1", "2a"):
        n_states = count_subsets(cells.shape[0], spec.count) + (1 if kind == "1" else 0)
        _too_many(n_states, f"case {kind} with count = {spec.count} over {cells.shape[0]} cells",
                  "lower count or use a smaller region")
        sets = _subsets(cells, spec.count)
        if kind == "2a":
            return EnvModel((_set_component("placement", sets, n_cells, None, True),), (0,), n_cells)
        values = [()] + sets  # value 0: before the change (no cells yet)
        succ = [list(range(1, len(values)))] + [[i] for i in range(1, len(values))]
        comp = _set_component("placement", values, n_cells, succ, False, labels=[BEFORE_CHANGE] + sets)
        return EnvModel((comp,), (0,), n_cells)
    # 2b and 3 accumulate
    if kind == "3":
        cells = np.flatnonzero(~model.protected)
    n_states = count_subsets(cells.shape[0], spec.max_total)
    hint = "lower max_total (and count), or use a smaller region or a coarser h"
    _too_many(n_states, f"case {kind} with max_total = {spec.max_total} over {cells.shape[0]} cells", hint)
    n_moves = count_growth_moves(cells.shape[0], spec.count, spec.max_total)
    if n_moves > MAX_ENV_MOVES:
        raise GameTooLargeError(
            f"case {kind} with count = {spec.count}, max_total = {spec.max_total} over {cells.shape[0]} cells "
            f"gives {n_moves:,} environment moves (limit {MAX_ENV_MOVES:,}); {hint}")
    sets = _subsets(cells, spec.max_total)
    succ = _growth_successors(sets, cells, spec.count, spec.max_total)
    return EnvModel((_set_component("accumulated", sets, n_cells, succ, False),), (0,), n_cells)


def _mover_value(model: CaseModel, comp: EnvComponent, box: np.ndarray) -> int:
    grid = model.grid
    anchor = tuple(np.floor((box[:, 0] - grid.lo) / grid.cell_width + 1e-9).astype(np.int64).tolist())
    try:
        return comp.value_of(anchor)
    except InputError:
        raise InputError(f"{comp.name}: box {box.tolist()} lies outside its game abstraction") from None


def abstract_state(model: CaseModel, env: EnvModel, state: EnvState) -> int:
    """The game state that abstracts a simulator state."""
    kind = model.kind
    if kind == "static":
        return 0
    if kind == "4":
        values = [_mover_value(model, comp, state.movers[i]) for i, comp in enumerate(env.components)]
        return int(env.encode(values))
    if kind == "1" and state.changes == 0:
        return env.components[0].value_of(BEFORE_CHANGE)
    return env.components[0].value_of(tuple(sorted(int(c) for c in state.cells)))

"""Case 4's game faces: each mover's anchors, their footprints and cores, coarse or refined.

Per mover, the *anchor* is the cell (or a finer box, after refinement) that
holds the box's lower corner.  An anchor moves by any offset the
continuous step can cause; its footprint is every cell the box can touch
from anywhere in the anchor, its core the cells it covers from everywhere
in it.  Anchors whose core meets a static obstacle or the goal are left out
(the simulator never goes there); the initial anchor is always kept.

A face over-approximates the movers (its footprints are unions); the
anchors of the *step face* divide every mover's step (the paper's y step is
half a cell: its anchors are half a cell tall), so no play of it needs a
move the step cannot make.  Each component carries its own anchor widths
and refinement level (:class:`MoverComponent`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from abstraction import EnvComponent, EnvModel, InputError, estimate_product_size
from cases.kinds.placements import too_many_states

__all__ = ["MoverComponent", "MAX_REFINEMENTS", "anchor_widths", "anchor_range", "mover_component", "anchor_face",
           "anchor_value", "can_halve", "step_refinement", "step_face_fits", "step_face_bytes", "gap_face"]

#: How many times a mover's anchors may be halved.
MAX_REFINEMENTS = 3


@dataclass(frozen=True, eq=False)
class MoverComponent(EnvComponent):
    """One mover's component of a case-4 face: its anchors, with the widths they were built at.

    Attributes
    ----------
    width : float[n]
        The anchor width per axis (one cell before refinement).
    level : int
        Halvings of the axes its step does not fill.
    """

    width: np.ndarray = field(default=None, repr=False)
    level: int = 0


def anchor_widths(model, i: int, level: int) -> np.ndarray:
    """Anchor widths of mover i after ``level`` halvings of the axes its step does not fill.

    Parameters
    ----------
    model : CaseModel
        The world and case.
    i : int
        The mover.
    level : int
        Halvings.

    Returns
    -------
    float[n]
    """
    w = np.full(model.world.ndim, model.grid.cell_width)
    step = model.spec.movers[i].step
    for _ in range(level):
        ratio = step / w
        fine = np.abs(ratio - np.round(ratio)) > 1e-9
        w = np.where(fine, w / 2, w)
    return w


def anchor_range(model, i: int, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The first and last anchor index per axis of mover i's lower corner, for anchor widths ``w``.

    Parameters
    ----------
    model : CaseModel
        The world and case.
    i : int
        The mover.
    w : float[n]
        Anchor widths.

    Returns
    -------
    first, last : int64[n]
    """
    grid, spec = model.grid, model.spec.movers[i]
    size = spec.box[:, 1] - spec.box[:, 0]
    first = np.floor((spec.region[:, 0] - grid.lo) / w + 1e-9).astype(np.int64)
    last = np.floor((spec.region[:, 1] - size - grid.lo) / w + 1e-9).astype(np.int64)
    return first, np.maximum(last, first)


def mover_component(model, i: int, level: int = 0, off: tuple[int, ...] = ()) -> MoverComponent:
    """Mover i's component with ``level`` halvings, its footprints off the cells ``off``.

    Parameters
    ----------
    model : CaseModel
        The world and case.
    i : int
        The mover.
    level : int
        Halvings of its anchors.
    off : tuple of int
        Cells the simulator's mover never takes (the covered start, the goal).

    Returns
    -------
    MoverComponent
    """
    grid = model.grid
    spec = model.spec.movers[i]
    w = anchor_widths(model, i, level)
    size = spec.box[:, 1] - spec.box[:, 0]
    lo_min = spec.region[:, 0]
    lo_max = spec.region[:, 1] - size
    first, last = anchor_range(model, i, w)
    shape = tuple(int(s) for s in last - first + 1)
    anchors = np.stack(np.unravel_index(np.arange(int(np.prod(shape))), shape), axis=-1) + first
    cell_lo = grid.lo + anchors * w
    l1 = np.maximum(cell_lo, lo_min)
    l2 = np.minimum(cell_lo + w, lo_max)
    footprint = grid.cells_of_each_box(l1, l2 + size)
    has_core = np.all(l2 < l1 + size - 1e-12, axis=1)
    core = np.zeros_like(footprint)
    core[has_core] = grid.cells_of_each_box(l2[has_core], (l1 + size)[has_core])
    initial = np.floor((spec.box[:, 0] - grid.lo) / w + 1e-9).astype(np.int64)
    is_initial = np.all(anchors == initial, axis=1)
    keep = ~(core & model.world.static_blocked[None, :]).any(axis=1) & ~core[:, model.world.goal_cell]
    keep |= is_initial
    anchors, footprint, core = anchors[keep], footprint[keep], core[keep]
    footprint[:, list(off)] = False
    core[:, list(off)] = False
    # transitions: anchor + offset, for offsets within ceil(step / w) per axis (a dense index of the kept ones)
    index = np.full(shape, -1, dtype=np.int64)
    index[tuple((anchors - first).T)] = np.arange(anchors.shape[0])
    reach = np.minimum(np.ceil(np.minimum(spec.step / w, shape) - 1e-9), np.asarray(shape) - 1).astype(np.int64)
    offs = np.stack(np.meshgrid(*[np.arange(-r, r + 1) for r in reach], indexing="ij"), axis=-1).reshape(-1, grid.ndim)
    dest = (anchors - first)[:, None, :] + offs[None, :, :]
    inside = np.all((dest >= 0) & (dest < np.asarray(shape)), axis=2)
    target = np.where(inside, index[tuple(np.clip(dest, 0, np.asarray(shape) - 1).transpose(2, 0, 1))], -1)
    ok = target >= 0
    indptr = np.concatenate([[0], np.cumsum(ok.sum(axis=1))]).astype(np.int64)
    return MoverComponent(name=f"mover {i}", occupancy=footprint, core=core, succ_indptr=indptr,
                          succ_indices=target[ok].astype(np.int64), labels=[tuple(a) for a in anchors.tolist()],
                          width=w, level=int(level))


def anchor_value(model, comp: MoverComponent, box: np.ndarray) -> int:
    """The value of a concrete box on a mover's component (its anchor, by the face's own widths).

    Parameters
    ----------
    model : CaseModel
        The world and case.
    comp : MoverComponent
        The mover's component.
    box : float[n, 2]
        The box.

    Returns
    -------
    int

    Raises
    ------
    InputError
        When the box lies outside the component's anchors.
    """
    grid = model.grid
    anchor = tuple(np.floor((box[:, 0] - grid.lo) / comp.width + 1e-9).astype(np.int64).tolist())
    try:
        return comp.value_of(anchor)
    except InputError:
        raise InputError(f"{comp.name}: box {np.asarray(box).tolist()} lies outside its game abstraction") from None


def anchor_face(model, levels: tuple[int, ...] | None = None, off: tuple[int, ...] = (), *,
                check: bool = True) -> EnvModel:
    """The movers' components at ``levels`` halvings (coarse by default), started at their boxes' anchors.

    Parameters
    ----------
    model : CaseModel
        The world and case.
    levels : tuple of int, optional
        Halvings per mover.
    off : tuple of int
        Cells no footprint takes.
    check : bool
        Refuse too many joint anchors (a product game would enumerate them;
        the route methods read the movers one at a time and do not).

    Returns
    -------
    EnvModel

    Raises
    ------
    GameTooLargeError
        When the joint anchors are too many (before the face is built).
    """
    movers = model.spec.movers
    levels = (0,) * len(movers) if levels is None else tuple(levels)
    counts = [int(np.prod(np.maximum(last - first + 1, 1))) for first, last in
              (anchor_range(model, i, anchor_widths(model, i, lv)) for i, lv in enumerate(levels))]
    if check:
        too_many_states(int(np.prod(np.asarray(counts, dtype=object))), f"{len(movers)} movers",
                        "use fewer movers or smaller regions")
    comps = tuple(mover_component(model, i, lv, off) for i, lv in enumerate(levels))
    initial = tuple(anchor_value(model, c, m.box) for c, m in zip(comps, movers))
    return EnvModel(comps, initial, model.grid.n_cells)


def can_halve(model, i: int, level: int) -> bool:
    """Whether one more halving changes mover i's anchors (its step is not yet whole anchors; within the cap).

    Parameters
    ----------
    model : CaseModel
        The world and case.
    i : int
        The mover.
    level : int
        Its halvings so far.

    Returns
    -------
    bool
    """
    return level < MAX_REFINEMENTS and not np.allclose(anchor_widths(model, i, level + 1),
                                                       anchor_widths(model, i, level))


def step_refinement(model) -> tuple[int, ...]:
    """Per mover, the halvings after which its step is a whole number of anchors on every axis.

    On that face no play needs a move the mover's step cannot make (capped
    at :data:`MAX_REFINEMENTS`).

    Parameters
    ----------
    model : CaseModel
        The world and case.

    Returns
    -------
    tuple of int

    Examples
    --------
    >>> from cases import build_case, get_world, paper_case
    >>> step_refinement(build_case(get_world("paper-2d"), paper_case("4")))   # the y step is half a cell
    (1, 1)
    """
    levels = []
    for i in range(len(model.spec.movers)):
        level = 0
        while can_halve(model, i, level):
            level += 1
        levels.append(level)
    return tuple(levels)


def step_face_bytes(model) -> int:
    """The bytes of the step face's footprints and cores alone (known before they are built).

    Parameters
    ----------
    model : CaseModel
        The world and case.

    Returns
    -------
    int
        The largest mover's.
    """
    largest = 0
    for i, level in enumerate(step_refinement(model)):
        first, last = anchor_range(model, i, anchor_widths(model, i, level))
        values = int(np.prod(np.maximum(last - first + 1, 0)))
        largest = max(largest, 2 * values * model.grid.n_cells)
    return largest


def step_face_fits(model, coarse: EnvModel, max_bytes: int) -> bool:
    """Whether the product on the step face fits: the coarse face's estimate times the movers' growth.

    Parameters
    ----------
    model : CaseModel
        The world and case.
    coarse : EnvModel
        The coarse face.
    max_bytes : int
        The memory ceiling.

    Returns
    -------
    bool
    """
    world = model.world
    growth = 1.0  # of the environment states: each mover's anchors, before the static ones are left out
    for i, level in enumerate(step_refinement(model)):
        counts = [np.prod(last - first + 1) for first, last in
                  (anchor_range(model, i, anchor_widths(model, i, lv)) for lv in (0, level))]
        growth *= float(counts[1]) / float(counts[0])
    estimate = estimate_product_size(coarse, world.grid, world.static_blocked, model.spec.period).bytes
    return estimate * growth <= max_bytes


def gap_face(model) -> EnvModel:
    """The face the route methods play on: each mover on its step face, its footprints off the start and goal.

    Parameters
    ----------
    model : CaseModel
        The world and case.

    Returns
    -------
    EnvModel
    """
    world = model.world
    return anchor_face(model, step_refinement(model), (world.start_cell, world.goal_cell), check=False)

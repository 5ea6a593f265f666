"""Case 4: obstacles move adversarially (the paper's movers): the kind's rules.

Simulator: every mover takes a uniform random step within ``step`` (per
axis in [-step, step]) staying inside its region, off static obstacles,
off the covered path (the robot's cell included) and off the goal cell; a
step that breaks a rule is redrawn up to :data:`MOVER_RETRIES` times, then
the mover stays.  Choice (not fixed by the paper): movers keep off the goal
cell, as appearing obstacles do; otherwise a mover could park on the goal
for ever.  One legality test serves the simulator, the replays and the
exact positions: :func:`cases.kinds.case4.lattice.box_is_legal`.

Faces (:mod:`cases.kinds.case4.faces`): per mover its anchors, footprints
and cores; a joint move is one choice per mover.  The explicit game plays
the exact positions (:mod:`cases.kinds.case4.lattice`).

Replay of a face play: every anchor is realised by a concrete box inside
it that the simulator could reach (within the step, inside the region,
off the banned cells), its anchor read back by the face's own rounding; a
play that needs an unreachable anchor is spurious
(:class:`cases.violations.UnreachablePosition`), and refinement halves that
mover's anchors along every axis its step does not fill (:meth:`Case4.refine`).
"""

from __future__ import annotations

import numpy as np

from abstraction import EnvModel, InputError, check_box
from cases.env_state import EnvState
from cases.kinds.base import CaseKind, ReplayStep, box_inside
from cases.kinds.case4.faces import anchor_face, anchor_value, can_halve, step_face_fits, step_refinement
from cases.kinds.case4.lattice import MoverRule, box_is_legal, mover_lattice
from cases.kinds.registry import register_case_kind
from cases.spec import MoverSpec
from cases.violations import NoFreePosition, UnreachablePosition, Violation

__all__ = ["Case4", "MOVER_RETRIES", "default_step"]

#: Redraws of an illegal case-4 step before the mover stays put.
MOVER_RETRIES = 10

_TOL = 1e-9


def default_step(world) -> np.ndarray:
    """Our default step (the paper's distortion x += 2 U[-h, h], y += U[-h, h]): 2D [2h, h], 3D [h, h, h].

    Parameters
    ----------
    world : World
        The world.

    Returns
    -------
    float[n]
    """
    h = world.grid.h
    return np.array([2 * h, h]) if world.ndim == 2 else np.array([h, h, h])


def _banned(model, history) -> np.ndarray:
    """Cells no mover may block: static obstacles, the goal, the covered path (the robot's cell included)."""
    banned = model.world.static_blocked.copy()
    banned[np.asarray(list(history), dtype=np.int64)] = True
    banned[model.world.goal_cell] = True
    return banned


class Case4(CaseKind):
    """Case 4 (see the module docstring).

    Examples
    --------
    >>> from cases import build_case, get_world, paper_case
    >>> model = build_case(get_world("paper-2d"), paper_case("4"))
    >>> [c.name for c in model.rules.game_face(model).components]
    ['mover 0', 'mover 1']
    """

    name = "4"
    title = "case 4"
    parameters = frozenset({"movers"})
    methods = ("explicit", "outrun", "wait-frozen", "gap-routes", "joint-routes", "fenced-movers", "chasing-movers",
               "bit-rows", "bitset", "face-product", "frozen-movers", "on-the-fly")

    def check_parameters(self, world, *, region, movers, prefix):
        # Validate every mover: box, region (default X), step (default ours).
        ndim = world.ndim
        region_arr = None if region is None else check_box(region, ndim, f"{prefix}.region")
        if not movers:
            raise InputError(f"{prefix}.movers: case 4 needs at least one moving obstacle")
        specs: list[MoverSpec] = []
        for i, mover in enumerate(movers):
            name = f"{prefix}.movers[{i}]"
            if isinstance(mover, MoverSpec):
                mover = {"box": mover.box, "region": mover.region, "step": mover.step}
            if not isinstance(mover, dict):
                raise InputError(f"{name} must be a table with box, region, step; got {mover!r}")
            unknown = set(mover) - {"box", "region", "step"}
            if unknown:
                raise InputError(f"{name} has unknown key(s) {sorted(unknown)}; expected box, region, step")
            if "box" not in mover:
                raise InputError(f"{name}.box is required")
            box = check_box(mover["box"], ndim, f"{name}.box")
            reg = world.grid.bounds.copy() if mover.get("region") is None else check_box(
                mover["region"], ndim, f"{name}.region")
            if not box_inside(reg, world.grid.bounds):
                raise InputError(f"{name}.region {reg.tolist()} is not inside X")
            if not box_inside(box, reg):
                raise InputError(f"{name}.box {box.tolist()} does not start inside its region {reg.tolist()}")
            covered = world.grid.blocked_by_boxes([box])
            for label, cell in (("start", world.start_cell), ("goal", world.goal_cell)):
                if covered[cell]:
                    raise InputError(f"{name}.box {box.tolist()} covers the {label} cell; a mover must start off "
                                     f"the {label}")
            step = default_step(world) if mover.get("step") is None else _check_step(mover["step"], ndim, name)
            specs.append(MoverSpec(box=box, region=reg, step=step))
        return region_arr, tuple(specs)

    # ------------------------------------------------------------ simulator
    def step(self, model, rng, state, history):
        # Every mover takes a uniform random step (redrawn when it breaks a rule), then stays.
        grid = model.grid
        banned = _banned(model, history)
        out = state.movers.copy()
        for i, spec in enumerate(model.spec.movers):
            for _ in range(MOVER_RETRIES):
                box = out[i] + rng.uniform(-spec.step, spec.step)[:, None]
                if box_is_legal(grid, box, spec.region, banned):
                    out[i] = box
                    break
        return EnvState(state.cells, out, state.changes + 1)

    def check_change(self, model, old, new, history, n_change):
        # Each mover stays, or moves within its step to a box the simulator's legality test accepts.
        banned = _banned(model, history)
        for i, spec in enumerate(model.spec.movers):
            before, after = np.asarray(old.movers[i]), np.asarray(new.movers[i])
            if np.allclose(before, after, atol=0, rtol=0):
                continue
            move = after[:, 0] - before[:, 0]
            size_kept = np.allclose(after[:, 1] - after[:, 0], before[:, 1] - before[:, 0], atol=_TOL)
            if not size_kept or np.any(np.abs(move) > spec.step + _TOL):
                return UnreachablePosition(n_change, i, tuple(np.round(after[:, 0], 9).tolist()))
            if not box_is_legal(model.grid, after, spec.region, banned):
                return NoFreePosition(n_change, i, tuple(np.round(after[:, 0], 9).tolist()))
        return None

    def scripted_step(self, model, state, history, wanted):
        # A script's boxes (every mover's), judged by the simulator's legality test.
        if wanted is None:
            return None, NoFreePosition(state.changes + 1, 0, ())
        new = EnvState(state.cells, np.asarray(wanted, dtype=float).reshape(state.movers.shape), state.changes + 1)
        violation = self.check_change(model, state, new, history, state.changes + 1)
        return (None, violation) if violation is not None else (new, None)

    # ------------------------------------------------------------ game face
    def game_face(self, model, refinement: tuple[int, ...] | None = None) -> EnvModel:
        # One component per mover over its anchors (cases.kinds.case4.faces); refinement: halvings per mover.
        return anchor_face(model, refinement)

    def abstract_state(self, model, env: EnvModel, state: EnvState) -> int:
        # The joint anchors of the movers' boxes, by each component's own widths.
        values = [anchor_value(model, comp, state.movers[i]) for i, comp in enumerate(env.components)]
        return int(env.encode(values))

    def explicit_rule(self, model):
        # The exact positions of every mover (cases.kinds.case4.lattice).
        world = model.world
        lattices = [mover_lattice(world.grid, m.box, m.region, m.step, world.static_blocked, world.goal_cell)
                    for m in model.spec.movers]
        return MoverRule(world.grid.n_cells, lattices).bind(self, model)

    # ---------------------------------------------------------------- replay
    def replay_start(self, model) -> np.ndarray:
        # The movers' initial boxes.
        return np.asarray([m.box for m in model.spec.movers], dtype=float)

    def replay_change(self, model, env, old, new, covered, context, n_change):
        # Concrete boxes inside the new anchors (their anchors read back by the face) that the rule accepts.
        grid = model.grid
        boxes = context
        values = env.decode(new)
        banned = _banned(model, covered)
        out = boxes.copy()
        for i, spec in enumerate(model.spec.movers):
            comp = env.components[i]
            anchor = np.asarray(comp.labels[values[i]], dtype=np.int64)
            w = comp.width
            size = spec.box[:, 1] - spec.box[:, 0]
            lo_cell = grid.lo + anchor * w
            old_lo = boxes[i][:, 0]
            # the box's corner: inside the anchor (never within the rounding tolerance of its far edge)
            lo_min = np.maximum.reduce([lo_cell, spec.region[:, 0], old_lo - spec.step])
            lo_max = np.minimum.reduce([lo_cell + w - 1e-6, spec.region[:, 1] - size, old_lo + spec.step])
            if np.any(lo_min > lo_max + 1e-12):
                return ReplayStep(False, UnreachablePosition(n_change, i, tuple(anchor.tolist())), boxes)
            found = None
            if np.all((old_lo >= lo_min - 1e-12) & (old_lo <= lo_max + 1e-12)) and \
                    anchor_value(model, comp, boxes[i]) == int(values[i]):
                found = boxes[i]  # staying is always possible
            else:
                axes = [np.unique(np.linspace(a, b, 9)) for a, b in zip(lo_min, lo_max)]
                for lo in np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, grid.ndim):
                    box = np.stack([lo, lo + size], axis=1)
                    if box_is_legal(grid, box, spec.region, banned) and anchor_value(model, comp, box) == int(values[i]):
                        found = box
                        break
            if found is None:
                return ReplayStep(False, NoFreePosition(n_change, i, tuple(anchor.tolist())), boxes)
            out[i] = found
        state = EnvState(np.zeros(0, dtype=np.int64), out, n_change)
        return ReplayStep(True, None, out, state)

    # ------------------------------------------------------------- solving
    def initial_refinement(self, model, max_bytes: int) -> tuple[int, ...] | None:
        """The face the product starts on: the step face where it is finer and fits (None: the coarse face).

        Counterexample-guided refinement would reach the step face anyway
        when the coarse face's plays need moves the movers' steps cannot
        make (paper-2d: two refinements, three solves); starting there
        solves once.  The coarse face is kept where the bitset method
        decides it and where the finer game's estimate is over the ceiling.

        Parameters
        ----------
        model : CaseModel
            The world and case.
        max_bytes : int
            The memory ceiling.

        Returns
        -------
        tuple of int or None
        """
        from abstraction import bitset_applies

        levels = step_refinement(model)
        if not any(levels):
            return None
        coarse = self.game_face(model)
        world = model.world
        if not bitset_applies(coarse, world.grid, world.static_blocked, model.spec.period):
            return None  # "": the bitset method applies, and it is far cheaper
        return levels if step_face_fits(model, coarse, max_bytes) else None

    def refined_face(self, model, refinement):
        # The mover face with ``refinement[i]`` halvings of mover i's anchors.
        return self.game_face(model, refinement)

    def refine(self, model, refinement, violation: Violation):
        """The next refinement after a spurious play (None when refining cannot help).

        Parameters
        ----------
        model : CaseModel
            The world and case.
        refinement : tuple of int or None
            The current halvings per mover.
        violation : Violation
            Why the play was spurious: a mover that could not reach an
            anchor (:class:`cases.violations.UnreachablePosition`) is refined.

        Returns
        -------
        tuple of int or None
        """
        if not isinstance(violation, UnreachablePosition):
            return None
        i = violation.mover
        levels = list(refinement or (0,) * len(model.spec.movers))
        if not can_halve(model, i, levels[i]):
            return None
        levels[i] += 1
        return tuple(levels)


def _check_step(step, ndim: int, name: str) -> np.ndarray:
    """A mover's step: ``ndim`` non-negative finite numbers."""
    try:
        arr = np.asarray(step, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{name}.step must be {ndim} non-negative numbers, got {step!r}") from None
    if arr.shape != (ndim,) or not np.isfinite(arr).all() or (arr < 0).any():
        raise InputError(f"{name}.step must be {ndim} non-negative numbers, got {step!r}")
    return arr


register_case_kind(Case4)
